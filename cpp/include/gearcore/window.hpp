// The output samples a time window covers: one rule for every caller (Solution.window,
// Recording.window, the sweep's reducers and their up-front check).
#pragma once

namespace gearcore {

enum class WindowStatus { ok, outside, too_few };

// Samples first..last (inclusive) of a window, or why there are none.
struct SampleWindow {
    long first = 0;
    long last = 0;
    WindowStatus status = WindowStatus::ok;
};

// The window [t_from, t_to] (s) on n >= 2 increasing sample times time(0..n-1), spaced
// time(1) - time(0): each edge goes to the first sample at or after it minus half a
// period (the nearest sample; an exact tie to the earlier one). The window must be
// increasing and lie within half a period of the first and last samples (`outside`),
// and hold at least two samples (`too_few`). `time` is any callable long -> double: an
// array of output times, or a uniform grid (no array needed to check a sweep's windows).
template <class TimeAt>
SampleWindow sample_window(const TimeAt& time, long n, double t_from, double t_to) {
    SampleWindow w;
    if (n < 2) {
        w.status = WindowStatus::too_few;
        return w;
    }
    const double half = 0.5 * (time(1) - time(0));
    if (!(time(0) - half <= t_from && t_from < t_to && t_to <= time(n - 1) + half)) {
        w.status = WindowStatus::outside;
        return w;
    }
    auto index = [&](double v) {  // the first i with time(i) >= v - half, at most n - 1
        long lo = 0, hi = n;
        while (lo < hi) {
            const long mid = lo + (hi - lo) / 2;
            if (time(mid) < v - half)
                lo = mid + 1;
            else
                hi = mid;
        }
        return lo < n ? lo : n - 1;
    };
    w.first = index(t_from);
    w.last = index(t_to);
    if (w.last <= w.first) w.status = WindowStatus::too_few;
    return w;
}

// A uniform output grid: t0 + i dt, its last sample exactly t_last (as the solver writes).
struct UniformGrid {
    double t0 = 0.0;
    double dt = 0.0;
    long n = 0;
    double t_last = 0.0;
    double operator()(long i) const {
        return i == n - 1 ? t_last : t0 + static_cast<double>(i) * dt;
    }
};

}  // namespace gearcore
