// The network's analytic Jacobian against central differences of its right-hand side,
// column by column, at state y and time t (the modes set from y first). Positions move a
// contact by nanometres (pos_step, relative); velocities need a larger step (vel_step)
// for the damping force to rise above the rounding of the contact force.
#pragma once

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "network.hpp"

inline void check_jacobian(gearcore::Network& net, const std::vector<double>& y, double t,
                           double pos_step = 1e-9, double vel_step = 1e-5) {
    const int n = net.num_states();
    std::vector<int> none(net.num_surfaces(), 0);
    net.update_modes(t, y.data(), none.data());
    std::vector<double> jac(static_cast<size_t>(n) * n), fp(n), fm(n);
    net.jacobian(t, y.data(), jac.data(), n);
    for (int j = 0; j < n; ++j) {
        const double h = (j < n / 2 ? pos_step : vel_step) * std::max(1.0, std::abs(y[j]));
        std::vector<double> yp = y, ym = y;
        yp[j] += h;
        ym[j] -= h;
        net.derivatives(t, yp.data(), fp.data());
        net.derivatives(t, ym.data(), fm.data());
        double col = 1.0;
        for (int r = 0; r < n; ++r) col = std::max(col, std::abs(jac[j * n + r]));
        for (int i = 0; i < n; ++i)
            CHECK_MESSAGE(jac[j * n + i] ==
                              doctest::Approx((fp[i] - fm[i]) / (2 * h)).epsilon(1e-5).scale(col),
                          "column " << j << " row " << i);
    }
}
