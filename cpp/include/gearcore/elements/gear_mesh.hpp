// Gear mesh: the sum over the tooth pairs in the contact zone, each with its own
// stiffness, error and flank contact, as functions of the mesh phase.
//
// Deflection. delta = r_b1*theta_p - r_b2*theta_g (+ lateral terms), a length along the
// line of action (the drive flank's; see GearMeshSpec::lateral). Tooth pair j's
// penetration on the drive flank is p_j = delta - e_j - b/2 (contact when p_j > 0), on
// the coast flank p_j = delta - e_j + b/2 (contact when p_j < 0), b the total backlash:
// the clearance's geometry (clearance.hpp) pair by pair, with its contact laws.
//
// Mesh phase. phi = theta_p + phase_offset, theta_p the *simulated* absolute pinion
// angle (nominal motion + deviation, LawInput::phase), so the stiffness stays locked to
// the teeth when the speed varies. p = 2 pi / z_p is the mesh period in pinion angle.
// Pair n (any integer) starts contact at phi = n p: phi = 0 is the start of contact of
// pinion tooth 0, and pair n is pinion tooth n mod z_p with gear tooth n mod z_g (gear
// teeth counted in the order they enter the mesh; gear tooth 0 meets pinion tooth 0).
// Its local phase is s = phi - n p; it is in the contact zone for s in [0, L),
// L = eps p, eps >= 1 the contact ratio of the profile.
//
// Pair law. k_j(s) = rho_j k(s), c_j(s) = rho_j k(s) c/k_mean (the mesh damping c
// shared in proportion to the stiffness: the mean total is c, and it varies with the
// mesh stiffness), e_j(s) = e(s) + pitch error of both teeth + defect depths;
// rho_j = 1 - (dK of the pinion tooth + dK of the gear tooth) / k_pair, dK = f K_unit
// for a defect of width f (K_unit = k_pair / face width unless given), k_pair the
// profile's maximum. The damping acts on delta' (the DOF velocities); with
// error_in_damping it acts on delta' - e_j' instead.
//
// Events. Every jump of the pair stiffness k(s) (entry, exit, steps inside the profile)
// happens, for all pairs together, at mesh phases x (mod p). Where the jumps of all
// pairs at one x add up to at least jump_threshold * k_mean (allowing for the weakest
// defective pair), x is an event: g = sin(pi (phi - x)/p), zero at every x + m p. The
// others are interpolated: each pair's jump is replaced by a C1 cubic bridge over
// jump_width * p, so sliced helical gears (many small steps) do not re-initialize CVODE
// at every slice. Each pair's flank contact has two surfaces (as a clearance, with the
// separation band). The internal mode packs the phase interval between events (mod 2
// periods) and every pair's flank state; reported_mode() is the contact summary
// (+1 some pair on the drive flank, -1 on the coast flank, 0 none: contact loss).
//
// Smoothness within a mode. The pairs are held in S slots (pair n in slot n mod S,
// S = floor(eps) + 2); a pair keeps its slot over s in [-G/2, L + G/2), G = S p - L > p,
// outside the contact zone with zero stiffness. Inside one phase interval every pair
// uses the stiffness pieces it had at the interval's start, continued across the
// interval's end, so a step that overshoots an event before the root is located sees a
// smooth law. Out of the zone the error is blended (C1) between the neighbouring pairs'
// values, so the flank surfaces stay continuous when a slot changes its pair. A step
// that goes further than a quarter period beyond its interval gets a non-finite force:
// CVODE retries it shorter, so no mesh event can be skipped whatever the step cap.
//
// Rack mesh (GearMeshSpec::rack). The "gear" is a straight rack: delta's terms are the
// pinion's r_b1 theta_p and GearMeshSpec::lateral (the rack's and the carrier's
// translations, -cos(alpha) and +cos(alpha) along the rack, and any normal DOF); there
// is no gear DOF. Rack teeth are not periodic: pair n is pinion tooth n mod z_p with rack
// tooth n itself, whose error is rack_errors[n - rack_first_tooth] (the end values beyond
// the list: a cumulative pitch error shifts the rest of the rack).
//
// Mesh offset (GearMeshSpec::offset). An error e_o(phi) added to every pair's error and
// a backlash change b_o(phi) added to the backlash, piecewise cubic in the mesh phase
// (not periodic; constant beyond the end knots): a rack's centre-distance deviation at
// the contact position, Delta a -> e_o = -Delta a sin(alpha), b_o = 2 Delta a sin(alpha).
// Both may jump at a knot: every such jump point is an event (surface phi - x_jump), and
// the internal mode also holds the offset interval (the number of jump points behind
// phi), inside which the law continues that interval's cubics, smooth across the jump.
//
// Geometric tooth ends (GearMeshSpec::geometric; racks and gear pairs). The lumped mesh starts and
// ends a pair's contact at fixed phases 0 and L, where its stiffness jumps. Here the geometry
// decides instead: a pair's stiffness is continued (constant) beyond both ends of its
// profile, and its flank clearance grows by the relief D(s) of the tooth corner that
// carries the contact off the line of action, so the pair takes and sheds load where the
// bodies touch:
//  - before its entry s0, the rack tooth's tip corner Q against the gear's involute,
//    D = r_b F(Q) - l0 - r_b (s - s0), F(X) = beta(X) + l_X / r_b the involute parameter of
//    the point (X = r_b m(beta) + l_X n(beta): its base-circle tangent), l0 the entry's
//    position on the line of action from the base tangency point, Q rolling with the
//    rack (r (s - s0) along it);
//  - beyond the gear's tip, s > L, the gear's tip corner against the rack's straight
//    flank, D = r_b (u - sin u) + l_t (1 - cos u), u = s - L, l_t = l0_nominal + r_b L.
// A gear pair's are both corners against involutes: before entry the gear's tip corner,
// turning about the gear centre, against the pinion's involute (D = r_b1 F1(Q) - l0 -
// r_b1 s), beyond the pinion's tip its tip corner against the gear's involute
// (D = r_b2 (F2(K) - F2(C)), C the virtual contact point on the line of action).
// Both are zero with zero slope at the switch (the corner lies on the line of action
// there), so the force is continuous and the switch is no event; the contact's start and
// end are the pair's flank surfaces, located like any contact. The lever arm of a
// corner contact differs from r_b: LawOutput::phase_force adds -F dP/dphi (P the pair's
// penetration) to the pinion, so an undamped mesh conserves energy across the switches
// (the whole error e(s) is treated as geometry here). Each rack tooth carries its own
// centre-distance deviation (rack_centre, m, positive: further from the gear): its
// clearance grows by sin(alpha) Delta a on each flank and its entry moves to
// s0 = Delta a / (r_b sin(alpha)) (its tip line meets the line of action later). The coast
// flank takes the same relief mirrored (the lumped mesh's symmetric-tooth assumption).
// Corners are sharp; the gear centre's translations move the contact along the line of
// action only (their effect on a corner's position, O(translation / r_b), is neglected).
#pragma once

#include <array>
#include <vector>

#include "gearcore/element.hpp"
#include "gearcore/elements/clearance.hpp"

namespace gearcore {

// Stiffness (N/m) and error (m) of one tooth pair over its contact, in local phase s
// (rad of pinion angle) from 0 (start of contact) to knots.back() = L. Segment i covers
// [knots[i], knots[i+1]] with cubics in u = s - knots[i]: c[0] + c[1] u + c[2] u^2 +
// c[3] u^3. The stiffness may jump at knots (and at 0 and L, from and to zero); the
// error must be continuous.
struct PairProfile {
    std::vector<double> knots;
    std::vector<std::array<double, 4>> stiffness;
    std::vector<std::array<double, 4>> error;
};

// The mesh offset: knots in mesh phase (rad, increasing); segment i covers
// [knots[i], knots[i+1]] with cubics in u = phi - knots[i] for the error (m) and the
// backlash change (m). Empty knots: no offset.
struct MeshOffset {
    std::vector<double> knots;
    std::vector<std::array<double, 4>> error;
    std::vector<std::array<double, 4>> backlash;
};

// A localized tooth defect (pit, spall) of width `width` (m) across the face on one tooth.
// Its depth is material missing: added to the error of the tooth's pairs, over the whole
// contact (start = end = 0) or over the pit's extent on the flank only, [start, end] as
// fractions of the path of contact (0: the start of contact, near the driving pinion's
// root and the gear's tip; 1: its end), its edges C1 ramps over a tenth of the extent
// each. The stiffness loss width k_unit holds where the depth does: over the whole
// contact, or over the pit's extent (with the same ramps).
struct ToothDefect {
    bool on_gear = false;  // false: pinion tooth
    int tooth = 0;
    double width = 0.0;   // m, 0 < width <= face width
    double k_unit = 0.0;  // N/m per m of face width lost; 0: k_pair / face_width
    double depth = 0.0;   // m, added to the error of the tooth's pairs
    double start = 0.0;   // the pit's extent (fractions of the path of contact);
    double end = 0.0;     // start = end = 0: the whole contact
};

struct GearMeshSpec {
    double base_radius_pinion = 0.0;  // m: delta's coefficient of theta_p
    double base_radius_gear = 0.0;    // m: minus delta's coefficient of theta_g
    int teeth_pinion = 0;
    int teeth_gear = 0;
    PairProfile profile;
    double backlash = 0.0;  // m along the line of action, total
    double damping = 0.0;   // N s/m, mean mesh damping
    ContactLaw law = ContactLaw::elastobacklash;
    double phase_offset = 0.0;          // rad of pinion angle
    std::vector<double> pinion_errors;  // m per pinion tooth (empty: none)
    std::vector<double> gear_errors;    // m per gear tooth
    std::vector<ToothDefect> defects;
    double face_width = 0.0;  // m, needed for defects (K_unit default, width check)
    bool error_in_damping = false;
    double jump_threshold = 0.05;  // fraction of k_mean; smaller summed jumps are bridged
    double jump_width = 0.02;      // fraction of p over which a bridged jump is spread
    // Further terms of delta (lateral DOFs along the line of action; a rack's and its
    // carrier's translations), appended to the torsional ones.
    std::vector<Term> lateral;
    // Rack mesh: no gear DOF (pass gear = -1), base_radius_gear and teeth_gear unused.
    bool rack = false;
    std::vector<double> rack_errors;  // m, pair rack_first_tooth + i (constant beyond)
    long rack_first_tooth = 0;
    MeshOffset offset;
    // Geometric tooth ends (see above): the working pressure angle alpha (rad), the
    // nominal start of contact on the line of action, l0 (m from the pinion's base
    // tangency point, positive), and, for a rack, each rack tooth's centre-distance
    // deviation, pair rack_centre_first + i (constant beyond). No offset with it.
    bool geometric = false;
    double pressure_angle = 0.0;
    double contact_start = 0.0;
    std::vector<double> rack_centre;
    long rack_centre_first = 0;
};

class GearMesh final : public Element {
public:
    // Size limits checked before anything is allocated (std::invalid_argument beyond).
    static constexpr int kMaxTeeth = 100000;
    static constexpr double kMaxContactRatio = 10.0;

    // pinion, gear: DOF indices of the two rotational DOFs. Throws std::invalid_argument
    // naming the argument and its value.
    GearMesh(std::string name, int pinion, int gear, GearMeshSpec spec);

    std::unique_ptr<Element> clone() const override;
    const char* kind() const override { return "gear_mesh"; }
    LawOutput evaluate(const LawInput& in) const override;
    double rest_stiffness() const override { return k_mean_; }  // mean mesh stiffness
    double rest_damping() const override { return spec_.damping; }
    double deflection_scale() const override { return spec_.backlash; }

    int num_surfaces() const override {
        return num_phase() + 2 * slots_ + static_cast<int>(offset_jumps_.size());
    }
    void surfaces(const LawInput& in, double* g) const override;
    int mode_for(const LawInput& in, const int* crossing) const override;
    void surface_rates(const LawInput& in, double accel, double phase_accel, double* dg,
                       double* d2g) const override;
    double time_to_surface(const LawInput& in, double accel) const override;
    int phase_dof() const override { return pinion_; }
    int reported_mode(const LawInput& in) const override;

    // Introspection (tests, Python).
    double period() const { return period_; }          // p = 2 pi / z_p
    double contact_length() const { return length_; }  // L
    double mean_stiffness() const { return k_mean_; }  // k_mean, N/m
    double pair_stiffness() const { return k_pair_; }  // k_pair, profile maximum
    int slots() const { return slots_; }               // S
    int num_phase() const { return static_cast<int>(phase_points_.size()); }
    const std::vector<double>& phase_points() const { return phase_points_; }  // events mod p
    int bridged_jumps() const { return bridged_; }  // jumps interpolated per pair
    const GearMeshSpec& spec() const { return spec_; }
    // Stiffness factor rho of pair n.
    double pair_scale(long n) const;
    // Mesh stiffness sum_j k_j at phi (no phase-interval continuation), N/m.
    double mesh_stiffness(double phi) const;
    // Flank state of every slot in `mode`: 0 free, +1 drive, -1 coast.
    std::vector<int> flank_states(int mode) const;
    // The pair held by slot `slot` at phase phi.
    long slot_pair(int slot, double phi) const;
    // Mesh phases of the offset's jumps (events), increasing.
    const std::vector<double>& offset_jumps() const { return offset_jumps_; }
    // The offset's error and backlash change at phi (m; its own interval, no continuation).
    void offset_at(double phi, double* error, double* backlash) const;
    // The offset interval held in `mode`.
    int offset_interval(int mode) const;
    // Geometric mode: pair n's extra half-clearance w (m) at local phase s and its first
    // two s-derivatives (zero in the lumped mesh).
    void pair_clearance(long n, double s, double* w, double* dw, double* ddw) const {
        clearance_at(n, s, w, dw, ddw);
    }

private:
    struct Segment {
        double start, end;
        std::array<double, 4> k;  // cubic in u = s - start
    };
    struct PairState {
        double k, dk, e, de, dde;  // stiffness, error and their s-derivatives
    };

    double mesh_phase(const LawInput& in) const { return in.phase + spec_.phase_offset; }
    // Global phase interval J holding phi: [x(J), x(J+1)).
    long interval_of(double phi) const;
    double interval_start(long j) const;
    // The interval of mode code `code` within reach of phi; false if none.
    bool interval_for_code(int code, double phi, long* j) const;
    // Stiffness of pair n at local phase s; with `clamp`, restricted to the segments the
    // pair crosses in interval j, continued beyond them.
    void stiffness_at(double s, bool clamp, long n, long j, double* k, double* dk) const;
    // Error of pair n at local phase s (continuous in phi, blended out of the zone).
    void error_at(long n, double s, double* e, double* de, double* dde) const;
    double tooth_error(long n) const;
    // Geometric mode: the extra half-clearance of pair n at local phase s, sin(alpha)
    // Delta a + D(s), with its s-derivatives (blended out of the tenancy like the error);
    // zero otherwise.
    void clearance_at(long n, double s, double* w, double* dw, double* ddw) const;
    void raw_clearance(long n, double s, double* w, double* dw, double* ddw) const;
    double centre_deviation(long n) const;
    // Geometric mode: the local phase where a pair whose rack tooth deviates by `deviation`
    // (m, + away from the gear) starts contact, s0 = deviation / (r_b sin(alpha)): a tooth
    // set back enters late. pair_entry(n): pair n's (0 for a gear pair).
    double entry_phase(double deviation) const;
    double pair_entry(long n) const;
    // Geometric mode: the half-clearance clearance_at blends to at the boundary between
    // pair n - S leaving a slot and pair n entering it (the mean of the two raw values a
    // quarter gap beyond it), fixed per pair; tabulated from pair rack_centre_first on,
    // constant outside the table (the centre deviations are).
    double blend_midpoint(long n) const;
    int code_of(int mode) const;
    int digit(int mode, int slot) const;
    // The offset in interval `interval` (continued beyond it) at phi: e, e', e'', b, b', b''.
    struct OffsetValue {
        double e = 0.0, de = 0.0, dde = 0.0, b = 0.0, db = 0.0, ddb = 0.0;
    };
    OffsetValue offset_value(double phi, int interval) const;
    int interval_behind(double phi) const;  // jump points <= phi

    int pinion_;
    GearMeshSpec spec_;
    double period_ = 0.0, length_ = 0.0, gap_ = 0.0;
    int slots_ = 0;
    std::vector<double> blend_midpoints_;  // geometric mode; see blend_midpoint
    std::vector<Segment> segments_;        // bridged stiffness over [0 - bridges, L + bridges]
    std::vector<double> seg_starts_;
    double k_mean_ = 0.0, k_pair_ = 0.0;
    std::vector<double> phase_points_;  // sorted in [0, p)
    std::vector<double> dk_pinion_, dk_gear_, depth_pinion_, depth_gear_;
    // Pits with a flank extent: depth over local phases [a, b] of the tooth's pairs.
    struct Pit {
        bool on_gear;
        int tooth;
        double depth, dk, a, b;  // m, N/m lost, local phases
    };
    std::vector<Pit> pits_;
    static void pit_window(const Pit& pit, double s, double* h, double* dh, double* ddh);
    bool has_pit(const Pit& pit, long n) const;
    void pit_depth(long n, double s, double* e, double* de, double* dde) const;
    // The pair's stiffness factor at local phase s: pair_scale(n) less its pits' losses.
    void pair_factor(long n, double s, double* rho, double* drho) const;
    int bridged_ = 0;
    long codes_ = 1;        // 2 K, or 1 without phase events
    long flank_codes_ = 1;  // 3^S
    std::vector<double> offset_jumps_;
    std::vector<int> jump_segments_;  // the first segment after each jump
};

}  // namespace gearcore
