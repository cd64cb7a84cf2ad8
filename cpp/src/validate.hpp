// Argument checks shared by the core: one clear message naming the argument and value.
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace gearcore {

inline std::string format_value(double v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
}

[[noreturn]] inline void invalid(const std::string& message) {
    throw std::invalid_argument(message);
}

inline void require_finite(double v, const char* arg, const std::string& where) {
    if (!std::isfinite(v)) invalid(where + ": " + arg + " must be finite, got " + format_value(v));
}

inline void require_positive(double v, const char* arg, const std::string& where) {
    if (!(std::isfinite(v) && v > 0.0))
        invalid(where + ": " + arg + " must be a positive finite number, got " + format_value(v));
}

inline void require_non_negative(double v, const char* arg, const std::string& where) {
    if (!(std::isfinite(v) && v >= 0.0))
        invalid(where + ": " + arg + " must be a non-negative finite number, got " +
                format_value(v));
}

}  // namespace gearcore
