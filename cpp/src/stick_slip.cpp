// Exact stick–slip friction in the network (gearcore/stick_slip.hpp): the stuck
// elements' constraint forces, their switching surfaces, Karnopp's stick rule at a root,
// and the projections that keep a stuck element's relative rate at zero.
//
// A stuck element e holds its relative acceleration at zero: delta_e'' = B_e^T a = 0 with
// a the absolute accelerations and B_e its arm vector (the terms' coefficients). Its
// friction is the force lambda_e in place of the law's +-T_f (generalized force
// -B_e lambda_e, as every element force). With every other force F in place, the free
// DOFs accelerate at M^-1 (F - B lambda), so for the stuck set S
//     (B_S^T M^-1 B_S) lambda = B_S^T M^-1 F + B_S,p^T a_p,
// a_p the prescribed DOFs' imposed accelerations: a k x k symmetric positive definite
// system (k stuck elements), refactorized only when the stuck set changes. The free
// accelerations become P M^-1 F + const, P = I - W B_S^T with W = M^-1 B_S (B^T M^-1 B)^-1,
// so the Jacobian's velocity rows are the unconstrained ones times P.
//
// Drift. Inside a stuck phase B_S^T v' = 0 holds in every evaluation, and with the
// projected Jacobian the Newton corrections keep B_S^T v exactly (to rounding): CVODE's
// linear multistep history preserves a linear invariant. What the root finder leaves (the
// rate at the located stick time, ~ tolerance) is removed by project_stuck at every
// (re)start, so the twist of a stuck element stays constant to rounding.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "network.hpp"
#include "validate.hpp"

namespace gearcore {

void Network::init_friction() {
    element_surfaces_ = num_surfaces_;
    for (size_t e = 0; e < elements_.size(); ++e) {
        const ElementSlot& s = elements_[e];
        if (!(s.law->friction_limit(LawInput{}) >= 0.0)) continue;
        bool free = false;
        for (int state : s.state) free = free || state >= 0;
        friction_.push_back({static_cast<int>(e), num_surfaces_, free});
        num_surfaces_ += 2;
        // Sliding until the first start decides from the motion: no constraint is
        // factorized before then.
        modes_[e] = friction_mode(0, 1);
    }
    lambda_.assign(friction_.size(), 0.0);
}

void Network::refresh_stuck() {
    stuck_now_.clear();
    for (size_t f = 0; f < friction_.size(); ++f)
        if (friction_slip(modes_[static_cast<size_t>(friction_[f].element)]) == 0 &&
            friction_[f].constrainable)
            stuck_now_.push_back(static_cast<int>(f));
    if (stuck_now_ == stuck_) return;
    stuck_ = stuck_now_;
    const Eigen::Index k = static_cast<Eigen::Index>(stuck_.size());
    if (k == 0) return;
    stuck_arms_.setZero(num_free_, k);
    for (Eigen::Index j = 0; j < k; ++j) {
        const ElementSlot& s = elements_[static_cast<size_t>(friction_[stuck_[j]].element)];
        for (size_t i = 0; i < s.terms.size(); ++i)
            if (s.state[i] >= 0) stuck_arms_(s.state[i], j) += s.terms[i].coef;
    }
    Eigen::MatrixXd scaled = stuck_arms_;  // M^-1 B
    for (int r = 0; r < num_free_; ++r)
        scaled.row(r) *= dofs_[static_cast<size_t>(free_dofs_[r])].inv_inertia;
    const Eigen::MatrixXd a = stuck_arms_.transpose() * scaled;
    stuck_matrix_.compute(a);
    // Dependent arms (two frictions on the same DOF combination, stuck together) leave
    // the split of the holding force between them undetermined: no rule here picks one.
    const double pivot = stuck_matrix_.vectorD().cwiseAbs().minCoeff();
    if (stuck_matrix_.info() != Eigen::Success ||
        !(pivot > 1e-12 * a.diagonal().cwiseAbs().maxCoeff())) {
        std::string names;
        for (int f : stuck_)
            names += (names.empty() ? "'" : ", '") +
                     elements_[static_cast<size_t>(friction_[f].element)].law->name() + "'";
        stuck_.clear();
        invalid("stick_slip friction: elements " + names +
                " stick at once on dependent combinations of the free DOFs, so the force "
                "each holds is statically undetermined; merge them into one element or give "
                "one friction_law 'tanh'");
    }
    stuck_gain_ = scaled * stuck_matrix_.solve(Eigen::MatrixXd::Identity(k, k));
    stuck_rhs_.resize(k);
}

void Network::apply_constraints() {
    if (friction_.empty()) return;
    refresh_stuck();
    std::fill(lambda_.begin(), lambda_.end(), 0.0);
    if (stuck_.empty()) return;
    // Relative acceleration of each stuck element without its friction: B^T a.
    for (size_t j = 0; j < stuck_.size(); ++j)
        stuck_rhs_[static_cast<Eigen::Index>(j)] =
            relative_acceleration(static_cast<size_t>(friction_[stuck_[j]].element));
    stuck_lambda_ = stuck_matrix_.solve(stuck_rhs_);
    for (size_t j = 0; j < stuck_.size(); ++j) {
        const int f = stuck_[j];
        const size_t e = static_cast<size_t>(friction_[f].element);
        const double lambda = stuck_lambda_[static_cast<Eigen::Index>(j)];
        lambda_[static_cast<size_t>(f)] = lambda;
        law_out_[e].force += lambda;
        for (const Term& term : elements_[e].terms) gen_force_[term.dof] -= term.coef * lambda;
    }
}

double Network::relative_acceleration(size_t e) const {
    double acc = 0.0;
    for (const Term& term : elements_[e].terms) {
        const size_t dof = static_cast<size_t>(term.dof);
        const DofSlot& d = dofs_[dof];
        acc += term.coef * (d.state >= 0 ? gen_force_[dof] * d.inv_inertia
                                         : d.nominal.acceleration + dev_acc_[dof]);
    }
    return acc;
}

void Network::evaluate_forces(double t) {
    std::fill(gen_force_.begin(), gen_force_.end(), 0.0);
    evaluate_elements(t);
    apply_constraints();
}

void Network::friction_surfaces(double t, const double* y, double* g) {
    bool any_stuck = false;
    for (const FrictionSlot& f : friction_)
        any_stuck = any_stuck || friction_slip(modes_[static_cast<size_t>(f.element)]) == 0;
    if (any_stuck) {
        // The constraint forces need every force: the root function costs an evaluation.
        fill_kinematics(t, y);
        evaluate_elements(t);
        apply_constraints();
    }
    for (size_t i = 0; i < friction_.size(); ++i) {
        const FrictionSlot& f = friction_[i];
        const size_t e = static_cast<size_t>(f.element);
        const LawInput in = law_input(e, t);
        double* out = g + f.surface;
        if (friction_slip(modes_[e]) == 0) {
            const double limit = elements_[e].law->friction_limit(in);
            out[0] = limit - lambda_[i];
            out[1] = limit + lambda_[i];
        } else {
            out[0] = in.rate;
            out[1] = 1.0;  // inactive while sliding
        }
    }
}

int Network::resolve_friction(double t, const int* crossing, std::vector<Event>* changes) {
    const size_t nf = friction_.size();
    std::vector<int> before(nf), candidate;
    bool evaluated = false;  // gen_force_ of the present modes, for a departure's sign
    for (size_t i = 0; i < nf; ++i) {
        const FrictionSlot& f = friction_[i];
        const size_t e = static_cast<size_t>(f.element);
        const int mode = modes_[e];
        before[i] = mode;
        const LawInput in = law_input(e, t);
        const double limit = elements_[e].law->friction_limit(in);
        const int slip = friction_slip(mode), base = friction_base(mode);
        const int c0 = crossing[f.surface], c1 = crossing[f.surface + 1];
        const int by_rate = in.rate > 0.0 ? 1 : in.rate < 0.0 ? -1 : 0;
        int next = slip;
        bool stick = false;
        if (!f.constrainable || !(limit > 0.0)) {
            // Nothing to hold (prescribed DOFs only, or no friction in this stage): it
            // slides with its rate, the side it crosses to deciding at a root, and at
            // rest the side its acceleration departs to (CVODE would not report it).
            next = c0 != 0 ? c0 : by_rate;
            if (next == 0) {
                if (!evaluated) evaluate_forces(t);
                evaluated = true;
                const double acc = relative_acceleration(e);
                next = acc > 0.0 ? 1 : acc < 0.0 ? -1 : (slip != 0 ? slip : 1);
            }
        } else if (!friction_started_) {
            // The first start: at rest relatively it may stick, else it slides.
            stick = by_rate == 0;
            next = by_rate;
        } else if (slip == 0) {
            // Stuck: a crossed limit breaks it away in the crossing's direction;
            // otherwise the test below (|lambda| <= T_f) stands.
            if (c0 < 0)
                next = 1;
            else if (c1 < 0)
                next = -1;
            else
                stick = true;
        } else {
            // Sliding: the rate reached zero (or sits there exactly, at rest).
            stick = c0 != 0 || by_rate == 0;
        }
        modes_[e] = friction_mode(base, stick ? 0 : next);
        if (stick) candidate.push_back(static_cast<int>(i));
    }
    friction_started_ = true;
    // Karnopp: the candidates stick if the forces holding them stay within +-T_f; the
    // worst offender slides (in the direction of its holding force) and the rest are
    // tested again, since its friction now acts on them.
    for (size_t round = 0; round <= candidate.size() && !candidate.empty(); ++round) {
        evaluate_forces(t);
        int worst = -1;
        double excess = 0.0;
        for (int i : candidate) {
            const size_t e = static_cast<size_t>(friction_[static_cast<size_t>(i)].element);
            if (friction_slip(modes_[e]) != 0) continue;
            const double over = std::abs(lambda_[static_cast<size_t>(i)]) -
                                elements_[e].law->friction_limit(law_input(e, t));
            if (over > excess) {
                excess = over;
                worst = i;
            }
        }
        if (worst < 0) break;
        const size_t e = static_cast<size_t>(friction_[static_cast<size_t>(worst)].element);
        modes_[e] = friction_mode(friction_base(modes_[e]),
                                  lambda_[static_cast<size_t>(worst)] > 0 ? 1 : -1);
    }
    int changed = 0;
    for (size_t i = 0; i < nf; ++i) {
        const size_t e = static_cast<size_t>(friction_[i].element);
        if (modes_[e] == before[i]) continue;
        LawInput in = law_input(e, t);
        in.mode = before[i];
        const int from = elements_[e].law->reported_mode(in);
        in.mode = modes_[e];
        const int to = elements_[e].law->reported_mode(in);
        if (changes) changes->push_back(Event{t, static_cast<int>(e), from, to, in.rate});
        ++changed;
    }
    return changed;
}

bool Network::project_stuck(double t, double* y) {
    if (friction_.empty()) return false;
    refresh_stuck();
    if (stuck_.empty()) return false;
    fill_kinematics(t, y);
    Eigen::VectorXd rate(static_cast<Eigen::Index>(stuck_.size()));
    for (size_t j = 0; j < stuck_.size(); ++j)
        rate[static_cast<Eigen::Index>(j)] =
            law_input(static_cast<size_t>(friction_[stuck_[j]].element), t).rate;
    if (rate.isZero(0.0)) return false;
    // v - W r: the velocity change of least kinetic energy (an impulse along the arms)
    // that zeroes every stuck rate r.
    const Eigen::VectorXd dv = stuck_gain_ * rate;
    for (int s = 0; s < num_free_; ++s) y[num_free_ + s] -= dv[s];
    return true;
}

void Network::project_jacobian(double* jac, int ld) {
    if (friction_.empty()) return;
    refresh_stuck();
    if (stuck_.empty()) return;
    const int n = num_free_;
    Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>> rows(jac + n, n, 2 * n,
                                                              Eigen::OuterStride<>(ld));
    const Eigen::MatrixXd along = stuck_arms_.transpose() * rows;  // B^T J_v
    rows.noalias() -= stuck_gain_ * along;
}

}  // namespace gearcore
