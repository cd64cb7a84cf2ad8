// The assembled equations of motion in deviation coordinates, evaluated for the solver.
//
// State y = [d_free..., v_free...]: deviations of the free DOFs from their nominal motion
// and of their velocities. Each element's delta = (nominal part, analytic polynomial in t)
// + sum(coef * deviation), so a rigidly spinning DOF or a kinematically consistent mesh
// contributes exactly nothing and rtol never scales with an absolute angle.
// Loads are evaluated from time and, for angle loads (engine orders), from the absolute
// angle of their reference DOF (nominal motion + deviation): only the cosine's argument
// sees the absolute angle, never a state or a tolerance.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "gearcore/model.hpp"
#include "gearcore/solution.hpp"

namespace gearcore {

class Network {
public:
    explicit Network(const Model& model);

    int num_free() const { return num_free_; }
    int num_states() const { return 2 * num_free_; }
    int num_dofs() const { return static_cast<int>(dofs_.size()); }
    int num_elements() const { return static_cast<int>(elements_.size()); }

    // Deviation state at t0 from the model's initial conditions.
    std::vector<double> initial_state(double t0) const;

    // dy/dt. Returns false when the model produced a non-finite value.
    bool derivatives(double t, const double* y, double* ydot);
    // d(ydot)/dy, column-major with leading dimension ld (>= num_states()).
    void jacobian(double t, const double* y, double* jac, int ld);

    // Absolute positions, velocities, accelerations of every DOF, element forces and
    // reactions of prescribed DOFs at (t, y), written to sample k of `out`.
    void record(double t, const double* y, Solution& out, long k);
    // Accelerations from the state derivative ydot (no element is evaluated), by kind of
    // DOF: a free DOF's absolute acceleration; a prescribed DOF's squared acceleration
    // integrated over [t0, t1] in closed form.
    bool is_free(int dof) const { return dofs_[static_cast<size_t>(dof)].state >= 0; }
    double free_acceleration(int dof, const double* ydot) const;
    double prescribed_accel_square_integral(int dof, double t0, double t1) const;

    // Switching surfaces of all elements, concatenated (size num_surfaces()).
    int num_surfaces() const { return num_surfaces_; }
    void surfaces(double t, const double* y, double* g);
    // Re-derive every element's mode at (t, y); `crossing` holds CVODE's root directions
    // per surface (0 where none). Appends each change of an element's reported mode
    // (Element::reported_mode: the contact side, the stage) to `changes` (if given) and
    // returns how many elements changed it. A change of the internal mode alone (a gear
    // mesh's tooth pair entering or leaving the contact zone) is applied, not counted:
    // the solver re-initializes at every root anyway, and the event list and counts stay
    // those of contacts and stages.
    int update_modes(double t, const double* y, const int* crossing,
                     std::vector<Event>* changes = nullptr);

    // update_modes where the integration (re)starts: at t0 and after every
    // re-initialization. A surface exactly at zero with no crossing reported is decided
    // by the side the motion departs to: the sign of its first non-zero time derivative
    // (Element::surface_rates, with the accelerations of the right-hand side at (t, y)).
    // CVODE deactivates a root that is zero at a start and never reports the state
    // leaving it, so a mode chosen by strict inequalities there (a backlash-0 contact
    // pushed closed) would stay wrong for the whole run. Surfaces whose value, rate and
    // curvature are all zero (at rest, unforced) are appended to `undecided` (global
    // surface indices): the solver settles them with settle_undecided once they leave 0.
    int start_modes(double t, const double* y, const int* crossing, std::vector<Event>* changes,
                    std::vector<int>* undecided);
    // For the `undecided` surfaces of the last start that are no longer zero at (t, y):
    // their side decides the mode (update_modes with that crossing), and they leave the
    // list. Returns true if any element's mode changed (the solver re-initializes then).
    bool settle_undecided(double t, const double* y, std::vector<int>& undecided,
                          std::vector<Event>* changes, int* reported);

    // Every surface's value g and time derivative g' at (t, y) in the current modes
    // (Element::surface_rates; g' needs no acceleration): the solver's check for a
    // crossing pair hidden inside one step (a graze).
    void surfaces_and_slopes(double t, const double* y, double* g, double* dg);

    // The shortest time, over the elements with switching surfaces, before the state at
    // (t, y) can reach one of them (Element::time_to_surface); 0 if some element gives
    // no bound (a contact closed), infinity without surfaces.
    // ydot: the state derivative at (t, y), e.g. from the solver's dense output.
    double switching_horizon(double t, const double* y, const double* ydot);

    // Element modes (contact side, stage); set by the solver at events.
    std::vector<int>& modes() { return modes_; }
    const std::vector<int>& modes() const { return modes_; }

    // Exact stick–slip friction (gearcore/stick_slip.hpp; the methods in stick_slip.cpp).
    // The velocities of y moved, with the least kinetic energy, so that every stuck
    // element's relative rate is exactly zero (the root finder leaves it at the
    // tolerance, and the constraint only holds the acceleration at zero): the solver
    // applies it at every (re)start. Returns true if y changed.
    bool project_stuck(double t, double* y);

private:
    struct ElementSlot {
        const Element* law;
        std::vector<Term> terms;
        std::vector<int> state;               // state index of each term's DOF, -1 if prescribed
        double nominal0, nominal1, nominal2;  // delta_nom = n0 + n1 t + n2 t^2 / 2
        int surface_offset;
        int phase_dof;    // Element::phase_dof(), -1 for none
        int phase_state;  // its state index, -1 if none or prescribed
    };
    struct DofSlot {
        int state;  // -1 if prescribed
        double inv_inertia;
        double inertia;
        NominalMotion nominal;
        const std::vector<Harmonic>* harmonics;  // prescribed only
    };

    void fill_kinematics(double t, const double* y);
    // What the surfaces read: fill_kinematics, or the free DOFs alone when no element
    // with surfaces touches a prescribed DOF.
    void fill_surface_kinematics(double t, const double* y);
    void evaluate_elements(double t);  // elements and loads into gen_force_
    // Nominal + deviation after fill_kinematics: what angle loads and phase DOFs read.
    double absolute_position(int dof, double t) const;
    // Absolute acceleration of a DOF after fill_kinematics, from the state derivative.
    double absolute_acceleration(int dof, const double* ydot) const;
    LawInput law_input(size_t e, double t) const;

    // Exact friction (stick_slip.cpp). Called from the constructor.
    void init_friction();
    // The stuck set from the modes; refactors the constraint when it changed.
    void refresh_stuck();
    // After evaluate_elements: every stuck element's constraint force lambda into
    // gen_force_ and its law_out_ force. Nothing without exact friction.
    void apply_constraints();
    // delta'' of element e from gen_force_ (no stuck constraint force in it yet).
    double relative_acceleration(size_t e) const;
    // gen_force_ from scratch in the current modes (kinematics filled).
    void evaluate_forces(double t);
    // The two friction surfaces of every friction slot into g (sliding: the rate and
    // an inactive 1; stuck: T_f - lambda, T_f + lambda).
    void friction_surfaces(double t, const double* y, double* g);
    // The slip states after a root (or at a start), Karnopp's rule; kinematics filled.
    int resolve_friction(double t, const int* crossing, std::vector<Event>* changes);
    // Rows of the velocity derivatives of jac projected onto the stuck constraints.
    void project_jacobian(double* jac, int ld);

    Model model_;  // owned copy: a Network outlives the caller's edits
    std::vector<DofSlot> dofs_;
    std::vector<ElementSlot> elements_;
    std::vector<int> free_dofs_;
    int num_free_ = 0;
    int num_surfaces_ = 0;
    bool surfaces_read_prescribed_ = false;

    // Scratch, one Network per simulation: no shared mutable state between threads.
    std::vector<double> dev_pos_, dev_vel_, dev_acc_, gen_force_;
    std::vector<LawOutput> law_out_;
    std::vector<int> modes_;
    std::vector<double> start_g_, start_dg_, start_d2g_, start_ydot_;
    std::vector<int> start_dir_;

    // Exact friction: one slot per element with friction_limit() >= 0.
    struct FrictionSlot {
        int element;
        int surface;         // global index of its first surface (after the elements')
        bool constrainable;  // acts on a free DOF: a constraint force can hold it
    };
    std::vector<FrictionSlot> friction_;
    int element_surfaces_ = 0;       // surfaces of the elements; the friction's follow
    bool friction_started_ = false;  // slip states set from the motion yet (first start)
    std::vector<int> stuck_;         // friction slots stuck, as last factorized
    std::vector<int> stuck_now_;     // scratch
    std::vector<double> lambda_;     // per friction slot
    Eigen::MatrixXd stuck_arms_;     // B: free states x stuck slots
    Eigen::MatrixXd stuck_gain_;     // W = M^-1 B (B^T M^-1 B)^-1
    Eigen::LDLT<Eigen::MatrixXd> stuck_matrix_;  // B^T M^-1 B
    Eigen::VectorXd stuck_rhs_, stuck_lambda_;
};

}  // namespace gearcore
