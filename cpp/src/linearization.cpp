#include "gearcore/linearization.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "gearcore/elements/clearance.hpp"

namespace gearcore {

namespace {

struct StiffLink {
    std::vector<int> rows;  // free-DOF rows of the element's terms
    std::vector<double> coefs;
    bool grounded;  // acts against ground or a prescribed DOF
};

int find_root(std::vector<int>& parent, int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
}

// One rigid-body mode per group of DOFs coupled by stiffness whose couplings admit a
// motion u with c^T u = 0 for every element, none grounding the group.
int count_rigid_body_modes(int n, const std::vector<StiffLink>& links) {
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    for (const StiffLink& l : links)
        for (size_t k = 1; k < l.rows.size(); ++k)
            parent[find_root(parent, l.rows[k])] = find_root(parent, l.rows[0]);

    int modes = 0;
    for (int root = 0; root < n; ++root) {
        if (find_root(parent, root) != root) continue;
        std::vector<double> u(n, std::nan(""));
        u[root] = 1.0;
        bool grounded = false;
        for (bool progress = true; progress;) {
            progress = false;
            for (const StiffLink& l : links) {
                if (find_root(parent, l.rows[0]) != root) continue;
                grounded = grounded || l.grounded;
                int unknown = -1, unknowns = 0;
                double known = 0.0;
                for (size_t k = 0; k < l.rows.size(); ++k) {
                    if (std::isnan(u[l.rows[k]])) {
                        unknown = static_cast<int>(k);
                        ++unknowns;
                    } else {
                        known += l.coefs[k] * u[l.rows[k]];
                    }
                }
                if (unknowns == 1) {
                    u[l.rows[unknown]] = -known / l.coefs[unknown];
                    progress = true;
                }
            }
        }
        if (grounded) continue;
        bool consistent = true;
        for (const StiffLink& l : links) {
            if (find_root(parent, l.rows[0]) != root) continue;
            double sum = 0.0, mag = 0.0;
            for (size_t k = 0; k < l.rows.size(); ++k) {
                const double v = std::isnan(u[l.rows[k]]) ? 0.0 : l.coefs[k] * u[l.rows[k]];
                sum += v;
                mag += std::abs(v);
            }
            consistent = consistent && std::abs(sum) <= 1e-9 * mag;
        }
        modes += consistent ? 1 : 0;
    }
    return modes;
}

}  // namespace

LinearMatrices linearize_at_rest(const Model& model) { return linearize(model, {}); }

namespace {

// By type, not by kind(): an element's kind is a free-form name.
bool is_clearance(const Element& e) { return dynamic_cast<const Clearance*>(&e) != nullptr; }

// Stiffness of element e at the operating point: its rest value, zero for an open
// clearance, or the law's slope at the given deflection in the mode it implies.
double stiffness_at(const Element& e, size_t index, const LinearizationPoint& point) {
    if (point.open_clearances && is_clearance(e)) return 0.0;
    if (index >= point.deflection.size() || std::isnan(point.deflection[index]))
        return e.rest_stiffness();
    LawInput in;
    in.delta = point.deflection[index];
    const std::vector<int> no_crossing(static_cast<size_t>(std::max(e.num_surfaces(), 1)), 0);
    in.mode = e.mode_for(in, no_crossing.data());
    return e.evaluate(in).d_delta;
}

}  // namespace

LinearMatrices linearize(const Model& model, const LinearizationPoint& point) {
    model.check_complete();
    if (!point.deflection.empty() && point.deflection.size() != model.elements().size())
        throw std::invalid_argument("linearize: deflection must have one entry per element (" +
                                    std::to_string(model.elements().size()) + "), got " +
                                    std::to_string(point.deflection.size()));
    const auto& dofs = model.dofs();
    std::vector<int> row(dofs.size(), -1);
    LinearMatrices lin;
    for (size_t i = 0; i < dofs.size(); ++i) {
        if (dofs[i].prescribed) continue;
        row[i] = static_cast<int>(lin.free_dofs.size());
        lin.free_dofs.push_back(static_cast<int>(i));
    }
    const int n = static_cast<int>(lin.free_dofs.size());
    lin.mass.resize(n);
    for (int r = 0; r < n; ++r) lin.mass[r] = dofs[lin.free_dofs[r]].inertia;
    lin.stiffness = Eigen::MatrixXd::Zero(n, n);
    lin.damping = Eigen::MatrixXd::Zero(n, n);

    std::vector<StiffLink> links;
    for (size_t index = 0; index < model.elements().size(); ++index) {
        const ElementPtr& e = model.elements()[index];
        const bool open = point.open_clearances && is_clearance(*e);
        const double k = stiffness_at(*e, index, point);
        const double c = open ? 0.0 : e->rest_damping();
        lin.element_stiffness.push_back(k);
        StiffLink link{{}, {}, false};
        for (const Term& t : e->terms()) {
            if (row[t.dof] < 0) {
                link.grounded = true;
                continue;
            }
            link.rows.push_back(row[t.dof]);
            link.coefs.push_back(t.coef);
        }
        if (link.rows.size() == 1) link.grounded = true;
        for (size_t a = 0; a < link.rows.size(); ++a)
            for (size_t b = 0; b < link.rows.size(); ++b) {
                const double cc = link.coefs[a] * link.coefs[b];
                lin.stiffness(link.rows[a], link.rows[b]) += k * cc;
                lin.damping(link.rows[a], link.rows[b]) += c * cc;
            }
        if (k > 0.0 && !link.rows.empty()) links.push_back(std::move(link));
    }
    lin.rigid_body_modes = count_rigid_body_modes(n, links);
    return lin;
}

Eigen::VectorXd natural_frequencies(const Model& model) {
    const LinearMatrices lin = linearize_at_rest(model);
    const int n = static_cast<int>(lin.mass.size());
    const Eigen::MatrixXd m = lin.mass.asDiagonal();
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(lin.stiffness, m,
                                                                  Eigen::EigenvaluesOnly);
    const int flexible = n - lin.rigid_body_modes;
    Eigen::VectorXd omega(flexible);
    for (int k = 0; k < flexible; ++k)
        omega[k] = std::sqrt(std::max(0.0, eig.eigenvalues()[lin.rigid_body_modes + k]));
    return omega;
}

}  // namespace gearcore
