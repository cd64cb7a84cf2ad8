"""Linear analysis: modes, damping, Campbell diagrams, state-space export.

The linear picture before any nonlinear run: ``M q'' + C q' + K q = B u`` over the free
DOFs (prescribed DOFs held fixed) from the linearization of :func:`gearcore.linearize`,
at rest (clearances closed, clutch in its idle stage), with the clearances open, or at
an operating point given as element deflections.

* Undamped modes from ``scipy.linalg.eigh(K, M)``; damped poles from the eigenvalues of
  the state matrix ``A = [[0, I], [-M⁻¹K, -M⁻¹C]]``: ``λ = -ζω_n ± iω_d``.
* Rigid-body modes are identified from connectivity (a group of DOFs coupled by
  stiffness that admits a rigid motion and is tied neither to ground nor to a prescribed
  DOF), not by a threshold on small eigenvalues.
* Mode shapes are mass-normalized (``φᵀMφ = 1``) and reported scaled to a largest
  component of 1 as well; each DOF's participation is its share of the modal kinetic
  energy ``m_i φ_i²``; each element's share of the modal strain energy is
  ``k_e (c_eᵀφ)² / φᵀKφ``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from gearcore import _core
from gearcore.model import Model

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = ["Modes", "campbell", "modal", "state_space"]


@dataclasses.dataclass(frozen=True)
class Modes:
    """The modes of a linearization; flexible modes only (rigid-body ones counted).

    For n free DOFs, p elements and m flexible modes (``m = n - rigid_body_modes``):

    Attributes
    ----------
    dofs : list of str, length n
        Free DOF names, the rows of ``shapes`` and ``participation``.
    elements : list of str, length p
        Element names, the rows of ``strain_energy``.
    omega : numpy.ndarray, shape (m,)
        Undamped natural frequencies, rad/s, ascending.
    shapes : numpy.ndarray, shape (n, m)
        Mode shapes, mass-normalized (``φᵀMφ = 1``: entries in 1/√(kg m²) on rotations,
        1/√kg on translations), largest component positive.
    damped_omega : numpy.ndarray, shape (m,)
        Damped natural frequencies, rad/s (0 for an overdamped mode).
    damping_ratio : numpy.ndarray, shape (m,)
        Damping ratio ζ of each mode (the pole matched to the undamped one),
        dimensionless.
    participation : numpy.ndarray, shape (n, m)
        Each DOF's share of the modal kinetic energy; columns sum to 1.
    strain_energy : numpy.ndarray, shape (p, m)
        Each element's share of the modal strain energy; columns sum to 1.
    rigid_body_modes : int
        Number of rigid-body modes, counted from connectivity and left out.
    mass : numpy.ndarray, shape (n,)
        Diagonal of M, kg m² or kg.
    stiffness, damping : numpy.ndarray, shape (n, n)
        K and C of the linearization, SI units.
    """

    dofs: list[str]
    elements: list[str]
    omega: np.ndarray  #: undamped natural frequencies, rad/s, ascending
    shapes: np.ndarray  #: (dof, mode), mass-normalized
    damped_omega: np.ndarray  #: damped natural frequencies, rad/s (0 for overdamped)
    damping_ratio: np.ndarray  #: ζ of each mode (matched to the undamped one)
    participation: np.ndarray  #: (dof, mode) share of the modal kinetic energy
    strain_energy: np.ndarray  #: (element, mode) share of the modal strain energy
    rigid_body_modes: int
    mass: np.ndarray = dataclasses.field(repr=False)
    stiffness: np.ndarray = dataclasses.field(repr=False)
    damping: np.ndarray = dataclasses.field(repr=False)

    @property
    def frequency_hz(self) -> np.ndarray:
        """Undamped natural frequencies, Hz, shape (m,): ``omega / 2π``."""
        return self.omega / (2 * math.pi)

    def table(self) -> pandas.DataFrame:
        """One row per mode: frequencies, damping and the dominant DOF and element.

        Returns
        -------
        pandas.DataFrame
            Columns ``mode`` (1-based), ``frequency_hz`` and ``damped_frequency_hz``
            (Hz), ``damping_ratio`` (dimensionless), ``dominant_dof`` (largest kinetic
            energy share) and ``dominant_element`` (largest strain energy share; ``""``
            without elements).
        """
        import pandas as pd

        rows = []
        for k in range(self.omega.size):
            rows.append(
                {
                    "mode": k + 1,
                    "frequency_hz": self.omega[k] / (2 * math.pi),
                    "damped_frequency_hz": self.damped_omega[k] / (2 * math.pi),
                    "damping_ratio": self.damping_ratio[k],
                    "dominant_dof": self.dofs[int(np.argmax(self.participation[:, k]))],
                    "dominant_element": (
                        self.elements[int(np.argmax(self.strain_energy[:, k]))]
                        if self.elements
                        else ""
                    ),
                }
            )
        return pd.DataFrame(rows)

    def plot_shapes(self, modes: Sequence[int] | None = None, *, ax=None):
        """Mode shapes along the DOF line (each scaled to a largest component of 1).

        Parameters
        ----------
        modes : sequence of int, optional
            1-based mode numbers to draw (default: the first four at most).
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).

        Returns
        -------
        matplotlib.figure.Figure
            The figure holding the axes: normalized amplitude (dimensionless) over the
            DOFs.
        """
        from gearcore import plotting

        picks = list(range(min(self.omega.size, 4))) if modes is None else [m - 1 for m in modes]
        fig, ax = plotting.figure_axes(ax)
        x = np.arange(len(self.dofs))
        for k in picks:
            phi = self.shapes[:, k]
            phi = phi / phi[np.argmax(np.abs(phi))]
            ax.plot(x, phi, "o-", label=f"mode {k + 1}: {self.omega[k] / (2 * math.pi):.4g} Hz")
        ax.axhline(0.0, color="black", lw=0.6)
        ax.set_xticks(x, self.dofs)
        ax.set_ylabel("normalized amplitude [–]")
        ax.set_xlabel("DOF")
        ax.legend(loc="best", fontsize="small")
        plotting.finish(ax)
        return fig


def _matrices(model: Model, clearances: str, deflections: Mapping[str, float] | None):
    if not isinstance(model, Model):
        raise ValueError(f"model must be a gearcore.Model, got {type(model).__name__}")
    if clearances not in ("contact", "open"):
        raise ValueError(f"clearances must be 'contact' or 'open', got {clearances!r}")
    elements = model.elements
    deflection: list[float] = []
    if deflections:
        unknown = [e for e in deflections if e not in elements]
        if unknown:
            raise ValueError(f"deflections: unknown element(s) {unknown} (known: {elements})")
        deflection = [float(deflections.get(e, math.nan)) for e in elements]
    raw = _core.linearize(model._core, clearances == "open", deflection)
    names = model.dofs
    return raw, [names[i] for i in raw["free_dofs"]], elements


def modal(
    model: Model, *, clearances: str = "contact", deflections: Mapping[str, float] | None = None
) -> Modes:
    """Undamped and damped modes of ``model`` linearized at rest or at an operating point.

    Parameters
    ----------
    model : gearcore.Model
        The model; prescribed DOFs are held fixed.
    clearances : {"contact", "open"}, default "contact"
        ``"contact"``: clearances closed, at their contact stiffness; ``"open"``: their
        stiffness and damping left out.
    deflections : dict of str to float, optional
        The operating point: element name → deflection (rad or m); each listed element
        is linearized at that deflection, in the mode it implies (a clutch's stage, a
        contact flank), the others at rest.

    Returns
    -------
    Modes
        Frequencies (rad/s), shapes, damping ratios and energy shares of the flexible
        modes.

    Raises
    ------
    ValueError
        If ``model`` is not a :class:`gearcore.Model`, ``clearances`` is neither
        ``"contact"`` nor ``"open"``, or ``deflections`` names an unknown element,
        or the model has no free DOF.
    """
    from scipy.linalg import eig, eigh

    raw, dofs, elements = _matrices(model, clearances, deflections)
    m = np.asarray(raw["mass"])
    k = np.asarray(raw["stiffness"])
    c = np.asarray(raw["damping"])
    n, rigid = m.size, int(raw["rigid_body_modes"])
    if n == 0:
        raise ValueError("modal: the model has no free DOF")
    w2, phi = eigh(k, np.diag(m))
    order = np.argsort(w2)
    w2, phi = w2[order][rigid:], phi[:, order][:, rigid:]
    omega = np.sqrt(np.maximum(w2, 0.0))
    # Mass-normalized by eigh; sign: largest component positive.
    for j in range(phi.shape[1]):
        if phi[np.argmax(np.abs(phi[:, j])), j] < 0:
            phi[:, j] = -phi[:, j]
    kinetic = m[:, None] * phi**2
    participation = kinetic / np.maximum(kinetic.sum(axis=0), 1e-300)
    # Element strain energy shares.
    terms = _core.element_terms(model._core)
    free_row = {dof_index: r for r, dof_index in enumerate(raw["free_dofs"])}
    ke = np.asarray(raw["element_stiffness"])
    strain = np.zeros((len(elements), phi.shape[1]))
    for e, pairs in enumerate(terms):
        cvec = np.zeros(n)
        for dof_index, coef in pairs:
            if dof_index in free_row:
                cvec[free_row[dof_index]] += coef
        strain[e] = ke[e] * (cvec @ phi) ** 2
    strain = strain / np.maximum(strain.sum(axis=0), 1e-300)
    # Damped poles, matched to the undamped modes by frequency.
    a = _state_matrix(m, k, c)
    poles = eig(a, right=False)
    upper = poles[poles.imag >= 0]
    damped, zeta = np.zeros_like(omega), np.zeros_like(omega)
    flexible = upper[np.abs(upper) > 1e-9 * max(omega.max(initial=0.0), 1.0)]
    for j, w in enumerate(omega):
        if flexible.size == 0:
            break
        p = flexible[np.argmin(np.abs(np.abs(flexible) - w))]
        damped[j] = abs(p.imag)
        zeta[j] = -p.real / abs(p) if abs(p) > 0 else 0.0
    return Modes(
        dofs=dofs,
        elements=elements,
        omega=omega,
        shapes=phi,
        damped_omega=damped,
        damping_ratio=zeta,
        participation=participation,
        strain_energy=strain,
        rigid_body_modes=rigid,
        mass=m,
        stiffness=k,
        damping=c,
    )


def _state_matrix(m, k, c):
    n = m.size
    minv = 1.0 / m
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -minv[:, None] * k
    a[n:, n:] = -minv[:, None] * c
    return a


def state_space(
    model: Model,
    *,
    inputs: Sequence[str] | None = None,
    outputs: Sequence[tuple[str, str]] | None = None,
    clearances: str = "contact",
    deflections: Mapping[str, float] | None = None,
):
    """The linearized model as ``x' = A x + B u, y = C x + D u`` (for control and HIL).

    ``x = [q, q']`` over the n free DOFs (deviations, SI units); ``u`` the torques/forces on
    the ``inputs`` DOFs (default: every free DOF); ``y`` the ``outputs`` as (dof,
    quantity) pairs with quantity position, velocity or acceleration (default: all
    positions and velocities). Returns ``(A, B, C, D, names)`` with ``names`` a dict of
    the state, input and output labels.

    Parameters
    ----------
    model : gearcore.Model
        The model; prescribed DOFs are held fixed.
    inputs : sequence of str, optional
        Free DOFs that take an input torque (N m) or force (N); default every free DOF.
    outputs : sequence of (str, str), optional
        ``(dof, quantity)`` pairs, quantity ``"position"`` (rad or m), ``"velocity"``
        (rad/s or m/s) or ``"acceleration"`` (rad/s² or m/s²); default every position,
        then every velocity.
    clearances : {"contact", "open"}, default "contact"
        ``"contact"``: clearances closed, at their contact stiffness; ``"open"``: their
        stiffness and damping left out.
    deflections : dict of str to float, optional
        The operating point: element name → deflection (rad or m); each listed element
        is linearized at that deflection, in the mode it implies (a clutch's stage, a
        contact flank), the others at rest.

    Returns
    -------
    A : numpy.ndarray, shape (2n, 2n)
        State matrix ``[[0, I], [-M⁻¹K, -M⁻¹C]]`` (blocks: 1, 1/s², 1/s).
    B : numpy.ndarray, shape (2n, len(inputs))
        Input matrix: ``1/m_i`` (1/(kg m²) or 1/kg) in the velocity row of each input
        DOF.
    C : numpy.ndarray, shape (len(outputs), 2n)
        Output matrix.
    D : numpy.ndarray, shape (len(outputs), len(inputs))
        Feedthrough (non-zero only for accelerations).
    names : dict of str to list of str
        ``"states"``, ``"inputs"`` and ``"outputs"`` labels, e.g. ``"loose.velocity"``.

    Raises
    ------
    ValueError
        If ``model`` is not a :class:`gearcore.Model`, ``clearances`` is neither
        ``"contact"`` nor ``"open"``, or ``deflections`` names an unknown element,
        or an input or output is not a free DOF, or a quantity is unknown.
    """
    raw, dofs, _ = _matrices(model, clearances, deflections)
    m, k, c = (np.asarray(raw[key]) for key in ("mass", "stiffness", "damping"))
    n = m.size
    a = _state_matrix(m, k, c)
    inputs = list(dofs) if inputs is None else list(inputs)
    for d in inputs:
        if d not in dofs:
            raise ValueError(f"state_space: input {d!r} is not a free DOF (free: {dofs})")
    b = np.zeros((2 * n, len(inputs)))
    for j, d in enumerate(inputs):
        b[n + dofs.index(d), j] = 1.0 / m[dofs.index(d)]
    if outputs is None:
        outputs = [(d, "position") for d in dofs] + [(d, "velocity") for d in dofs]
    cm = np.zeros((len(outputs), 2 * n))
    dm = np.zeros((len(outputs), len(inputs)))
    for i, (d, quantity) in enumerate(outputs):
        if d not in dofs:
            raise ValueError(f"state_space: output {d!r} is not a free DOF (free: {dofs})")
        r = dofs.index(d)
        if quantity == "position":
            cm[i, r] = 1.0
        elif quantity == "velocity":
            cm[i, n + r] = 1.0
        elif quantity == "acceleration":
            cm[i] = a[n + r]
            dm[i] = b[n + r]
        else:
            raise ValueError(
                f"state_space: quantity must be position, velocity or "
                f"acceleration, got {quantity!r}"
            )
    names = {
        "states": [f"{d}.position" for d in dofs] + [f"{d}.velocity" for d in dofs],
        "inputs": [f"{d}.torque" for d in inputs],
        "outputs": [f"{d}.{q}" for d, q in outputs],
    }
    return a, b, cm, dm, names


def campbell(
    model: Model,
    speeds: Any,
    *,
    orders: Sequence[float] = (1, 2),
    mesh_orders: Mapping[str, float] | None = None,
    clearances: str = "contact",
    deflections: Mapping[str, float] | None = None,
) -> Campbell:
    """Natural frequencies against speed with the excitation lines of engine and mesh
    orders, and their crossings.

    The model has no speed-dependent elements yet, so each mode is one frequency over the
    range; crossings are where ``order × speed = ω_mode``.

    Parameters
    ----------
    model : gearcore.Model
        The model, linearized by :func:`modal`.
    speeds : array_like, shape (k,)
        The reference shaft speed range, rad/s, increasing and non-negative (convert rpm
        with ``units.rpm``).
    orders : sequence of float, default (1, 2)
        Engine orders (multiples of the reference speed), e.g. 1 and 2 for a
        two-cylinder four-stroke.
    mesh_orders : dict of str to float, optional
        Label → order, e.g. ``{"mesh 1": 23}`` (teeth × shaft speed ratio).
    clearances : {"contact", "open"}, default "contact"
        ``"contact"``: clearances closed, at their contact stiffness; ``"open"``: their
        stiffness and damping left out.
    deflections : dict of str to float, optional
        The operating point: element name → deflection (rad or m); each listed element
        is linearized at that deflection, in the mode it implies (a clutch's stage, a
        contact flank), the others at rest.

    Returns
    -------
    Campbell
        Speeds, modes, excitation lines and their crossings.

    Raises
    ------
    ValueError
        If ``speeds`` is not an increasing 1-D array of at least two non-negative values,
        an order is not positive and finite, or :func:`modal` refuses its arguments.
    """
    speeds = np.asarray(speeds, dtype=float)
    if speeds.ndim != 1 or speeds.size < 2 or not np.all(np.diff(speeds) > 0) or speeds[0] < 0:
        raise ValueError("speeds must be an increasing 1-D array of non-negative rad/s")
    modes = modal(model, clearances=clearances, deflections=deflections)
    lines = {f"order {o:g}": float(o) for o in orders}
    for label, o in (mesh_orders or {}).items():
        lines[str(label)] = float(o)
    for label, o in lines.items():
        if not (math.isfinite(o) and o > 0):
            raise ValueError(f"campbell: order {label!r} must be positive, got {o!r}")
    crossings = []
    for label, o in lines.items():
        for j, w in enumerate(modes.omega):
            s = w / o
            if speeds[0] <= s <= speeds[-1]:
                crossings.append(
                    {
                        "speed_rad_s": s,
                        "speed_rpm": s * 60 / (2 * math.pi),
                        "excitation": label,
                        "order": o,
                        "mode": j + 1,
                        "frequency_hz": w / (2 * math.pi),
                    }
                )
    return Campbell(speeds=speeds, modes=modes, lines=lines, crossings=crossings)


@dataclasses.dataclass(frozen=True)
class Campbell:
    """A Campbell diagram's data, made by :func:`campbell`.

    Attributes
    ----------
    speeds : numpy.ndarray, shape (k,)
        Reference shaft speeds, rad/s.
    modes : Modes
        The modes (speed-independent).
    lines : dict of str to float
        Excitation label → order (multiple of the reference speed).
    crossings : list of dict
        One per line and mode crossing within ``speeds``: ``speed_rad_s`` (rad/s),
        ``speed_rpm`` (rpm), ``excitation`` (label), ``order``, ``mode`` (1-based) and
        ``frequency_hz`` (Hz).
    """

    speeds: np.ndarray  #: rad/s
    modes: Modes
    lines: dict  #: excitation label → order
    crossings: list  #: dicts: speed_rad_s, speed_rpm, excitation, order, mode, frequency_hz

    def table(self) -> pandas.DataFrame:
        """The crossings as a table, by increasing speed.

        Returns
        -------
        pandas.DataFrame
            Columns ``speed_rpm`` (rpm), ``speed_rad_s`` (rad/s), ``excitation``,
            ``order``, ``mode`` (1-based) and ``frequency_hz`` (Hz); one row per crossing.
        """
        import pandas as pd

        columns = ["speed_rpm", "speed_rad_s", "excitation", "order", "mode", "frequency_hz"]
        return pd.DataFrame(self.crossings, columns=columns).sort_values(
            "speed_rpm", ignore_index=True
        )

    def plot(self, *, fmax: float | None = None, ax=None):
        """Campbell diagram: frequency (Hz) against speed (rpm), crossings marked;
        ``fmax`` (Hz) limits the frequency axis. Returns the Figure.

        Parameters
        ----------
        fmax : float, optional
            Top of the frequency axis, Hz (default: above the highest line and mode).
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).

        Returns
        -------
        matplotlib.figure.Figure
            The figure holding the axes.
        """
        from gearcore import plotting

        fig, ax = plotting.figure_axes(ax)
        rpm = self.speeds * 60 / (2 * math.pi)
        for j, w in enumerate(self.modes.omega):
            ax.plot(rpm, np.full_like(rpm, w / (2 * math.pi)), "-", lw=1.2, label=f"mode {j + 1}")
        for label, o in self.lines.items():
            ax.plot(rpm, o * self.speeds / (2 * math.pi), "--", lw=0.8, color="grey")
            ax.annotate(
                label,
                (rpm[-1], o * self.speeds[-1] / (2 * math.pi)),
                fontsize="small",
                xytext=(-40, 2),
                textcoords="offset points",
            )
        for c in self.crossings:
            ax.plot(c["speed_rpm"], c["frequency_hz"], "o", color="red", ms=5)
        ax.set_xlabel("speed [rpm]")
        ax.set_ylabel("frequency [Hz]")
        top = max([o * self.speeds[-1] for o in self.lines.values()] + [0.0]) / (2 * math.pi)
        ax.set_ylim(
            0, fmax if fmax else max(top, 1.2 * self.modes.omega.max(initial=1.0) / (2 * math.pi))
        )
        ax.legend(loc="upper left", fontsize="small")
        plotting.finish(ax)
        return fig
