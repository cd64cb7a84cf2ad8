// The one window rule: nearest samples, half a period of slack at the ends, two samples.
#include <doctest/doctest.h>

#include <vector>

#include "gearcore/window.hpp"

using namespace gearcore;

TEST_CASE("sample_window: nearest samples, the same on an array and on a uniform grid") {
    const long n = 11;  // 0, 0.1, ..., 1.0
    const UniformGrid grid{0.0, 0.1, n, 1.0};
    std::vector<double> t(n);
    for (long i = 0; i < n; ++i) t[i] = grid(i);
    auto on_array = [&](double a, double b) {
        return sample_window([&](long i) { return t[i]; }, n, a, b);
    };
    const struct {
        double from, to;
        long first, last;
        WindowStatus status;
    } cases[] = {
        {0.0, 1.0, 0, 10, WindowStatus::ok},
        {0.26, 0.74, 3, 7, WindowStatus::ok},  // nearest: 0.3 and 0.7
        {0.24, 0.76, 2, 8, WindowStatus::ok},
        {-0.04, 1.04, 0, 10, WindowStatus::ok},  // within half a period of the ends
        {-0.06, 0.5, 0, 0, WindowStatus::outside},
        {0.5, 1.06, 0, 0, WindowStatus::outside},
        {0.5, 0.5, 0, 0, WindowStatus::outside},  // not increasing
        {0.31, 0.34, 3, 3, WindowStatus::too_few},
    };
    for (const auto& c : cases) {
        CAPTURE(c.from);
        CAPTURE(c.to);
        for (const SampleWindow& w :
             {sample_window(grid, n, c.from, c.to), on_array(c.from, c.to)}) {
            CHECK(w.status == c.status);
            if (c.status == WindowStatus::ok) {
                CHECK(w.first == c.first);
                CHECK(w.last == c.last);
            }
        }
    }
    CHECK(sample_window(grid, 1, 0.0, 1.0).status == WindowStatus::too_few);
}
