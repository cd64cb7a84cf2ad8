// Linearization at rest: mass, stiffness and damping matrices over the free DOFs.
#pragma once

#include <Eigen/Dense>

#include "gearcore/model.hpp"

namespace gearcore {

struct LinearMatrices {
    Eigen::VectorXd mass;                   // diagonal of M
    Eigen::MatrixXd stiffness;              // K = sum over elements of k * c c^T
    Eigen::MatrixXd damping;                // C = sum over elements of c_v * c c^T
    std::vector<int> free_dofs;             // model DOF index of each row
    int rigid_body_modes = 0;               // from connectivity, not from eigenvalues
    std::vector<double> element_stiffness;  // k used per element (model order)
};

// Where to linearize. By default at rest: every element's rest_stiffness() and
// rest_damping() (clearances closed, the clutch in its idle stage).
struct LinearizationPoint {
    // Clearances (backlash) open: they contribute no stiffness or damping.
    bool open_clearances = false;
    // Per element (model order), the deflection of the operating point; NaN: at rest.
    // The stiffness is then the law's slope there, in the mode the deflection implies
    // (a clutch stage, a contact flank); the damping stays the viscous rest value (a
    // regularized friction's slope is no damping coefficient).
    std::vector<double> deflection;
};

LinearMatrices linearize(const Model& model, const LinearizationPoint& point);

// Prescribed DOFs are held fixed. Rigid-body modes: one per connected group of free DOFs
// whose elements all admit a consistent rigid motion (ratios propagated through each
// element's coefficients) and none of which ties the group to ground or to a
// prescribed DOF.
LinearMatrices linearize_at_rest(const Model& model);

// Undamped natural frequencies in rad/s, ascending, rigid-body modes excluded.
Eigen::VectorXd natural_frequencies(const Model& model);

}  // namespace gearcore
