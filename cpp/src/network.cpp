#include "network.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gearcore/solution.hpp"

namespace gearcore {

namespace {

// A nominal coefficient that is a sum of cancelling terms (a kinematically consistent
// mesh: r1*w1 - r2*w2) is set to exactly zero rather than left as rounding noise.
double snap(double sum, double magnitude) { return std::abs(sum) <= 1e-12 * magnitude ? 0.0 : sum; }

}  // namespace

Network::Network(const Model& model) : model_(model) {
    model_.check_complete();
    const auto& dofs = model_.dofs();
    dofs_.reserve(dofs.size());
    for (const Dof& d : dofs) {
        DofSlot slot;
        slot.state = d.prescribed ? -1 : num_free_++;
        slot.inertia = d.inertia;
        slot.inv_inertia = 1.0 / d.inertia;
        slot.nominal = d.nominal;
        slot.harmonics = d.prescribed ? &d.harmonics : nullptr;
        if (!d.prescribed) free_dofs_.push_back(static_cast<int>(dofs_.size()));
        dofs_.push_back(slot);
    }
    for (const ElementPtr& e : model_.elements()) {
        ElementSlot slot;
        slot.law = e.get();
        slot.terms = e->terms();
        double s0 = 0, s1 = 0, s2 = 0, m0 = 0, m1 = 0, m2 = 0;
        for (const Term& t : slot.terms) {
            const NominalMotion& n = dofs_[t.dof].nominal;
            slot.state.push_back(dofs_[t.dof].state);
            s0 += t.coef * n.position;
            s1 += t.coef * n.speed;
            s2 += t.coef * n.acceleration;
            m0 += std::abs(t.coef * n.position);
            m1 += std::abs(t.coef * n.speed);
            m2 += std::abs(t.coef * n.acceleration);
        }
        slot.nominal0 = snap(s0, m0);
        slot.nominal1 = snap(s1, m1);
        slot.nominal2 = snap(s2, m2);
        slot.surface_offset = num_surfaces_;
        num_surfaces_ += e->num_surfaces();
        slot.phase_dof = e->phase_dof();
        slot.phase_state = slot.phase_dof >= 0 ? dofs_[slot.phase_dof].state : -1;
        elements_.push_back(std::move(slot));
    }
    // The surfaces read prescribed kinematics only if an element with surfaces acts on a
    // prescribed DOF (or follows one's phase); otherwise their evaluation, at every step
    // end and inside root finding, skips the prescribed harmonics.
    for (const ElementSlot& slot : elements_) {
        // Exact friction's surfaces read the element's rate (and, stuck, every force).
        if (slot.law->num_surfaces() == 0 && !(slot.law->friction_limit(LawInput{}) >= 0.0))
            continue;
        for (int state : slot.state)
            surfaces_read_prescribed_ = surfaces_read_prescribed_ || state < 0;
        if (slot.phase_dof >= 0 && slot.phase_state < 0) surfaces_read_prescribed_ = true;
    }
    const size_t n = dofs_.size();
    dev_pos_.assign(n, 0.0);
    dev_vel_.assign(n, 0.0);
    dev_acc_.assign(n, 0.0);
    gen_force_.assign(n, 0.0);
    law_out_.assign(elements_.size(), LawOutput{});
    modes_.assign(elements_.size(), 0);
    init_friction();
}

std::vector<double> Network::initial_state(double t0) const {
    return initial_deviation_state(model_, t0);
}

void Network::fill_kinematics(double t, const double* y) {
    for (size_t i = 0; i < dofs_.size(); ++i) {
        const DofSlot& d = dofs_[i];
        if (d.state >= 0) {
            dev_pos_[i] = y[d.state];
            dev_vel_[i] = y[num_free_ + d.state];
        } else {
            const HarmonicValue h = evaluate_harmonics(*d.harmonics, t);
            dev_pos_[i] = h.value;
            dev_vel_[i] = h.rate;
            dev_acc_[i] = h.accel;
        }
        gen_force_[i] = 0.0;
    }
}

void Network::fill_surface_kinematics(double t, const double* y) {
    if (surfaces_read_prescribed_) {
        fill_kinematics(t, y);
        return;
    }
    for (int s = 0; s < num_free_; ++s) {
        const size_t i = static_cast<size_t>(free_dofs_[s]);
        dev_pos_[i] = y[s];
        dev_vel_[i] = y[num_free_ + s];
    }
}

LawInput Network::law_input(size_t e, double t) const {
    const ElementSlot& s = elements_[e];
    LawInput in;
    in.t = t;
    in.delta = s.nominal0 + t * (s.nominal1 + 0.5 * s.nominal2 * t);
    in.rate = s.nominal1 + s.nominal2 * t;
    in.mode = modes_[e];
    for (const Term& term : s.terms) {
        in.delta += term.coef * dev_pos_[term.dof];
        in.rate += term.coef * dev_vel_[term.dof];
    }
    if (s.phase_dof >= 0) {
        // The absolute angle, as for angle loads: only the law's periodic functions of
        // it see its size, never a state or a tolerance.
        in.phase = absolute_position(s.phase_dof, t);
        in.phase_rate = dofs_[s.phase_dof].nominal.rate(t) + dev_vel_[s.phase_dof];
    }
    return in;
}

double Network::absolute_position(int dof, double t) const {
    return dofs_[dof].nominal.at(t) + dev_pos_[dof];
}

void Network::evaluate_elements(double t) {
    for (const Load& l : model_.loads()) {
        double f = l.mean + harmonics_value(l.harmonics, t);
        // Engine orders of the absolute crank angle. Its size (hundreds of rad) only costs
        // ulps in the cosine's argument; no state or tolerance sees it. No reduction
        // modulo 2 pi: a half order is not 2 pi periodic in theta.
        if (l.reference >= 0) f += orders_value(l.orders, absolute_position(l.reference, t));
        gen_force_[l.dof] += f;
    }
    for (size_t e = 0; e < elements_.size(); ++e) {
        const ElementSlot& s = elements_[e];
        const LawOutput out = s.law->evaluate(law_input(e, t));
        law_out_[e] = out;
        for (const Term& term : s.terms) gen_force_[term.dof] -= term.coef * out.force;
        if (s.phase_dof >= 0) gen_force_[s.phase_dof] += out.phase_force;
    }
}

bool Network::derivatives(double t, const double* y, double* ydot) {
    fill_kinematics(t, y);
    evaluate_elements(t);
    apply_constraints();
    bool finite = true;
    for (int s = 0; s < num_free_; ++s) {
        const DofSlot& d = dofs_[free_dofs_[s]];
        ydot[s] = y[num_free_ + s];
        ydot[num_free_ + s] = gen_force_[free_dofs_[s]] * d.inv_inertia - d.nominal.acceleration;
        finite = finite && std::isfinite(ydot[num_free_ + s]) && std::isfinite(ydot[s]);
    }
    return finite;
}

void Network::jacobian(double t, const double* y, double* jac, int ld) {
    fill_kinematics(t, y);
    evaluate_elements(t);
    const int n = num_free_;
    for (int c = 0; c < 2 * n; ++c)
        for (int r = 0; r < 2 * n; ++r) jac[c * ld + r] = 0.0;
    for (int s = 0; s < n; ++s) jac[(n + s) * ld + s] = 1.0;  // d(d')/dv = I
    // d(v'_i)/d(d_j) = -c_i c_j (df/ddelta) / J_i, likewise for v_j with df/drate.
    for (size_t e = 0; e < elements_.size(); ++e) {
        const ElementSlot& s = elements_[e];
        const LawOutput& out = law_out_[e];
        for (size_t a = 0; a < s.terms.size(); ++a) {
            const int ra = s.state[a];
            if (ra < 0) continue;
            const double scale = -s.terms[a].coef * dofs_[s.terms[a].dof].inv_inertia;
            for (size_t b = 0; b < s.terms.size(); ++b) {
                const int cb = s.state[b];
                if (cb < 0) continue;
                const double cc = scale * s.terms[b].coef;
                jac[cb * ld + n + ra] += cc * out.d_delta;
                jac[(n + cb) * ld + n + ra] += cc * out.d_rate;
            }
            // A law of the phase DOF's angle and speed (a mesh's stiffness and error in
            // the pinion angle): d(v'_a)/d(d_phase) = -c_a (df/dphase) / J_a, likewise for
            // the speed. Nothing for a prescribed phase DOF: its motion is no state.
            const int cp = s.phase_state;
            if (cp >= 0) {
                jac[cp * ld + n + ra] += scale * out.d_phase;
                jac[(n + cp) * ld + n + ra] += scale * out.d_phase_rate;
            }
        }
        // The law's own force on the phase DOF (LawOutput::phase_force): its row.
        const int rp = s.phase_state;
        if (rp >= 0 && s.phase_dof >= 0) {
            const double inv = dofs_[s.phase_dof].inv_inertia;
            for (size_t b = 0; b < s.terms.size(); ++b) {
                const int cb = s.state[b];
                if (cb < 0) continue;
                const double cc = inv * s.terms[b].coef;
                jac[cb * ld + n + rp] += cc * out.phase_force_d_delta;
                jac[(n + cb) * ld + n + rp] += cc * out.phase_force_d_rate;
            }
            jac[rp * ld + n + rp] += inv * out.phase_force_d_phase;
            jac[(n + rp) * ld + n + rp] += inv * out.phase_force_d_phase_rate;
        }
    }
    // Angle loads: d(v'_i)/d(d_ref) = (dT/dtheta_ref) / J_i (d theta_ref / d d_ref = 1).
    // A prescribed reference is no state: its angle is a function of time only.
    for (const Load& l : model_.loads()) {
        if (l.reference < 0) continue;
        const int col = dofs_[l.reference].state;
        const int row = dofs_[l.dof].state;
        if (col < 0 || row < 0) continue;
        const double slope = evaluate_orders(l.orders, absolute_position(l.reference, t)).slope;
        jac[col * ld + n + row] += slope * dofs_[l.dof].inv_inertia;
    }
    project_jacobian(jac, ld);
}

void Network::surfaces(double t, const double* y, double* g) {
    if (num_surfaces_ == 0) return;
    fill_surface_kinematics(t, y);
    for (size_t e = 0; e < elements_.size(); ++e)
        if (elements_[e].law->num_surfaces() > 0)
            elements_[e].law->surfaces(law_input(e, t), g + elements_[e].surface_offset);
    if (!friction_.empty()) friction_surfaces(t, y, g);
}

int Network::update_modes(double t, const double* y, const int* crossing,
                          std::vector<Event>* changes) {
    if (num_surfaces_ == 0) return 0;
    fill_kinematics(t, y);
    int changed = 0;
    for (size_t e = 0; e < elements_.size(); ++e) {
        const Element& law = *elements_[e].law;
        if (law.num_surfaces() == 0) continue;
        LawInput in = law_input(e, t);
        const int mode = law.mode_for(in, crossing + elements_[e].surface_offset);
        if (mode == modes_[e]) continue;
        const int from = law.reported_mode(in);
        in.mode = mode;
        const int to = law.reported_mode(in);
        modes_[e] = mode;
        // Only a change of the reported mode (contact side, stage) is an event; a change
        // inside it (a mesh's tooth pair entering the contact zone) is applied silently.
        if (from != to) {
            if (changes) changes->push_back(Event{t, static_cast<int>(e), from, to, in.rate});
            ++changed;
        }
    }
    // The slip states last: the constraint forces they test read the stages just set.
    if (!friction_.empty()) changed += resolve_friction(t, crossing, changes);
    return changed;
}

int Network::start_modes(double t, const double* y, const int* crossing,
                         std::vector<Event>* changes, std::vector<int>* undecided) {
    if (undecided) undecided->clear();
    if (num_surfaces_ == 0) return 0;
    const size_t m = static_cast<size_t>(num_surfaces_);
    start_g_.resize(m);
    start_dir_.assign(crossing, crossing + m);
    surfaces(t, y, start_g_.data());
    bool any_zero = false;
    for (size_t i = 0; i < m; ++i)
        any_zero = any_zero || (start_g_[i] == 0.0 && start_dir_[i] == 0);
    if (any_zero) {
        // The accelerations in the current modes: on a surface at rest the contact
        // force is zero on both sides (the laws are continuous there), so the
        // provisional mode does not bias them; a moving surface is decided by its rate.
        start_ydot_.resize(static_cast<size_t>(num_states()));
        derivatives(t, y, start_ydot_.data());  // also fill_kinematics for law_input
        start_dg_.resize(m);
        start_d2g_.resize(m);
        for (size_t e = 0; e < elements_.size(); ++e) {
            const ElementSlot& s = elements_[e];
            const int count = s.law->num_surfaces();
            if (count == 0) continue;
            bool zero_here = false;
            for (int i = 0; i < count; ++i) {
                const size_t at = static_cast<size_t>(s.surface_offset + i);
                zero_here = zero_here || (start_g_[at] == 0.0 && start_dir_[at] == 0);
            }
            if (!zero_here) continue;
            double accel = 0.0;
            for (const Term& term : s.terms)
                accel += term.coef * absolute_acceleration(term.dof, start_ydot_.data());
            const double phase_accel =
                s.phase_dof >= 0 ? absolute_acceleration(s.phase_dof, start_ydot_.data()) : 0.0;
            s.law->surface_rates(law_input(e, t), accel, phase_accel,
                                 start_dg_.data() + s.surface_offset,
                                 start_d2g_.data() + s.surface_offset);
            for (int i = 0; i < count; ++i) {
                const size_t at = static_cast<size_t>(s.surface_offset + i);
                if (!(start_g_[at] == 0.0 && start_dir_[at] == 0)) continue;
                const double dg = start_dg_[at], d2g = start_d2g_[at];
                if (dg != 0.0)
                    start_dir_[at] = dg > 0.0 ? 1 : -1;
                else if (d2g != 0.0)
                    start_dir_[at] = d2g > 0.0 ? 1 : -1;
                else if (undecided)
                    undecided->push_back(static_cast<int>(at));
            }
        }
    }
    return update_modes(t, y, start_dir_.data(), changes);
}

bool Network::settle_undecided(double t, const double* y, std::vector<int>& undecided,
                               std::vector<Event>* changes, int* reported) {
    *reported = 0;
    if (undecided.empty()) return false;
    const size_t m = static_cast<size_t>(num_surfaces_);
    start_g_.resize(m);
    surfaces(t, y, start_g_.data());
    start_dir_.assign(m, 0);
    bool left = false;
    std::vector<int> still;
    for (int i : undecided) {
        const double g = start_g_[static_cast<size_t>(i)];
        if (g == 0.0) {
            still.push_back(i);
        } else {
            start_dir_[static_cast<size_t>(i)] = g > 0.0 ? 1 : -1;
            left = true;
        }
    }
    undecided.swap(still);
    if (!left) return false;
    const std::vector<int> before = modes_;
    *reported = update_modes(t, y, start_dir_.data(), changes);
    return modes_ != before;
}

void Network::surfaces_and_slopes(double t, const double* y, double* g, double* dg) {
    if (num_surfaces_ == 0) return;
    fill_surface_kinematics(t, y);
    start_d2g_.resize(static_cast<size_t>(num_surfaces_));
    for (size_t e = 0; e < elements_.size(); ++e) {
        const ElementSlot& s = elements_[e];
        if (s.law->num_surfaces() == 0) continue;
        const LawInput in = law_input(e, t);
        s.law->surfaces(in, g + s.surface_offset);
        s.law->surface_rates(in, 0.0, 0.0, dg + s.surface_offset,
                             start_d2g_.data() + s.surface_offset);
    }
    if (!friction_.empty()) {
        // No slopes for the friction surfaces (they need the accelerations): the graze
        // check passes them by.
        friction_surfaces(t, y, g);
        std::fill(dg + element_surfaces_, dg + num_surfaces_, 0.0);
    }
}

double Network::switching_horizon(double t, const double* y, const double* ydot) {
    // An exact friction's rate surface has no distance to bound the time to it: the
    // fixed step cap throughout (the one place the tanh law is cheaper).
    if (!friction_.empty()) return 0.0;
    fill_surface_kinematics(t, y);  // with the prescribed accelerations where surfaces need them
    double horizon = std::numeric_limits<double>::infinity();
    for (size_t e = 0; e < elements_.size(); ++e) {
        const ElementSlot& s = elements_[e];
        if (s.law->num_surfaces() == 0) continue;
        double accel = 0.0;
        for (const Term& term : s.terms) accel += term.coef * absolute_acceleration(term.dof, ydot);
        horizon = std::min(horizon, s.law->time_to_surface(law_input(e, t), accel));
        if (horizon == 0.0) break;
    }
    return horizon;
}

double Network::absolute_acceleration(int dof, const double* ydot) const {
    const DofSlot& d = dofs_[static_cast<size_t>(dof)];
    return d.state >= 0 ? free_acceleration(dof, ydot)
                        : d.nominal.acceleration + dev_acc_[static_cast<size_t>(dof)];
}

double Network::free_acceleration(int dof, const double* ydot) const {
    const DofSlot& d = dofs_[static_cast<size_t>(dof)];
    return ydot[num_free_ + d.state] + d.nominal.acceleration;
}

double Network::prescribed_accel_square_integral(int dof, double t0, double t1) const {
    return harmonics_accel_square_integral(*dofs_[static_cast<size_t>(dof)].harmonics, t0, t1);
}

void Network::record(double t, const double* y, Solution& out, long k) {
    fill_kinematics(t, y);
    evaluate_elements(t);
    apply_constraints();
    const long cap = out.capacity;
    out.t[k] = t;
    for (size_t i = 0; i < dofs_.size(); ++i) {
        const DofSlot& d = dofs_[i];
        const size_t at = i * cap + k;
        out.position[at] = d.nominal.at(t) + dev_pos_[i];
        out.velocity[at] = d.nominal.rate(t) + dev_vel_[i];
        if (d.state >= 0) {
            out.acceleration[at] = gen_force_[i] * d.inv_inertia;
        } else {
            out.acceleration[at] = dev_acc_[i];
            // The torque/force the drive must supply: J*q'' minus what the elements apply.
            out.reaction[at] = d.inertia * dev_acc_[i] - gen_force_[i];
        }
    }
    for (size_t e = 0; e < elements_.size(); ++e) {
        out.force[e * cap + k] = law_out_[e].force;
        out.mode[e * cap + k] =
            static_cast<signed char>(elements_[e].law->reported_mode(law_input(e, t)));
    }
}

}  // namespace gearcore
