// Rack mesh: a gear (rotational DOF) meshing with a straight rack, described physically
// (the gear's and the rack's geometry, one tooth pair's profile, the rack's pitch and
// centre-distance errors along its length), and turned into the GearMesh that simulates
// it (gear_mesh.hpp, GearMeshSpec::rack and GearMeshSpec::offset).
//
// Kinematics. delta = r_b theta - cos(alpha) (x_rack - x_carrier) + sin(alpha) y_normal
// (+ extra terms), along the drive flank's line of action: the rack's translation along
// its length (`rack`), the gear centre's translation along the rack (`carrier`) and its
// approach towards the rack (`normal`: a smaller centre distance). Rolling (delta = 0)
// puts the gear centre at xi = x_carrier - x_rack = -r theta in the rack frame (r the
// pitch radius). The mesh phase is phi = theta + phase_offset, period p = 2 pi / z.
//
// Rack teeth. Pair n meets rack tooth j = rack_tooth - n (rack teeth are not periodic)
// and passes the pitch point at phi = n p + s_P, where the gear centre is at xi = j pitch:
// the contact position is xi(phi) = rack_tooth pitch - r (phi - s_P).
//
// Errors, as functions of the position xi along the rack (m, the rack's own frame; rack
// tooth j sits nominally at j pitch):
//  - pitch deviations f_j: tooth j's pitch (from tooth j - 1) grows by f_j, so every
//    later tooth moves with it: the tooth position error is cumulative,
//    P_j = sum_{i <= j} f_i. A tooth moved by P along the rack moves its flank by
//    P cos(alpha) along the line of action: pair n's error is cos(alpha) P_j (constant
//    during the pair's contact, so a per-tooth step arrives with the pair);
//  - centre-distance deviation Delta a(xi) (m, positive: the rack further from the
//    gear): steps (Delta a grows by `step` from xi >= position on) plus smoothstep
//    drifts (by change * w^2 (3 - 2 w), w = (xi - start)/(end - start) clipped to
//    [0, 1]). Moving the rack away by Delta a moves each flank by Delta a sin(alpha)
//    away from its gear tooth: the backlash along the line of action grows by
//    2 sin(alpha) Delta a about an unchanged centre. The mesh takes it as the offset's
//    backlash change b_o(phi) = 2 sin(alpha) Delta a(xi(phi)) at the gear centre's
//    position (the contact zone lies within a pitch of it), its steps as events.
//
// The offset is exact, not fitted: between two knots (the steps and the drifts' ends,
// mapped to mesh phase) Delta a is a constant plus, per drift inside its ramp, the
// smoothstep of a variable linear in phi, so each interval's cubic in u = phi - knot is
// the smoothstep's Taylor expansion there (rack_mesh.cpp).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "gearcore/elements/clearance.hpp"
#include "gearcore/elements/gear_mesh.hpp"

namespace gearcore {

// Rack tooth `tooth`'s pitch deviation f_j, m (the pitch from tooth j - 1 to j grows by it).
struct RackPitchDeviation {
    long tooth = 0;
    double deviation = 0.0;
};

// From xi = position (m) on, the centre distance grows by `step` (m): a misaligned splice.
struct RackCentreStep {
    double position = 0.0;
    double step = 0.0;
};

// A smoothstep ramp of the centre distance by `change` (m) from xi = start to end (m,
// end > start), staying at `change` beyond: bending, a sloping mounting surface.
struct RackCentreDrift {
    double start = 0.0;
    double end = 0.0;
    double change = 0.0;
};

struct RackMeshSpec {
    // The gear.
    double base_radius = 0.0;     // m, r_b: delta's coefficient of theta
    double pitch_radius = 0.0;    // m, r = r_b / cos(alpha): rolls on the rack's pitch line
    int teeth = 0;                // z: the mesh period is 2 pi / z
    double pressure_angle = 0.0;  // rad, the working (transverse) pressure angle alpha
    // The rack and the pair.
    double rack_pitch = 0.0;         // m, 2 pi r / z (the transverse pitch along the rack)
    double pitch_point_phase = 0.0;  // rad, s_P: a pair's local phase at the pitch point
    double face_width = 0.0;         // m, the common face width
    PairProfile profile;             // one tooth pair, in gear angle (see gear_mesh.hpp)
    double backlash = 0.0;           // m along the line of action, total
    double damping = 0.0;            // N s/m, mean mesh damping
    ContactLaw law = ContactLaw::elastobacklash;
    double phase_offset = 0.0;  // rad of gear angle added to theta
    long rack_tooth = 0;        // the rack tooth of pair 0
    bool error_in_damping = false;
    // Geometric tooth ends (gear_mesh.hpp): contact starts and ends where the tooth
    // corners touch, and each rack tooth carries the centre distance at its own position
    // (only the teeth beyond a joint are offset). false: the lumped mesh, its stiffness
    // switching at the nominal ends and the centre distance at the gear centre's position
    // applied to every pair at once.
    bool geometric = false;
    double jump_threshold = 0.05;  // as GearMeshSpec
    double jump_width = 0.02;      // as GearMeshSpec
    // The rack's errors (none: a perfect rack). Pitch deviations in any order, each tooth
    // once; a zero deviation is no deviation.
    std::vector<RackPitchDeviation> pitch_deviations;
    std::vector<RackCentreStep> centre_steps;
    std::vector<RackCentreDrift> centre_drifts;
    // Translational DOFs of delta (empty: none): the rack along its length, the gear
    // centre along the rack, the gear centre towards the rack.
    std::string rack;
    std::string carrier;
    std::string normal;
    // Further translational DOFs of delta with their coefficients (m/m).
    std::vector<std::pair<std::string, double>> extra_terms;
    // The widest span of deviated rack teeth (their errors are held per pair, one per
    // tooth from the first deviated to the last: two deviations a billion teeth apart
    // would be 8 GB).
    long max_teeth = GearMesh::kMaxTeeth;
};

// Limits of the errors (std::invalid_argument beyond), as fractions of the rack pitch:
// beyond them a rack tooth no longer meets its nominal gear tooth, so the mesh's pairing
// of teeth would be wrong. |f_j| and the largest |Delta a| the steps and drifts can add
// up to at most kRackPitchLimit pitch, |P_j| at most kRackPositionLimit pitch.
constexpr double kRackPitchLimit = 0.05;
constexpr double kRackPositionLimit = 0.1;
// |tooth index| limit (rack_tooth, pitch deviations): j pitch stays exact in double and
// the index arithmetic cannot overflow.
constexpr long long kMaxRackToothIndex = 1LL << 53;

// Cumulative position error P_j (m) of rack tooth `tooth`: the sum of the deviations of
// the teeth up to it, in increasing tooth order. Assumes a validated spec.
double rack_tooth_position(const RackMeshSpec& spec, long tooth);
// Centre-distance deviation Delta a (m) at rack position xi (m); a step counts from its
// position on (xi >= position). A geometric mesh gives rack tooth j the value at its
// nominal position j pitch.
double rack_centre_distance(const RackMeshSpec& spec, double xi);
// Positions (m) where Delta a changes form: the steps and the drifts' ends, sorted,
// without repeats.
std::vector<double> rack_centre_knots(const RackMeshSpec& spec);

// The GearMeshSpec of a rack mesh, without its DOF terms (GearMeshSpec::lateral, which
// Model::add_rack_mesh resolves from the DOF names): validates every field of `spec`
// except the DOF names and the profile (whose shape GearMesh checks), throwing
// std::invalid_argument naming the field and its value, prefixed by `where`.
GearMeshSpec rack_gear_mesh_spec(const RackMeshSpec& spec, const std::string& where);

}  // namespace gearcore
