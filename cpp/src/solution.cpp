#include "gearcore/solution.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "validate.hpp"

namespace gearcore {

void Solution::allocate(long samples, int dofs, int elements) {
    capacity = samples;
    filled = 0;
    const auto n = static_cast<size_t>(samples);
    t.assign(n, 0.0);
    position.assign(n * dofs, 0.0);
    velocity.assign(n * dofs, 0.0);
    acceleration.assign(n * dofs, 0.0);
    acceleration_square_integral.assign(n * dofs, 0.0);
    reaction.assign(n * dofs, 0.0);
    force.assign(n * elements, 0.0);
    mode.assign(n * elements, 0);
}

double output_bytes_per_sample(std::size_t dofs, std::size_t elements) {
    const auto d = static_cast<double>(dofs), e = static_cast<double>(elements);
    return 8.0 * (1.0 + 5.0 * d + e) + e;
}

double exact_rms(const double* square_integral, const double* t, long n, long first, long last) {
    if (!(0 <= first && first < last && last < n))
        invalid("exact RMS: samples " + std::to_string(first) + ".." + std::to_string(last) +
                " must be increasing within the " + std::to_string(n) + " computed");
    // The integral is monotone; rounding may leave a tiny negative difference.
    return std::sqrt(std::max(square_integral[last] - square_integral[first], 0.0) /
                     (t[last] - t[first]));
}

double exact_rms(const Solution& sol, int dof, long first, long last) {
    if (!sol.exact_rms)
        invalid("exact RMS: the run was simulated without exact_rms (no acceleration^2 integral)");
    if (dof < 0 || dof >= static_cast<int>(sol.dof_names.size()))
        invalid("exact RMS: no DOF " + std::to_string(dof));
    return exact_rms(sol.acceleration_square_integral.data() +
                         static_cast<size_t>(dof) * static_cast<size_t>(sol.capacity),
                     sol.t.data(), sol.filled, first, last);
}

}  // namespace gearcore
