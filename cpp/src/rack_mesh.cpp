#include "gearcore/elements/rack_mesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "validate.hpp"

namespace gearcore {

namespace {

constexpr double kPi = 3.14159265358979323846;

using Cubic = std::array<double, 4>;

double poly(const Cubic& c, double u) { return c[0] + u * (c[1] + u * (c[2] + u * c[3])); }

// The smallest value of the cubic on [0, h]: its ends and the roots of its derivative
// inside (exact, so that no dip between samples is missed).
double cubic_min(const Cubic& c, double h) {
    double out = std::min(poly(c, 0.0), poly(c, h));
    const double a = 3.0 * c[3], b = 2.0 * c[2], d = c[1];  // c' = a u^2 + b u + d
    auto consider = [&](double u) {
        if (u > 0.0 && u < h) out = std::min(out, poly(c, u));
    };
    if (a == 0.0) {
        if (b != 0.0) consider(-d / b);
    } else {
        const double disc = b * b - 4.0 * a * d;
        if (disc >= 0.0) {
            const double s = std::sqrt(disc);
            consider((-b + s) / (2.0 * a));
            consider((-b - s) / (2.0 * a));
        }
    }
    return out;
}

std::string tooth_text(long tooth) { return std::to_string(tooth); }

// A limit fraction as written in rack_mesh.hpp (0.05, not format_value's 17 digits).
std::string fraction_text(double f) {
    std::ostringstream os;
    os << f;
    return os.str();
}

void require_tooth_index(long tooth, const std::string& what, const std::string& where) {
    if (std::llabs(static_cast<long long>(tooth)) > kMaxRackToothIndex)
        invalid(where + ": " + what + " must lie within +-2^53 (a rack tooth index), got " +
                tooth_text(tooth));
}

// The pitch deviations that are deviations (non-zero), by increasing tooth.
std::vector<RackPitchDeviation> sorted_deviations(const RackMeshSpec& spec) {
    std::vector<RackPitchDeviation> out;
    for (const RackPitchDeviation& d : spec.pitch_deviations)
        if (d.deviation != 0.0) out.push_back(d);
    std::sort(out.begin(), out.end(), [](const RackPitchDeviation& a, const RackPitchDeviation& b) {
        return a.tooth < b.tooth;
    });
    return out;
}

// Cumulative sums of the sorted deviations (P_j from the j-th deviated tooth on).
std::vector<double> cumulative(const std::vector<RackPitchDeviation>& sorted) {
    std::vector<double> out;
    out.reserve(sorted.size());
    double sum = 0.0;
    for (const RackPitchDeviation& d : sorted) out.push_back(sum += d.deviation);
    return out;
}

double position_error(const std::vector<RackPitchDeviation>& sorted, const std::vector<double>& cum,
                      long tooth) {
    // The last deviated tooth at or before `tooth`; none: no error yet.
    const auto it =
        std::upper_bound(sorted.begin(), sorted.end(), tooth,
                         [](long j, const RackPitchDeviation& d) { return j < d.tooth; });
    return it == sorted.begin() ? 0.0 : cum[static_cast<size_t>(it - sorted.begin()) - 1];
}

void validate_errors(const RackMeshSpec& s, const std::string& where) {
    const double pitch = s.rack_pitch;
    for (size_t k = 0; k < s.pitch_deviations.size(); ++k) {
        const RackPitchDeviation& d = s.pitch_deviations[k];
        const std::string at = "pitch_deviations[" + std::to_string(k) + "]";
        require_tooth_index(d.tooth, at + " tooth", where);
        require_finite(d.deviation, (at + " deviation").c_str(), where);
        if (std::abs(d.deviation) > kRackPitchLimit * pitch)
            invalid(where + ": " + at + " (tooth " + tooth_text(d.tooth) +
                    ") deviation = " + format_value(d.deviation) + " m exceeds the limit " +
                    fraction_text(kRackPitchLimit) +
                    " x rack_pitch = " + format_value(kRackPitchLimit * pitch) + " m");
        for (size_t i = 0; i < k; ++i)
            if (s.pitch_deviations[i].tooth == d.tooth)
                invalid(where + ": pitch_deviations[" + std::to_string(i) + "] and " + at +
                        " are both for tooth " + tooth_text(d.tooth) +
                        "; give each tooth's deviation once");
    }
    const std::vector<RackPitchDeviation> sorted = sorted_deviations(s);
    double worst_position = 0.0;
    for (double p : cumulative(sorted)) worst_position = std::max(worst_position, std::abs(p));
    if (worst_position > kRackPositionLimit * pitch)
        invalid(where + ": pitch_deviations: the cumulative tooth position error reaches " +
                format_value(worst_position) + " m, beyond the limit " +
                fraction_text(kRackPositionLimit) +
                " x rack_pitch = " + format_value(kRackPositionLimit * pitch) + " m");
    if (!sorted.empty()) {
        // One error per rack tooth from the first to the last deviated one (and one on
        // each side): refused before anything is allocated.
        const double span = static_cast<double>(sorted.back().tooth) -
                            static_cast<double>(sorted.front().tooth) + 3.0;
        if (span > static_cast<double>(s.max_teeth))
            invalid(where + ": pitch_deviations: the deviated rack teeth " +
                    tooth_text(sorted.front().tooth) + ".." + tooth_text(sorted.back().tooth) +
                    " need " + format_value(span) +
                    " per-pair errors, above the limit max_teeth = " + std::to_string(s.max_teeth) +
                    " (raise max_teeth to allow it)");
    }
    double worst = 0.0;
    for (size_t k = 0; k < s.centre_steps.size(); ++k) {
        const std::string at = "centre_steps[" + std::to_string(k) + "]";
        require_finite(s.centre_steps[k].position, (at + " position").c_str(), where);
        require_finite(s.centre_steps[k].step, (at + " step").c_str(), where);
        worst += std::abs(s.centre_steps[k].step);
    }
    for (size_t k = 0; k < s.centre_drifts.size(); ++k) {
        const RackCentreDrift& d = s.centre_drifts[k];
        const std::string at = "centre_drifts[" + std::to_string(k) + "]";
        require_finite(d.start, (at + " start").c_str(), where);
        require_finite(d.end, (at + " end").c_str(), where);
        require_finite(d.change, (at + " change").c_str(), where);
        if (!(d.end > d.start))
            invalid(where + ": " + at + ": the end " + format_value(d.end) +
                    " m must lie beyond the start " + format_value(d.start) + " m");
        worst += std::abs(d.change);
    }
    if (worst > kRackPitchLimit * pitch)
        invalid(where +
                ": centre_steps and centre_drifts: the centre-distance deviation can reach " +
                format_value(worst) + " m, beyond the limit " + fraction_text(kRackPitchLimit) +
                " x rack_pitch = " + format_value(kRackPitchLimit * pitch) + " m");
}

void validate(const RackMeshSpec& s, const std::string& where) {
    require_positive(s.base_radius, "base_radius", where);
    require_positive(s.pitch_radius, "pitch_radius", where);
    if (s.teeth < 1 || s.teeth > GearMesh::kMaxTeeth)
        invalid(where + ": teeth must be an integer in [1, " + std::to_string(GearMesh::kMaxTeeth) +
                "], got " + std::to_string(s.teeth));
    if (!(std::isfinite(s.pressure_angle) && s.pressure_angle > 0.0 &&
          s.pressure_angle < 0.5 * kPi))
        invalid(where + ": pressure_angle must lie in (0, pi/2) rad, got " +
                format_value(s.pressure_angle));
    // The rolling kinematics: delta = 0 must put the gear centre at xi = -r theta, so the
    // base radius is the pitch radius's projection on the line of action (a rack meshes
    // on the gear's reference pitch circle whatever its profile shift).
    const double rb = s.pitch_radius * std::cos(s.pressure_angle);
    if (std::abs(s.base_radius - rb) > 1e-9 * rb)
        invalid(where + ": base_radius " + format_value(s.base_radius) +
                " m must be pitch_radius cos(pressure_angle) = " + format_value(rb) + " m");
    require_positive(s.rack_pitch, "rack_pitch", where);
    // Pair n passes the pitch point one mesh period after pair n - 1, one rack tooth on.
    const double pitch = 2.0 * kPi * s.pitch_radius / s.teeth;
    if (std::abs(s.rack_pitch - pitch) > 1e-9 * pitch)
        invalid(where + ": rack_pitch " + format_value(s.rack_pitch) +
                " m must be the gear's pitch 2 pi pitch_radius / teeth = " + format_value(pitch) +
                " m");
    require_finite(s.pitch_point_phase, "pitch_point_phase", where);
    require_positive(s.face_width, "face_width", where);
    require_non_negative(s.backlash, "backlash", where);
    require_non_negative(s.damping, "damping", where);
    if (s.law != ContactLaw::elastobacklash && s.law != ContactLaw::kelvin_voigt)
        invalid(where + ": law must be elastobacklash or kelvin_voigt, got " +
                std::to_string(static_cast<int>(s.law)));
    require_finite(s.phase_offset, "phase_offset", where);
    require_tooth_index(s.rack_tooth, "rack_tooth", where);
    require_non_negative(s.jump_threshold, "jump_threshold", where);
    if (!(s.jump_width >= 1e-6 && s.jump_width <= 0.5))
        invalid(where +
                ": jump_width must lie in [1e-6, 0.5] (a fraction of the mesh period), got " +
                format_value(s.jump_width));
    if (s.max_teeth < 1)
        invalid(where + ": max_teeth must be positive, got " + std::to_string(s.max_teeth));
    validate_errors(s, where);
}

// 2 sin(alpha) Delta a on the mesh-phase interval [lo, lo + h] as a cubic in
// u = phi - lo. There xi(u) = xi0 - r u. No knot lies inside the interval, so each step
// is in or out for all of it, and each drift is constant (0 or its change) or inside its
// ramp, where w(u) = w0 + w1 u and its smoothstep S(w) = w^2 (3 - 2 w) is a cubic: its
// Taylor expansion about w0, S + S' w1 u + S''/2 (w1 u)^2 + S'''/6 (w1 u)^3, exactly.
Cubic offset_cubic(const RackMeshSpec& s, double lo, double h, double scale) {
    const double j0_pitch = static_cast<double>(s.rack_tooth) * s.rack_pitch;
    const double r = s.pitch_radius, s_p = s.pitch_point_phase;
    const double xi0 = j0_pitch - r * (lo - s_p);
    const double xi_mid = j0_pitch - r * (lo + 0.5 * h - s_p);  // decides in or out
    Cubic c{0.0, 0.0, 0.0, 0.0};
    for (const RackCentreStep& st : s.centre_steps)
        if (xi_mid >= st.position) c[0] += st.step;
    for (const RackCentreDrift& d : s.centre_drifts) {
        const double width = d.end - d.start;
        const double w_mid = (xi_mid - d.start) / width;
        if (w_mid <= 0.0) continue;
        if (w_mid >= 1.0) {
            c[0] += d.change;
            continue;
        }
        const double w0 = (xi0 - d.start) / width, w1 = -r / width;
        c[0] += d.change * (w0 * w0 * (3.0 - 2.0 * w0));
        c[1] += d.change * (6.0 * w0 * (1.0 - w0) * w1);
        c[2] += d.change * (3.0 * (1.0 - 2.0 * w0) * w1 * w1);
        c[3] += d.change * (-2.0 * w1 * w1 * w1);
    }
    for (double& v : c) v *= scale;
    return c;
}

}  // namespace

double rack_tooth_position(const RackMeshSpec& spec, long tooth) {
    const std::vector<RackPitchDeviation> sorted = sorted_deviations(spec);
    return position_error(sorted, cumulative(sorted), tooth);
}

double rack_centre_distance(const RackMeshSpec& spec, double xi) {
    double out = 0.0;
    for (const RackCentreStep& st : spec.centre_steps)
        if (xi >= st.position) out += st.step;
    for (const RackCentreDrift& d : spec.centre_drifts) {
        const double u = std::clamp((xi - d.start) / (d.end - d.start), 0.0, 1.0);
        out += d.change * u * u * (3.0 - 2.0 * u);
    }
    return out;
}

std::vector<double> rack_centre_knots(const RackMeshSpec& spec) {
    std::vector<double> out;
    for (const RackCentreStep& st : spec.centre_steps) out.push_back(st.position);
    for (const RackCentreDrift& d : spec.centre_drifts) {
        out.push_back(d.start);
        out.push_back(d.end);
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

GearMeshSpec rack_gear_mesh_spec(const RackMeshSpec& s, const std::string& where) {
    validate(s, where);
    const double ca = std::cos(s.pressure_angle), sa = std::sin(s.pressure_angle);
    GearMeshSpec g;
    g.base_radius_pinion = s.base_radius;
    g.base_radius_gear = 0.0;  // no gear DOF
    g.teeth_pinion = s.teeth;
    g.teeth_gear = 1;  // unused: rack teeth are indexed by the pair
    g.profile = s.profile;
    g.backlash = s.backlash;
    g.damping = s.damping;
    g.law = s.law;
    g.phase_offset = s.phase_offset;
    g.face_width = s.face_width;
    g.error_in_damping = s.error_in_damping;
    g.jump_threshold = s.jump_threshold;
    g.jump_width = s.jump_width;
    g.rack = true;

    // Pair n meets rack tooth j = rack_tooth - n: the errors of the teeth from the last
    // deviated + 1 down to the first deviated - 1 (pairs n ascending); GearMesh holds the
    // end values beyond the list (P = its total past the last deviated tooth, 0 before
    // the first).
    const std::vector<RackPitchDeviation> sorted = sorted_deviations(s);
    if (!sorted.empty()) {
        const std::vector<double> cum = cumulative(sorted);
        const long first = sorted.front().tooth, last = sorted.back().tooth;
        g.rack_errors.reserve(static_cast<size_t>(last - first + 3));
        for (long j = last + 1; j > first - 2; --j)
            g.rack_errors.push_back(ca * position_error(sorted, cum, j));
        g.rack_first_tooth = s.rack_tooth - (last + 1);
    }

    if (s.geometric) {
        // Contact starts where the rack's tip line crosses the line of action: the
        // approach r_b s_P before the pitch point, at r_b tan(alpha) from the base
        // tangency point.
        g.geometric = true;
        g.pressure_angle = s.pressure_angle;
        g.contact_start = s.base_radius * (std::tan(s.pressure_angle) - s.pitch_point_phase);
        if (!(g.contact_start > 0.0))
            invalid(where +
                    ": the rack's tip line reaches below the gear's base tangency point "
                    "(pitch_point_phase " +
                    format_value(s.pitch_point_phase) + " rad >= tan(pressure_angle))");
        // Each rack tooth's own centre distance, from one tooth before the first knot to
        // one after the last (constant beyond), per pair n = rack_tooth - j ascending.
        const std::vector<double> xk = rack_centre_knots(s);
        if (!xk.empty()) {
            const double lo = std::floor(xk.front() / s.rack_pitch) - 1.0;
            const double hi = std::ceil(xk.back() / s.rack_pitch) + 1.0;
            if (hi - lo + 1.0 > static_cast<double>(s.max_teeth))
                invalid(where + ": the centre-distance errors span " + format_value(hi - lo + 1.0) +
                        " rack teeth, above the limit max_teeth = " + std::to_string(s.max_teeth) +
                        " (raise max_teeth to allow it)");
            const long j_lo = static_cast<long>(lo), j_hi = static_cast<long>(hi);
            for (long j = j_hi; j >= j_lo; --j) {
                const double da = rack_centre_distance(s, static_cast<double>(j) * s.rack_pitch);
                if (s.backlash + 2.0 * sa * da < -1e-15)
                    invalid(where + ": the centre-distance deviation " + format_value(da) +
                            " m at rack tooth " + tooth_text(j) + " closes the backlash " +
                            format_value(s.backlash) + " m; it must stay non-negative");
                g.rack_centre.push_back(da);
            }
            g.rack_centre_first = s.rack_tooth - j_hi;
        }
        return g;
    }

    // The centre-distance offset: the knots in mesh phase phi = s_P + (j0 pitch - x)/r
    // (increasing phi runs down the rack), one mesh period of constant value added on
    // each side, and on each interval the exact cubic of 2 sin(alpha) Delta a.
    const std::vector<double> xk = rack_centre_knots(s);
    if (!xk.empty()) {
        const double j0_pitch = static_cast<double>(s.rack_tooth) * s.rack_pitch;
        std::vector<double> phis;
        phis.reserve(xk.size());
        for (double x : xk) phis.push_back(s.pitch_point_phase + (j0_pitch - x) / s.pitch_radius);
        std::sort(phis.begin(), phis.end());
        // Two positions a rounding apart meet in one phase: no interval between them.
        phis.erase(std::unique(phis.begin(), phis.end()), phis.end());
        const double p = 2.0 * kPi / s.teeth;
        MeshOffset& off = g.offset;
        off.knots.push_back(phis.front() - p);
        off.knots.insert(off.knots.end(), phis.begin(), phis.end());
        off.knots.push_back(phis.back() + p);
        double b_min = s.backlash, phi_min = off.knots.front();
        for (size_t i = 0; i + 1 < off.knots.size(); ++i) {
            const double lo = off.knots[i], h = off.knots[i + 1] - lo;
            const Cubic c = offset_cubic(s, lo, h, 2.0 * sa);
            off.backlash.push_back(c);
            off.error.push_back({0.0, 0.0, 0.0, 0.0});  // the pairs' error: unchanged
            const double low = s.backlash + cubic_min(c, h);
            if (low < b_min) {
                b_min = low;
                phi_min = lo;
            }
        }
        // GearMesh's own tolerance: rounding of a deviation that exactly closes it.
        if (b_min < -1e-15) {
            const double xi = j0_pitch - s.pitch_radius * (phi_min - s.pitch_point_phase);
            invalid(where + ": the centre-distance deviation closes the backlash " +
                    format_value(s.backlash) + " m: b + 2 sin(alpha) Delta a falls to " +
                    format_value(b_min) + " m (in the interval from xi = " + format_value(xi) +
                    " m down the rack); it must stay non-negative");
        }
    }
    return g;
}

}  // namespace gearcore
