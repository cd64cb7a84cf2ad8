#include "gearcore/elements/gear_mesh.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "validate.hpp"

namespace gearcore {

namespace {

constexpr double kPi = 3.14159265358979323846;

double poly(const std::array<double, 4>& c, double u) {
    return c[0] + u * (c[1] + u * (c[2] + u * c[3]));
}
double poly_d(const std::array<double, 4>& c, double u) {
    return c[1] + u * (2.0 * c[2] + 3.0 * u * c[3]);
}
double poly_dd(const std::array<double, 4>& c, double u) { return 2.0 * c[2] + 6.0 * u * c[3]; }

// The same cubic in v = u - d (re-expanded about a later origin).
std::array<double, 4> shifted(const std::array<double, 4>& c, double d) {
    return {poly(c, d), poly_d(c, d), 0.5 * poly_dd(c, d), c[3]};
}

// Cubic Hermite on [0, h] from (p0, m0) to (p1, m1): C1 with both neighbours.
std::array<double, 4> hermite(double p0, double m0, double p1, double m1, double h) {
    const double dp = (p1 - p0) / h;
    return {p0, m0, (3.0 * dp - 2.0 * m0 - m1) / h, (m0 + m1 - 2.0 * dp) / (h * h)};
}

// Integral of the cubic over [0, h].
double integral(const std::array<double, 4>& c, double h) {
    return h * (c[0] + h * (c[1] / 2.0 + h * (c[2] / 3.0 + h * c[3] / 4.0)));
}

long floor_div(long a, long b) {
    long q = a / b;
    if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
    return q;
}

long positive_mod(long a, long b) { return ((a % b) + b) % b; }

// The smoothstep u^2 (3 - 2u) on [0, 1] and its first two derivatives.
void smoothstep(double u, double* h, double* dh, double* ddh) {
    *h = u * u * (3.0 - 2.0 * u);
    *dh = 6.0 * u * (1.0 - u);
    *ddh = 6.0 - 12.0 * u;
}

// The positive-flank contact law (clearance.cpp) for penetration p, rate r, stiffness k,
// damping c, with its partials in all four: the mesh's k and c vary with the phase.
struct Flank {
    double f = 0.0, fp = 0.0, fr = 0.0, fk = 0.0, fc = 0.0;
};

Flank flank(double p, double r, double k, double c, ContactLaw law) {
    const double fc = k * p;
    const double fd = c * r;
    if (law == ContactLaw::kelvin_voigt || fd < fc) {
        if (fc + fd <= 0.0) return {};
        return {fc + fd, k, c, p, r};
    }
    if (fc <= 0.0) return {};
    return {2.0 * fc, 2.0 * k, 0.0, 2.0 * p, 0.0};
}

// The involute parameter F(X) = beta + l / r_b of a point X = a m + b n relative to a base
// circle of radius rb at the origin (X = r_b m(beta) + l n(beta), n(beta) the
// counter-clockwise tangent: F is constant on that circle's involutes, F = l / r_b on the
// tangent line through (r_b, 0)), along a path a(u), b(u) given with its first two
// derivatives, and F's first two u-derivatives.
void involute_parameter(double a, double a1, double a2, double b, double b1, double b2, double rb,
                        double* f, double* f1, double* f2) {
    const double rho2 = a * a + b * b, rho2_1 = 2.0 * (a * a1 + b * b1);
    const double rho2_2 = 2.0 * (a1 * a1 + a * a2 + b1 * b1 + b * b2);
    const double cross = a * b1 - b * a1, cross1 = a * b2 - b * a2;
    const double angle = std::atan2(b, a), angle1 = cross / rho2,
                 angle2 = cross1 / rho2 - cross * rho2_1 / (rho2 * rho2);
    const double l = std::sqrt(std::max(rho2 - rb * rb, 0.0));
    const double l1 = rho2_1 / (2.0 * l), l2 = (0.5 * rho2_2 - l1 * l1) / l;
    const double tangent = std::atan2(l, rb), tangent1 = rb * l1 / rho2,
                 tangent2 = rb * (l2 * rho2 - l1 * rho2_1) / (rho2 * rho2);
    *f = angle - tangent + l / rb;
    *f1 = angle1 - tangent1 + l1 / rb;
    *f2 = angle2 - tangent2 + l2 / rb;
}

// The relief of a rack tooth's tip corner against the gear's involute (gear_mesh.hpp),
// u = s - s0 <= 0 of rolling before the corner reaches the line of action at l0 (m from
// the base tangency point), and its first two u-derivatives. In the frame (m, n) of the
// base tangency point the corner sits at a m + b n, a = r_b - r u sin(alpha),
// b = l0 + r u cos(alpha): it moves with the rack.
void rack_corner_relief(double rb, double alpha, double l0, double u, double* d, double* dd,
                        double* ddd) {
    const double r = rb / std::cos(alpha);
    const double a1 = -r * std::sin(alpha), b1 = r * std::cos(alpha);
    double f, f1, f2;
    involute_parameter(rb + a1 * u, a1, 0.0, l0 + b1 * u, b1, 0.0, rb, &f, &f1, &f2);
    *d = rb * f - l0 - rb * u;
    *dd = rb * f1 - rb;
    *ddd = rb * f2;
}

// Gear pairs, in the frame (m, n) of the pinion's base tangency point T1 (pinion centre
// O1 at the origin, T1 = r_b1 m, the gear's centre O2 = (r_b1 + r_b2) m + T1T2 n, T1T2 =
// (r_b1 + r_b2) tan(alpha) the line of action between the base circles).
// Before entry, u = s <= 0: the gear's tip corner, on the line of action at l_start when
// u = 0, turning clockwise about O2 by (r_b1 / r_b2) u, against the pinion's involute:
// D = r_b1 F1(Q) - l_start - r_b1 u.
void gear_entry_relief(double rb1, double rb2, double alpha, double l_start, double u, double* d,
                       double* dd, double* ddd) {
    const double t12 = (rb1 + rb2) * std::tan(alpha);
    const double ox = rb1 + rb2, oy = t12;
    const double qa = rb1 - ox, qb = l_start - oy;  // the corner from O2 at u = 0
    const double g = rb1 / rb2, th = g * u, c = std::cos(th), sn = std::sin(th);
    const double a = ox + qa * c + qb * sn, b = oy - qa * sn + qb * c;
    const double a1 = g * (-qa * sn + qb * c), b1 = g * (-qa * c - qb * sn);
    const double a2 = -g * g * (qa * c + qb * sn), b2 = -g * g * (-qa * sn + qb * c);
    double f, f1, f2;
    involute_parameter(a, a1, a2, b, b1, b2, rb1, &f, &f1, &f2);
    *d = rb1 * f - l_start - rb1 * u;
    *dd = rb1 * f1 - rb1;
    *ddd = rb1 * f2;
}

// Beyond the pinion's tip, u = s - L >= 0: its tip corner K, on the line of action at
// l_end when u = 0, turning counter-clockwise about O1 by u, against the gear's involute:
// D = r_b2 (F2(K) - F2(C)), F2 the gear's involute parameter, read in the frame turned by
// pi about O2 (X' = O2 - X, where the gear's tangency point is (r_b2, 0)), and on the line
// of action F2(C) = (T1T2 - l_end - r_b1 u) / r_b2.
void gear_tip_relief(double rb1, double rb2, double alpha, double l_end, double u, double* d,
                     double* dd, double* ddd) {
    const double t12 = (rb1 + rb2) * std::tan(alpha);
    const double c = std::cos(u), sn = std::sin(u);
    const double kx = rb1 * c - l_end * sn, ky = rb1 * sn + l_end * c;
    const double kx1 = -rb1 * sn - l_end * c, ky1 = rb1 * c - l_end * sn;
    const double a = rb1 + rb2 - kx, b = t12 - ky;
    double f, f1, f2;
    involute_parameter(a, -kx1, kx, b, -ky1, ky, rb2, &f, &f1, &f2);  // K'' = -K
    *d = rb2 * f - (t12 - l_end) + rb1 * u;
    *dd = rb2 * f1 + rb1;
    *ddd = rb2 * f2;
}

// The relief of the gear's tip corner against the rack's flank, u = s - L >= 0 beyond the
// tip, lt the tip's position on the line of action.
void gear_corner_relief(double rb, double lt, double u, double* d, double* dd, double* ddd) {
    const double su = std::sin(u), cu = std::cos(u);
    *d = rb * (u - su) + lt * (1.0 - cu);
    *dd = rb * (1.0 - cu) + lt * su;
    *ddd = rb * su + lt * cu;
}

// A corner contact outlasting a pair's tenancy would lose its force when its slot changes
// pair: the relief at the tenancy's blend must exceed this approach (m) besides the
// clearance a tooth's centre deviation takes: ten times a heavily loaded tooth's.
constexpr double kGeometricApproach = 1e-4;

std::vector<Term> mesh_terms(int pinion, int gear, const GearMeshSpec& spec) {
    std::vector<Term> terms{{pinion, spec.base_radius_pinion}};
    if (!spec.rack) terms.push_back({gear, -spec.base_radius_gear});
    terms.insert(terms.end(), spec.lateral.begin(), spec.lateral.end());
    return terms;
}

}  // namespace

GearMesh::GearMesh(std::string name, int pinion, int gear, GearMeshSpec spec)
    : Element(std::move(name), mesh_terms(pinion, gear, spec)), pinion_(pinion),
      spec_(std::move(spec)) {
    const std::string where = "gear mesh '" + this->name() + "'";
    require_positive(spec_.base_radius_pinion, "base_radius_pinion", where);
    if (!spec_.rack) require_positive(spec_.base_radius_gear, "base_radius_gear", where);
    if (spec_.teeth_pinion < 1)
        invalid(where + ": teeth_pinion must be a positive integer, got " +
                std::to_string(spec_.teeth_pinion));
    if (spec_.rack) spec_.teeth_gear = 1;  // unused: rack teeth are indexed by the pair
    if (spec_.teeth_gear < 1)
        invalid(where + ": teeth_gear must be a positive integer, got " +
                std::to_string(spec_.teeth_gear));
    // Tables per tooth are allocated below: refuse sizes no gear has before allocating
    // (INT_MAX teeth through the C API took 24 GB).
    for (int teeth : {spec_.teeth_pinion, spec_.teeth_gear})
        if (teeth > kMaxTeeth)
            invalid(where + ": at most " + std::to_string(kMaxTeeth) + " teeth per gear, got " +
                    std::to_string(teeth));
    require_non_negative(spec_.backlash, "backlash", where);
    require_non_negative(spec_.damping, "damping", where);
    require_finite(spec_.phase_offset, "phase_offset", where);
    require_non_negative(spec_.jump_threshold, "jump_threshold", where);
    if (!(spec_.jump_width >= 1e-6 && spec_.jump_width <= 0.5))
        invalid(where +
                ": jump_width must lie in [1e-6, 0.5] (a fraction of the mesh period), got " +
                format_value(spec_.jump_width));
    auto check_errors = [&](const std::vector<double>& v, int teeth, const char* what) {
        if (!v.empty() && static_cast<int>(v.size()) != teeth)
            invalid(where + ": " + what + " must have one value per tooth (" +
                    std::to_string(teeth) + "), got " + std::to_string(v.size()));
        for (double x : v) require_finite(x, what, where);
    };
    check_errors(spec_.pinion_errors, spec_.teeth_pinion, "pinion_errors");
    check_errors(spec_.gear_errors, spec_.teeth_gear, "gear_errors");
    if (spec_.rack) {
        if (!spec_.gear_errors.empty())
            invalid(where +
                    ": a rack has no periodic gear_errors; give rack_errors per rack tooth");
        for (double x : spec_.rack_errors) require_finite(x, "rack_errors", where);
        for (const ToothDefect& d : spec_.defects)
            if (d.on_gear) invalid(where + ": defects on a rack's teeth are not supported");
    }

    // The profile.
    const PairProfile& prof = spec_.profile;
    const size_t n_seg = prof.knots.size() < 2 ? 0 : prof.knots.size() - 1;
    if (n_seg == 0)
        invalid(where + ": profile needs at least two knots, got " +
                std::to_string(prof.knots.size()));
    if (prof.stiffness.size() != n_seg || prof.error.size() != n_seg)
        invalid(where + ": profile needs one stiffness and one error cubic per segment (" +
                std::to_string(n_seg) + "), got " + std::to_string(prof.stiffness.size()) +
                " and " + std::to_string(prof.error.size()));
    if (prof.knots[0] != 0.0)
        invalid(where + ": profile knots must start at 0 (the start of contact), got " +
                format_value(prof.knots[0]));
    for (size_t i = 0; i < n_seg; ++i) {
        require_finite(prof.knots[i + 1], "profile knot", where);
        if (!(prof.knots[i + 1] > prof.knots[i]))
            invalid(where + ": profile knots must increase, got " + format_value(prof.knots[i]) +
                    " then " + format_value(prof.knots[i + 1]));
        for (int c = 0; c < 4; ++c) {
            require_finite(prof.stiffness[i][c], "profile stiffness coefficient", where);
            require_finite(prof.error[i][c], "profile error coefficient", where);
        }
    }
    period_ = 2.0 * kPi / spec_.teeth_pinion;
    length_ = prof.knots.back();
    if (length_ < period_ * (1.0 - 1e-12))
        invalid(where +
                ": the contact ratio (contact length / mesh period) must be at least 1, got " +
                format_value(length_ / period_));
    k_pair_ = 0.0;
    double k_min = 0.0, e_max = 0.0;
    for (size_t i = 0; i < n_seg; ++i) {
        const double h = prof.knots[i + 1] - prof.knots[i];
        for (int q = 0; q <= 4; ++q) {
            const double kv = poly(prof.stiffness[i], h * q / 4.0);
            k_pair_ = std::max(k_pair_, kv);
            k_min = std::min(k_min, kv);
            e_max = std::max(e_max, std::abs(poly(prof.error[i], h * q / 4.0)));
        }
        k_mean_ += integral(prof.stiffness[i], h);
    }
    k_mean_ /= period_;
    if (!(k_pair_ > 0.0)) invalid(where + ": the profile stiffness must be positive somewhere");
    if (k_min < -1e-9 * k_pair_)
        invalid(where + ": the profile stiffness must not be negative, got " + format_value(k_min));
    for (size_t i = 1; i < n_seg; ++i) {
        const double left = poly(prof.error[i - 1], prof.knots[i] - prof.knots[i - 1]);
        const double right = prof.error[i][0];
        if (std::abs(left - right) > 1e-12 + 1e-9 * e_max)
            invalid(where +
                    ": the profile error must be continuous (a jump would be a Dirac "
                    "force in the damping), got " +
                    format_value(left) + " then " + format_value(right) +
                    " at s = " + format_value(prof.knots[i]));
    }
    // The mode packs 3 flank states per slot: a contact ratio beyond kMaxContactRatio
    // (no real gear exceeds ~4) would overflow it.
    if (!(length_ / period_ <= kMaxContactRatio))
        invalid(where + ": the contact ratio (contact length / mesh period) must be at most " +
                format_value(kMaxContactRatio) + ", got " + format_value(length_ / period_));
    slots_ = static_cast<int>(std::floor(length_ / period_ * (1.0 + 1e-12))) + 2;
    gap_ = slots_ * period_ - length_;
    if (spec_.geometric) {
        if (!spec_.offset.knots.empty())
            invalid(where +
                    ": a geometric mesh carries its centre distance per rack tooth "
                    "(rack_centre), not as an offset");
        if (!(std::isfinite(spec_.pressure_angle) && spec_.pressure_angle > 0.0 &&
              spec_.pressure_angle < 0.5 * kPi))
            invalid(where + ": pressure_angle must lie in (0, pi/2) rad, got " +
                    format_value(spec_.pressure_angle));
        require_positive(spec_.contact_start, "contact_start", where);
        if (!spec_.rack && !spec_.rack_centre.empty())
            invalid(where + ": rack_centre is a rack's (per rack tooth); a gear pair has none");
        double worst_closer = 0.0;
        for (double x : spec_.rack_centre) {
            require_finite(x, "rack_centre", where);
            worst_closer = std::max(worst_closer, -x);
            if (spec_.backlash + 2.0 * std::sin(spec_.pressure_angle) * x < -1e-15)
                invalid(where + ": a rack tooth's centre deviation " + format_value(x) +
                        " m closes the backlash " + format_value(spec_.backlash) + " m");
        }
        const double rb = spec_.base_radius_pinion, sa = std::sin(spec_.pressure_angle);
        const double l0 = spec_.contact_start - worst_closer / sa;
        if (!(l0 > 0.0))
            invalid(where + ": a rack tooth " + format_value(worst_closer) +
                    " m closer to the gear would start contact before the base tangency point");
        if (!spec_.rack) {
            // The path of contact must end before the gear's base tangency point.
            const double t12 = (rb + spec_.base_radius_gear) * std::tan(spec_.pressure_angle);
            const double l_end = spec_.contact_start + rb * length_;
            if (!(l_end < t12))
                invalid(where + ": the path of contact (from " + format_value(spec_.contact_start) +
                        " to " + format_value(l_end) +
                        " m from the pinion's base tangency point) must end before the "
                        "gear's, at " +
                        format_value(t12) + " m (interference)");
        }
        const double need = kGeometricApproach + sa * worst_closer;
        const int first_slots = slots_;
        // The closest rack tooth enters earliest.
        const double earliest_entry = entry_phase(-worst_closer);
        for (;;) {
            // The blend starts a quarter gap outside the profile.
            const double quarter = 0.25 * gap_;
            double d_entry, d_exit, unused1, unused2;
            if (spec_.rack) {
                rack_corner_relief(rb, spec_.pressure_angle, l0, -quarter - earliest_entry,
                                   &d_entry, &unused1, &unused2);
                gear_corner_relief(rb, spec_.contact_start + rb * length_, quarter, &d_exit,
                                   &unused1, &unused2);
            } else {
                gear_entry_relief(rb, spec_.base_radius_gear, spec_.pressure_angle,
                                  spec_.contact_start, -quarter, &d_entry, &unused1, &unused2);
                gear_tip_relief(rb, spec_.base_radius_gear, spec_.pressure_angle,
                                spec_.contact_start + rb * length_, quarter, &d_exit, &unused1,
                                &unused2);
            }
            if (std::min(d_entry, d_exit) >= need) break;
            if (slots_ >= first_slots + 4)
                invalid(where + ": the tooth corners' relief stays below " + format_value(need) +
                        " m within reach of a pair (contact ratio " +
                        format_value(length_ / period_) + ")");
            ++slots_;
            gap_ = slots_ * period_ - length_;
        }
        // The blend's midpoints (clearance_at): one per pair from rack_centre_first up to
        // the last whose predecessor in its slot still has its own deviation; one for
        // all pairs without deviations.
        const double quarter = 0.25 * gap_;
        const long deviated = static_cast<long>(spec_.rack_centre.size());
        blend_midpoints_.resize(deviated == 0 ? 1 : static_cast<size_t>(deviated + slots_));
        for (size_t i = 0; i < blend_midpoints_.size(); ++i) {
            const long n = spec_.rack_centre_first + static_cast<long>(i);
            double mid, other, unused1, unused2;
            raw_clearance(n, -2.0 * quarter, &mid, &unused1, &unused2);
            raw_clearance(n - slots_, length_ + 2.0 * quarter, &other, &unused1, &unused2);
            blend_midpoints_[i] = 0.5 * (mid + other);
        }
    }

    // Defects: the stiffness each tooth loses, the error it adds.
    const int zp = spec_.teeth_pinion, zg = spec_.teeth_gear;
    dk_pinion_.assign(zp, 0.0);
    dk_gear_.assign(zg, 0.0);
    depth_pinion_.assign(zp, 0.0);
    depth_gear_.assign(zg, 0.0);
    if (!spec_.defects.empty()) require_positive(spec_.face_width, "face_width", where);
    for (size_t d = 0; d < spec_.defects.size(); ++d) {
        const ToothDefect& def = spec_.defects[d];
        const std::string at = where + ", defects[" + std::to_string(d) + "]";
        const int z = def.on_gear ? zg : zp;
        if (def.tooth < 0 || def.tooth >= z)
            invalid(at + ": tooth must lie in [0, " + std::to_string(z - 1) + "] (" +
                    (def.on_gear ? "gear" : "pinion") + " teeth), got " +
                    std::to_string(def.tooth));
        require_positive(def.width, "width", at);
        if (def.width > spec_.face_width)
            invalid(at + ": width must not exceed the face width " +
                    format_value(spec_.face_width) + " m, got " + format_value(def.width));
        require_non_negative(def.k_unit, "k_unit", at);
        require_finite(def.depth, "depth", at);
        const double k_unit = def.k_unit > 0.0 ? def.k_unit : k_pair_ / spec_.face_width;
        require_finite(def.start, "start", at);
        require_finite(def.end, "end", at);
        if (def.start == 0.0 && def.end == 0.0) {
            (def.on_gear ? dk_gear_ : dk_pinion_)[def.tooth] += def.width * k_unit;
            (def.on_gear ? depth_gear_ : depth_pinion_)[def.tooth] += def.depth;
        } else {
            if (!(def.start >= 0.0 && def.start < def.end && def.end <= 1.0))
                invalid(at +
                        ": the pit's extent must satisfy 0 <= start < end <= 1 (fractions "
                        "of the path of contact), got start " +
                        format_value(def.start) + ", end " + format_value(def.end));
            pits_.push_back({def.on_gear, def.tooth, def.depth, def.width * k_unit,
                             def.start * length_, def.end * length_});
        }
    }
    double rho_min = 1.0;
    if (!spec_.defects.empty()) {
        const long hunting = spec_.rack ? static_cast<long>(zp)
                                        : std::lcm(static_cast<long>(zp), static_cast<long>(zg));
        for (long n = 0; n < hunting; ++n) {
            // The pits' losses counted in full, as if their extents overlapped.
            double rho = pair_scale(n);
            for (const Pit& pit : pits_)
                if ((pit.on_gear ? n % zg : n % zp) == pit.tooth) rho -= pit.dk / k_pair_;
            if (rho < 0.05)
                invalid(where + ": defects leave pair " + std::to_string(n) + " (pinion tooth " +
                        std::to_string(n % zp) + ", gear tooth " + std::to_string(n % zg) + ") " +
                        format_value(100.0 * rho) + " % of the pair stiffness k_pair = " +
                        format_value(k_pair_) + " N/m; at least 5 % must remain");
            rho_min = std::min(rho_min, rho);
        }
    }

    // Stiffness jumps, grouped by mesh phase (mod p): all pairs jump there together.
    struct Jump {
        double s, x, dk;
    };
    std::vector<Jump> jumps;
    for (size_t i = 0; i <= n_seg; ++i) {
        const double s = prof.knots[i];
        // Geometric ends continue the profile's end values: no jump there.
        const double k_start = prof.stiffness[0][0];
        const double k_end = poly(prof.stiffness[n_seg - 1], length_ - prof.knots[n_seg - 1]);
        const double left = i == 0 ? (spec_.geometric ? k_start : 0.0)
                                   : poly(prof.stiffness[i - 1], s - prof.knots[i - 1]);
        const double right = i == n_seg ? (spec_.geometric ? k_end : 0.0) : prof.stiffness[i][0];
        if (std::abs(right - left) <= 1e-12 * k_pair_) continue;
        double x = std::fmod(s, period_);
        if (x >= period_ * (1.0 - 1e-9)) x = 0.0;  // the wrap point of the mesh period
        jumps.push_back({s, x, right - left});
    }
    std::vector<double> xs;
    for (const Jump& j : jumps) {
        bool known = false;
        for (double x : xs) known = known || std::abs(x - j.x) <= 1e-9 * period_;
        if (!known) xs.push_back(j.x);
    }
    std::vector<bool> evented_jump(jumps.size(), false);
    for (double x : xs) {
        double sum = 0.0, abs_sum = 0.0;
        for (const Jump& j : jumps)
            if (std::abs(j.x - x) <= 1e-9 * period_) {
                sum += j.dk;
                abs_sum += std::abs(j.dk);
            }
        // A defective pair's jumps no longer cancel a healthy neighbour's: allow for it.
        const bool evented =
            std::abs(sum) + (1.0 - rho_min) * abs_sum >= spec_.jump_threshold * k_mean_;
        if (!evented) continue;
        phase_points_.push_back(x);
        for (size_t k = 0; k < jumps.size(); ++k)
            if (std::abs(jumps[k].x - x) <= 1e-9 * period_) evented_jump[k] = true;
    }
    std::sort(phase_points_.begin(), phase_points_.end());
    codes_ = phase_points_.empty() ? 1 : 2 * static_cast<long>(phase_points_.size());

    // The mesh offset: its knots, continuity, the backlash it leaves, its jump points.
    const MeshOffset& off = spec_.offset;
    if (!off.knots.empty()) {
        const size_t n_off = off.knots.size() - 1;
        if (off.knots.size() < 2 || off.error.size() != n_off || off.backlash.size() != n_off)
            invalid(where +
                    ": offset needs at least two knots and one error and one backlash "
                    "cubic per segment, got " +
                    std::to_string(off.knots.size()) + " knots, " +
                    std::to_string(off.error.size()) + " and " +
                    std::to_string(off.backlash.size()) + " cubics");
        for (size_t i = 0; i <= n_off; ++i) {
            require_finite(off.knots[i], "offset knot", where);
            if (i > 0 && !(off.knots[i] > off.knots[i - 1]))
                invalid(where + ": offset knots must increase, got " +
                        format_value(off.knots[i - 1]) + " then " + format_value(off.knots[i]));
        }
        double b_min = spec_.backlash, scale = 0.0;
        for (size_t i = 0; i < n_off; ++i) {
            const double h = off.knots[i + 1] - off.knots[i];
            for (int c = 0; c < 4; ++c) {
                require_finite(off.error[i][c], "offset error coefficient", where);
                require_finite(off.backlash[i][c], "offset backlash coefficient", where);
            }
            for (int q = 0; q <= 8; ++q) {
                b_min = std::min(b_min, spec_.backlash + poly(off.backlash[i], h * q / 8.0));
                scale = std::max({scale, std::abs(poly(off.error[i], h * q / 8.0)),
                                  std::abs(poly(off.backlash[i], h * q / 8.0))});
            }
        }
        if (b_min < -1e-15)
            invalid(where + ": the offset's backlash change closes the backlash " +
                    format_value(spec_.backlash) + " m to " + format_value(b_min) +
                    " m; it must stay non-negative");
        for (size_t i = 1; i < n_off; ++i) {
            const double h = off.knots[i] - off.knots[i - 1];
            const double je = poly(off.error[i - 1], h) - off.error[i][0];
            const double jb = poly(off.backlash[i - 1], h) - off.backlash[i][0];
            if (std::abs(je) > 1e-12 * scale + 1e-18 || std::abs(jb) > 1e-12 * scale + 1e-18) {
                offset_jumps_.push_back(off.knots[i]);
                jump_segments_.push_back(static_cast<int>(i));
            }
        }
    }
    flank_codes_ = 1;
    for (int s = 0; s < slots_; ++s) flank_codes_ *= 3;
    double capacity = static_cast<double>(codes_) * static_cast<double>(flank_codes_) *
                      static_cast<double>(offset_jumps_.size() + 1);
    if (offset_jumps_.size() > 64)
        invalid(where + ": the offset has " + std::to_string(offset_jumps_.size()) +
                " jumps; at most 64 are events (smooth the others)");
    if (capacity > static_cast<double>(INT_MAX))
        invalid(where + ": too many stiffness events per mesh period (" +
                std::to_string(phase_points_.size()) + ") for a contact ratio of " +
                format_value(length_ / period_) +
                "; raise jump_threshold so that small jumps are interpolated");

    // The stiffness over the whole slot tenancy [-G/2, L + G/2): zero, the profile, zero,
    // with each interpolated jump replaced by a C1 bridge over at most half of each
    // neighbouring segment.
    std::vector<double> bounds{-0.5 * gap_};
    const double k_head = spec_.geometric ? prof.stiffness[0][0] : 0.0;
    const double k_tail =
        spec_.geometric ? poly(prof.stiffness[n_seg - 1], length_ - prof.knots[n_seg - 1]) : 0.0;
    std::vector<std::array<double, 4>> polys{{k_head, 0.0, 0.0, 0.0}};
    for (size_t i = 0; i < n_seg; ++i) {
        bounds.push_back(prof.knots[i]);
        polys.push_back(prof.stiffness[i]);
    }
    bounds.push_back(length_);
    polys.push_back({k_tail, 0.0, 0.0, 0.0});
    bounds.push_back(length_ + 0.5 * gap_);
    // bounds[i], bounds[i+1] delimit polys[i]; knot i of the profile is bounds[i + 1].
    std::vector<double> half(bounds.size(), 0.0);  // bridge half-width at each bound
    for (size_t k = 0; k < jumps.size(); ++k) {
        if (evented_jump[k]) continue;
        const size_t b = static_cast<size_t>(
            std::lower_bound(bounds.begin(), bounds.end(), jumps[k].s) - bounds.begin());
        const double w = std::min(
            {spec_.jump_width * period_, bounds[b] - bounds[b - 1], bounds[b + 1] - bounds[b]});
        half[b] = 0.5 * w;
        ++bridged_;
    }
    for (size_t i = 0; i + 1 < bounds.size(); ++i) {
        const double a = bounds[i] + half[i];
        const double e = bounds[i + 1] - half[i + 1];
        if (half[i] > 0.0) {
            // The bridge across bound i, from the previous piece into this one.
            const double a0 = bounds[i] - half[i];
            const double d_prev = a0 - bounds[i - 1];
            const auto& prev = polys[i - 1];
            segments_.push_back(
                {a0, a,
                 hermite(poly(prev, d_prev), poly_d(prev, d_prev), poly(polys[i], half[i]),
                         poly_d(polys[i], half[i]), 2.0 * half[i])});
        }
        if (e > a) segments_.push_back({a, e, shifted(polys[i], a - bounds[i])});
    }
    for (const Segment& s : segments_) seg_starts_.push_back(s.start);
}

std::unique_ptr<Element> GearMesh::clone() const { return std::make_unique<GearMesh>(*this); }

double GearMesh::pair_scale(long n) const {
    if (spec_.defects.empty()) return 1.0;
    const double lost = dk_pinion_[positive_mod(n, spec_.teeth_pinion)] +
                        dk_gear_[positive_mod(n, spec_.teeth_gear)];
    return 1.0 - lost / k_pair_;
}

double GearMesh::tooth_error(long n) const {
    double e = 0.0;
    const long i = positive_mod(n, spec_.teeth_pinion), g = positive_mod(n, spec_.teeth_gear);
    if (!spec_.pinion_errors.empty()) e += spec_.pinion_errors[i];
    if (!spec_.gear_errors.empty()) e += spec_.gear_errors[g];
    if (spec_.rack) {
        // Constant beyond the list: a cumulative pitch error shifts the rest of the rack.
        const long size = static_cast<long>(spec_.rack_errors.size());
        if (size > 0) e += spec_.rack_errors[std::clamp(n - spec_.rack_first_tooth, 0L, size - 1)];
    }
    if (!spec_.defects.empty()) e += depth_pinion_[i] + depth_gear_[g];
    return e;
}

void GearMesh::pit_window(const Pit& pit, double s, double* h, double* dh, double* ddh) {
    *h = *dh = *ddh = 0.0;
    if (s <= pit.a || s >= pit.b) return;
    // C1 edges over a tenth of the extent each: the mating flank runs into the pit's far
    // rim fast but without a jump of the error (which the damping would feel).
    const double ramp = 0.1 * (pit.b - pit.a);
    *h = 1.0;
    if (s < pit.a + ramp) {
        smoothstep((s - pit.a) / ramp, h, dh, ddh);
        *dh /= ramp;
        *ddh /= ramp * ramp;
    } else if (s > pit.b - ramp) {
        smoothstep((pit.b - s) / ramp, h, dh, ddh);
        *dh = -*dh / ramp;
        *ddh /= ramp * ramp;
    }
}

bool GearMesh::has_pit(const Pit& pit, long n) const {
    return (pit.on_gear ? positive_mod(n, spec_.teeth_gear)
                        : positive_mod(n, spec_.teeth_pinion)) == pit.tooth;
}

void GearMesh::pit_depth(long n, double s, double* e, double* de, double* dde) const {
    for (const Pit& pit : pits_) {
        if (pit.depth == 0.0 || !has_pit(pit, n)) continue;
        double h, dh, ddh;
        pit_window(pit, s, &h, &dh, &ddh);
        *e += pit.depth * h;
        *de += pit.depth * dh;
        *dde += pit.depth * ddh;
    }
}

void GearMesh::pair_factor(long n, double s, double* rho, double* drho) const {
    *rho = pair_scale(n);
    *drho = 0.0;
    for (const Pit& pit : pits_) {
        if (pit.dk == 0.0 || !has_pit(pit, n)) continue;
        double h, dh, ddh;
        pit_window(pit, s, &h, &dh, &ddh);
        *rho -= pit.dk * h / k_pair_;
        *drho -= pit.dk * dh / k_pair_;
    }
}

double GearMesh::centre_deviation(long n) const {
    const long size = static_cast<long>(spec_.rack_centre.size());
    if (size == 0) return 0.0;
    return spec_.rack_centre[std::clamp(n - spec_.rack_centre_first, 0L, size - 1)];
}

double GearMesh::entry_phase(double deviation) const {
    return deviation / (spec_.base_radius_pinion * std::sin(spec_.pressure_angle));
}

double GearMesh::pair_entry(long n) const { return entry_phase(centre_deviation(n)); }

double GearMesh::blend_midpoint(long n) const {
    const long last = static_cast<long>(blend_midpoints_.size()) - 1;
    return blend_midpoints_[std::clamp(n - spec_.rack_centre_first, 0L, last)];
}

void GearMesh::raw_clearance(long n, double s, double* w, double* dw, double* ddw) const {
    const double rb = spec_.base_radius_pinion, sa = std::sin(spec_.pressure_angle);
    const double da = centre_deviation(n);
    const double s0 = pair_entry(n);
    *w = sa * da;
    *dw = *ddw = 0.0;
    double d = 0.0, dd = 0.0, ddd = 0.0;
    if (!spec_.rack) {
        const double rb2 = spec_.base_radius_gear;
        if (s < 0.0)
            gear_entry_relief(rb, rb2, spec_.pressure_angle, spec_.contact_start, s, &d, &dd, &ddd);
        else if (s > length_)
            gear_tip_relief(rb, rb2, spec_.pressure_angle, spec_.contact_start + rb * length_,
                            s - length_, &d, &dd, &ddd);
    } else if (s < s0) {
        rack_corner_relief(rb, spec_.pressure_angle, spec_.contact_start + da / sa, s - s0, &d, &dd,
                           &ddd);
    } else if (s > length_) {
        gear_corner_relief(rb, spec_.contact_start + rb * length_, s - length_, &d, &dd, &ddd);
    }
    *w += d;
    *dw = dd;
    *ddw = ddd;
}

void GearMesh::clearance_at(long n, double s, double* w, double* dw, double* ddw) const {
    *w = *dw = *ddw = 0.0;
    if (!spec_.geometric) return;
    // As error_at: blended, over the outer quarter of each half gap, to the midpoint
    // with the slot's neighbouring pair, so the flank surfaces stay continuous when the
    // slot changes pair (where the relief keeps both far from contact).
    const double quarter = 0.25 * gap_;
    raw_clearance(n, s, w, dw, ddw);
    double h, dh, ddh, mid;
    if (s < -quarter) {
        mid = blend_midpoint(n);  // with pair n - S, leaving the slot
        smoothstep((s + 2.0 * quarter) / quarter, &h, &dh, &ddh);
        dh /= quarter;
        ddh /= quarter * quarter;
    } else if (s > length_ + quarter) {
        mid = blend_midpoint(n + slots_);  // with pair n + S, entering the slot
        smoothstep((length_ + 2.0 * quarter - s) / quarter, &h, &dh, &ddh);
        dh = -dh / quarter;
        ddh /= quarter * quarter;
    } else {
        return;
    }
    // w = mid + (W - mid) h: W at the tenancy's inner side (h = 1), the midpoint at its edge.
    const double W = *w, dW = *dw, ddW = *ddw;
    *w = mid + (W - mid) * h;
    *dw = dW * h + (W - mid) * dh;
    *ddw = ddW * h + 2.0 * dW * dh + (W - mid) * ddh;
}

long GearMesh::slot_pair(int slot, double phi) const {
    const long last = static_cast<long>(std::floor((phi + 0.5 * gap_) / period_));
    return last - positive_mod(last - slot, slots_);
}

long GearMesh::interval_of(double phi) const {
    const long k = static_cast<long>(phase_points_.size());
    const double q0 = phase_points_[0];
    long m = static_cast<long>(std::floor((phi - q0) / period_));
    double r = phi - q0 - static_cast<double>(m) * period_;
    if (r >= period_) {
        ++m;
        r -= period_;
    } else if (r < 0.0) {
        --m;
        r += period_;
    }
    long i = 0;
    while (i + 1 < k && phase_points_[i + 1] - q0 <= r) ++i;
    return m * k + i;
}

double GearMesh::interval_start(long j) const {
    const long k = static_cast<long>(phase_points_.size());
    const long m = floor_div(j, k);
    return static_cast<double>(m) * period_ + phase_points_[j - m * k];
}

bool GearMesh::interval_for_code(int code, double phi, long* j) const {
    const long jf = interval_of(phi);
    const long d = positive_mod(jf - code, codes_);
    if (d == 0) {
        *j = jf;
        return true;
    }
    // A quarter period of reach beyond the interval: less than half the distance to the
    // next interval with the same code (two periods on), and less than a period, so no
    // phase surface can cross twice within it.
    const double reach = 0.25 * period_;
    const long j1 = jf - d;
    if (phi <= interval_start(j1 + 1) + reach) {
        *j = j1;
        return true;
    }
    const long j2 = j1 + codes_;
    if (phi >= interval_start(j2) - reach) {
        *j = j2;
        return true;
    }
    return false;
}

void GearMesh::stiffness_at(double s, bool clamp, long n, long j, double* k, double* dk) const {
    const long last = static_cast<long>(segments_.size()) - 1;
    auto segment_of = [&](double x) {
        const long i =
            static_cast<long>(std::upper_bound(seg_starts_.begin(), seg_starts_.end(), x) -
                              seg_starts_.begin()) -
            1;
        return std::clamp(i, 0L, last);
    };
    long i = segment_of(s);
    if (clamp) {
        // The segments pair n crosses during interval j: the law continues them.
        const double a = interval_start(j) - static_cast<double>(n) * period_;
        const double b = interval_start(j + 1) - static_cast<double>(n) * period_;
        const double tol = 1e-9 * (b - a);
        i = std::clamp(i, segment_of(a + tol), segment_of(b - tol));
    }
    const Segment& seg = segments_[i];
    *k = poly(seg.k, s - seg.start);
    *dk = poly_d(seg.k, s - seg.start);
}

void GearMesh::error_at(long n, double s, double* e, double* de, double* dde) const {
    const PairProfile& prof = spec_.profile;
    auto own = [&](double x, double* v, double* dv, double* ddv) {
        const size_t n_seg = prof.knots.size() - 1;
        if (x <= 0.0 || x >= length_) {
            const size_t i = x <= 0.0 ? 0 : n_seg - 1;
            *v = poly(prof.error[i], x <= 0.0 ? 0.0 : length_ - prof.knots[i]);
            *dv = *ddv = 0.0;  // constant outside the contact zone
            return;
        }
        const size_t i =
            static_cast<size_t>(std::upper_bound(prof.knots.begin(), prof.knots.end(), x) -
                                prof.knots.begin()) -
            1;
        const double u = x - prof.knots[i];
        *v = poly(prof.error[i], u);
        *dv = poly_d(prof.error[i], u);
        *ddv = poly_dd(prof.error[i], u);
    };
    const double quarter = 0.25 * gap_;
    double h, dh, ddh;
    if (s < -quarter) {
        // Head of the tenancy: from the midpoint with the slot's previous pair.
        double start, unused;
        own(0.0, &start, &unused, &unused);
        const double mine = start + tooth_error(n);
        double end_prev;
        own(length_, &end_prev, &unused, &unused);
        const double mid = 0.5 * (mine + end_prev + tooth_error(n - slots_));
        smoothstep((s + 2.0 * quarter) / quarter, &h, &dh, &ddh);
        *e = mid + (mine - mid) * h;
        *de = (mine - mid) * dh / quarter;
        *dde = (mine - mid) * ddh / (quarter * quarter);
        return;
    }
    if (s > length_ + quarter) {
        // Tail: to the midpoint with the slot's next pair.
        double end, unused;
        own(length_, &end, &unused, &unused);
        const double mine = end + tooth_error(n);
        double start_next;
        own(0.0, &start_next, &unused, &unused);
        const double mid = 0.5 * (mine + start_next + tooth_error(n + slots_));
        smoothstep((s - length_ - quarter) / quarter, &h, &dh, &ddh);
        *e = mine + (mid - mine) * h;
        *de = (mid - mine) * dh / quarter;
        *dde = (mid - mine) * ddh / (quarter * quarter);
        return;
    }
    own(s, e, de, dde);
    *e += tooth_error(n);
    if (!pits_.empty()) pit_depth(n, s, e, de, dde);
}

int GearMesh::code_of(int mode) const { return static_cast<int>(positive_mod(mode, codes_)); }

int GearMesh::offset_interval(int mode) const {
    return static_cast<int>(mode / codes_ / flank_codes_);
}

int GearMesh::interval_behind(double phi) const {
    return static_cast<int>(std::upper_bound(offset_jumps_.begin(), offset_jumps_.end(), phi) -
                            offset_jumps_.begin());
}

GearMesh::OffsetValue GearMesh::offset_value(double phi, int interval) const {
    OffsetValue v;
    const MeshOffset& off = spec_.offset;
    if (off.knots.empty()) return v;
    const int n_seg = static_cast<int>(off.knots.size()) - 1;
    const int jumps = static_cast<int>(offset_jumps_.size());
    interval = std::clamp(interval, 0, jumps);
    const int lo = interval == 0 ? 0 : jump_segments_[interval - 1];
    const int hi = interval == jumps ? n_seg - 1 : jump_segments_[interval] - 1;
    if (phi <= off.knots[0] && lo == 0) {
        v.e = off.error[0][0];
        v.b = off.backlash[0][0];
        return v;  // constant before the first knot
    }
    if (phi >= off.knots.back() && hi == n_seg - 1) {
        const double h = off.knots.back() - off.knots[n_seg - 1];
        v.e = poly(off.error[n_seg - 1], h);
        v.b = poly(off.backlash[n_seg - 1], h);
        return v;  // constant after the last
    }
    int i = static_cast<int>(std::upper_bound(off.knots.begin(), off.knots.end(), phi) -
                             off.knots.begin()) -
            1;
    i = std::clamp(i, lo, hi);  // the interval's own cubics, continued beyond its ends
    const double u = phi - off.knots[i];
    v.e = poly(off.error[i], u);
    v.de = poly_d(off.error[i], u);
    v.dde = poly_dd(off.error[i], u);
    v.b = poly(off.backlash[i], u);
    v.db = poly_d(off.backlash[i], u);
    v.ddb = poly_dd(off.backlash[i], u);
    return v;
}

void GearMesh::offset_at(double phi, double* error, double* backlash) const {
    const OffsetValue v = offset_value(phi, interval_behind(phi));
    *error = v.e;
    *backlash = v.b;
}

int GearMesh::digit(int mode, int slot) const {
    long rest = mode / codes_;
    for (int s = 0; s < slot; ++s) rest /= 3;
    const long d = rest % 3;
    return d == 0 ? 0 : (d == 1 ? +1 : -1);
}

std::vector<int> GearMesh::flank_states(int mode) const {
    std::vector<int> out(slots_);
    for (int s = 0; s < slots_; ++s) out[s] = digit(mode, s);
    return out;
}

LawOutput GearMesh::evaluate(const LawInput& in) const {
    const double phi = mesh_phase(in);
    const bool clamp = !phase_points_.empty();
    long j = 0;
    if (clamp && !interval_for_code(code_of(in.mode), phi, &j)) {
        // The step went past an event it has not located: non-finite, so CVODE retries
        // it shorter (a recoverable right-hand-side failure).
        LawOutput bad;
        bad.force = std::numeric_limits<double>::quiet_NaN();
        return bad;
    }
    const OffsetValue off = offset_value(phi, offset_interval(in.mode));
    const double half = 0.5 * (spec_.backlash + off.b);
    const double c_per_k = spec_.damping / k_mean_;
    const bool eid = spec_.error_in_damping;
    LawOutput out;
    for (int slot = 0; slot < slots_; ++slot) {
        const int side = digit(in.mode, slot);
        if (side == 0) continue;
        const long n = slot_pair(slot, phi);
        const double s = phi - static_cast<double>(n) * period_;
        double k, dk;
        stiffness_at(s, clamp, n, j, &k, &dk);
        if (k == 0.0 && dk == 0.0) continue;  // out of the contact zone
        double rho, drho;
        pair_factor(n, s, &rho, &drho);
        dk = dk * rho + k * drho;
        k *= rho;
        double e, de, dde;
        error_at(n, s, &e, &de, &dde);
        e += off.e;
        de += off.de;
        dde += off.dde;
        double w, dw, ddw;
        clearance_at(n, s, &w, &dw, &ddw);
        const double c = k * c_per_k, dc = dk * c_per_k;
        // The flank's penetration P = side (delta - e) - (b/2 + w), positive in contact
        // (the coast flank is the drive flank of -delta), and its rate R. With
        // error_in_damping the damper sees e' = (de/ds) phi' too; it always sees the
        // geometric relief's rate (zero in the lumped mesh).
        const double sd = static_cast<double>(side);
        const double e_rate = eid ? de : 0.0, e_curv = eid ? dde : 0.0;
        const double P = sd * (in.delta - e) - half - w;
        const double R = sd * (in.rate - e_rate * in.phase_rate) - dw * in.phase_rate;
        const double dP_phase = -sd * de - dw - 0.5 * off.db;
        const double dR_phase = -(sd * e_curv + ddw) * in.phase_rate;
        const double dR_phase_rate = -sd * e_rate - dw;
        const Flank f = flank(P, R, k, c, spec_.law);
        const double df_phase = f.fk * dk + f.fc * dc + f.fp * dP_phase + f.fr * dR_phase;
        out.force += sd * f.f;
        out.d_delta += f.fp;
        out.d_rate += f.fr;
        out.d_phase += sd * df_phase;
        out.d_phase_rate += sd * f.fr * dR_phase_rate;
        if (spec_.geometric) {
            // The pair's force on the pinion through the phase: -F dP/dphi.
            out.phase_force -= f.f * dP_phase;
            out.phase_force_d_delta -= f.fp * sd * dP_phase;
            out.phase_force_d_rate -= f.fr * sd * dP_phase;
            out.phase_force_d_phase -= df_phase * dP_phase + f.f * (-sd * dde - ddw);
            out.phase_force_d_phase_rate -= f.fr * dR_phase_rate * dP_phase;
        }
    }
    return out;
}

void GearMesh::surfaces(const LawInput& in, double* g) const {
    const double phi = mesh_phase(in);
    const int k = num_phase();
    for (int i = 0; i < k; ++i) g[i] = std::sin(kPi * (phi - phase_points_[i]) / period_);
    const OffsetValue off = offset_value(phi, offset_interval(in.mode));
    const double half = 0.5 * (spec_.backlash + off.b);
    const double band = Clearance::kSeparationBand * std::max(spec_.backlash, 1e-6);
    for (int slot = 0; slot < slots_; ++slot) {
        const long n = slot_pair(slot, phi);
        double e, de, dde;
        const double s = phi - static_cast<double>(n) * period_;
        error_at(n, s, &e, &de, &dde);
        e += off.e;
        double w, dw, ddw;
        clearance_at(n, s, &w, &dw, &ddw);
        const int side = digit(in.mode, slot);
        g[k + 2 * slot] = in.delta - e - (half + w) + (side > 0 ? band : 0.0);
        g[k + 2 * slot + 1] = in.delta - e + (half + w) - (side < 0 ? band : 0.0);
    }
    const int first = k + 2 * slots_;
    for (size_t i = 0; i < offset_jumps_.size(); ++i) g[first + i] = phi - offset_jumps_[i];
}

void GearMesh::surface_rates(const LawInput& in, double accel, double phase_accel, double* dg,
                             double* d2g) const {
    // The derivatives of surfaces(), term by term, with phi' = phase_rate and
    // phi'' = phase_accel (the mode, hence the pieces and the band, held fixed).
    const double phi = mesh_phase(in);
    const double w = in.phase_rate, a = phase_accel;
    const int k = num_phase();
    const double scale = kPi / period_;
    for (int i = 0; i < k; ++i) {
        const double arg = scale * (phi - phase_points_[i]);
        const double c = std::cos(arg), s = std::sin(arg);
        dg[i] = c * scale * w;
        d2g[i] = c * scale * a - s * scale * scale * w * w;
    }
    const OffsetValue off = offset_value(phi, offset_interval(in.mode));
    for (int slot = 0; slot < slots_; ++slot) {
        const long n = slot_pair(slot, phi);
        double e, de, dde;
        const double s = phi - static_cast<double>(n) * period_;
        error_at(n, s, &e, &de, &dde);
        double c, dc, ddc;
        clearance_at(n, s, &c, &dc, &ddc);
        // g = delta - e(phi) -/+ (b(phi)/2 + w(phi)): e, b and w change with phi only.
        const double e1 = de + off.de, e2 = dde + off.dde;
        const double rate = in.rate - e1 * w;
        const double curvature = accel - e2 * w * w - e1 * a;
        const double h1 = 0.5 * off.db + dc, h2 = 0.5 * off.ddb + ddc;
        const double half_rate = h1 * w;
        const double half_curvature = h2 * w * w + h1 * a;
        dg[k + 2 * slot] = rate - half_rate;
        d2g[k + 2 * slot] = curvature - half_curvature;
        dg[k + 2 * slot + 1] = rate + half_rate;
        d2g[k + 2 * slot + 1] = curvature + half_curvature;
    }
    const int first = k + 2 * slots_;
    for (size_t i = 0; i < offset_jumps_.size(); ++i) {
        dg[first + i] = w;
        d2g[first + i] = a;
    }
}

int GearMesh::mode_for(const LawInput& in, const int* crossing) const {
    const double phi = mesh_phase(in);
    const int k = num_phase();
    long code = 0;
    if (k > 0) {
        long j = interval_of(phi);
        // At a root the crossing direction decides: g_i = sin(pi (phi - q_i)/p) rises
        // through its m-th zero when (-1)^m phi' > 0.
        int best = -1;
        double best_dist = 0.0;
        for (int i = 0; i < k; ++i) {
            if (crossing[i] == 0) continue;
            const double m = std::round((phi - phase_points_[i]) / period_);
            const double dist = std::abs(phi - phase_points_[i] - m * period_);
            if (best < 0 || dist < best_dist) {
                best = i;
                best_dist = dist;
            }
        }
        if (best >= 0) {
            const long m = static_cast<long>(std::round((phi - phase_points_[best]) / period_));
            const int forward = crossing[best] * (m % 2 == 0 ? 1 : -1);
            const long start = m * k + best;
            j = forward > 0 ? start : start - 1;
        } else if (std::abs(phi - interval_start(j)) <= 1e-12 * period_ && in.phase_rate < 0.0) {
            j -= 1;  // on an event at the start, turning backwards: the interval behind
        }
        code = positive_mod(j, codes_);
    }
    // The offset interval: jump points behind phi, a crossing deciding at its root.
    const int first = k + 2 * slots_;
    int interval = 0;
    for (size_t i = 0; i < offset_jumps_.size(); ++i) {
        const int c = crossing[first + i];
        const bool behind =
            c != 0 ? c > 0
                   : (phi > offset_jumps_[i] || (phi == offset_jumps_[i] && in.phase_rate >= 0.0));
        interval += behind ? 1 : 0;
    }
    const OffsetValue off = offset_value(phi, interval);
    const double half = 0.5 * (spec_.backlash + off.b);
    const double band = Clearance::kSeparationBand * std::max(spec_.backlash, 1e-6);
    long flanks = 0, weight = 1;
    for (int slot = 0; slot < slots_; ++slot) {
        const int* c = crossing + k + 2 * slot;
        int side = 0;
        if (c[0] > 0) {
            side = +1;
        } else if (c[1] < 0) {
            side = -1;
        } else if (c[0] < 0 || c[1] > 0) {
            side = 0;
        } else {
            const long n = slot_pair(slot, phi);
            double e, de, dde;
            const double s = phi - static_cast<double>(n) * period_;
            error_at(n, s, &e, &de, &dde);
            e += off.e;
            double w, dw, ddw;
            clearance_at(n, s, &w, &dw, &ddw);
            const int now = digit(in.mode, slot);
            if (in.delta - e - (half + w) + (now > 0 ? band : 0.0) > 0.0)
                side = +1;
            else if (in.delta - e + (half + w) - (now < 0 ? band : 0.0) < 0.0)
                side = -1;
        }
        flanks += weight * (side == 0 ? 0 : (side > 0 ? 1 : 2));
        weight *= 3;
    }
    return static_cast<int>(code + codes_ * (flanks + flank_codes_ * interval));
}

int GearMesh::reported_mode(const LawInput& in) const {
    const double phi = mesh_phase(in);
    long j = 0;
    const bool clamp = !phase_points_.empty() && interval_for_code(code_of(in.mode), phi, &j);
    bool drive = false, coast = false;
    for (int slot = 0; slot < slots_; ++slot) {
        const int side = digit(in.mode, slot);
        if (side == 0) continue;
        const long n = slot_pair(slot, phi);
        double k, dk;
        stiffness_at(phi - static_cast<double>(n) * period_, clamp, n, j, &k, &dk);
        if (!(k > 0.0)) continue;  // out of the zone: that flank carries nothing
        drive = drive || side > 0;
        coast = coast || side < 0;
    }
    return drive ? +1 : (coast ? -1 : 0);
}

double GearMesh::time_to_surface(const LawInput& in, double accel) const {
    const double phi = mesh_phase(in);
    const OffsetValue off = offset_value(phi, offset_interval(in.mode));
    const double half = 0.5 * (spec_.backlash + off.b);
    double horizon = std::numeric_limits<double>::infinity();
    for (int slot = 0; slot < slots_; ++slot) {
        if (digit(in.mode, slot) != 0) return 0.0;  // a flank closed: keep the fixed cap
        const long n = slot_pair(slot, phi);
        double e, de, dde;
        const double s = phi - static_cast<double>(n) * period_;
        error_at(n, s, &e, &de, &dde);
        double w, dw, ddw;
        clearance_at(n, s, &w, &dw, &ddw);
        const double rel = in.delta - e - off.e;
        // The backlash change moves the flanks too: allow for its rate as well.
        const double speed = std::abs(in.rate - (de + off.de) * in.phase_rate) +
                             std::abs((0.5 * off.db + dw) * in.phase_rate);
        const double open = half + w;
        horizon = std::min(horizon, time_to_cover(std::min(open - rel, rel + open), speed, accel));
    }
    if (!offset_jumps_.empty() && in.phase_rate != 0.0) {
        const int behind = interval_behind(phi);
        double ahead = std::numeric_limits<double>::infinity();
        if (in.phase_rate > 0.0 && behind < static_cast<int>(offset_jumps_.size()))
            ahead = offset_jumps_[behind] - phi;
        if (in.phase_rate < 0.0 && behind > 0) ahead = phi - offset_jumps_[behind - 1];
        horizon = std::min(horizon, std::max(ahead, 0.0) / std::abs(in.phase_rate));
    }
    if (!phase_points_.empty() && in.phase_rate != 0.0) {
        const long j = interval_of(phi);
        const double ahead =
            in.phase_rate > 0.0 ? interval_start(j + 1) - phi : phi - interval_start(j);
        horizon = std::min(horizon, std::max(ahead, 0.0) / std::abs(in.phase_rate));
    }
    return horizon;
}

double GearMesh::mesh_stiffness(double phi) const {
    double sum = 0.0;
    for (int slot = 0; slot < slots_; ++slot) {
        const long n = slot_pair(slot, phi);
        double k, dk;
        const double s = phi - static_cast<double>(n) * period_;
        // Geometric ends: only the pairs between their entry and the gear's tip.
        if (spec_.geometric && (s < pair_entry(n) || s > length_)) continue;
        stiffness_at(s, false, n, 0, &k, &dk);
        double rho, drho;
        pair_factor(n, s, &rho, &drho);
        sum += rho * k;
    }
    return sum;
}

}  // namespace gearcore
