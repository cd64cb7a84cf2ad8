// Multi-stage clutch damper: a piecewise-linear torque-twist curve with hysteresis friction.
//
// delta = arm_a*q_a - arm_b*q_b is the twist (positive: drive side, negative: coast side).
// Each side is a list of stages from zero twist outwards; stage i covers
// |delta| in [end_{i-1}, end_i] (end_{-1} = 0; stage 0 is the pre-damper / idle stage) with
// stiffness k_i; beyond the last stage an end stop of stiffness k_stop continues. The
// spring torque is continuous in delta (each stage starts at the torque the previous
// one ended with) and odd-signed: it opposes the twist on both sides.
//
// Each stage also carries a hysteresis friction torque T_f,i and a viscous damping c_i
// on the relative speed: f = spring(delta) + c_i*delta' + T_f,i*tanh(delta'/v_reg).
// tanh regularizes Coulomb friction (v_reg = friction_speed); the friction loop of a
// sinusoidal twist of amplitude A inside one stage encloses 4*T_f*A once v_reg is small
// against the twist speed. The end stop keeps the last stage's friction and damping.
//
// Modes and events. The curve splits the delta axis into regions (the stages and the
// end stops of both sides); every boundary between two regions is a switching surface
// g = delta - boundary, located as an event. The mode is the region, counted from the
// idle stage:
//     0                  the idle stage (stage 0), on both sides of zero twist;
//     +i, i = 1..n_d-1   drive stage i;     +n_d   the drive end stop;
//     -i, i = 1..n_c-1   coast stage i;     -n_c   the coast end stop.
// If the idle stage's law differs between the sides (its stiffness, friction or damping;
// its travel may differ freely), zero twist is a boundary too: mode 0 is then the drive
// half of the idle stage, its coast half is mode -1 and the coast modes shift by one
// (coast stage i is -(i+1), the coast end stop -(n_c+1)). Inside a mode the law is that
// region's line continued across its boundaries, so the right-hand side is smooth
// between events, as for the clearance.
//
// Exact stick–slip (FrictionLaw::stick_slip, gearcore/stick_slip.hpp): the friction is
// +-T_f,i while sliding and the network's constraint force while stuck; friction_speed is
// unused. The mode packs the stage above with the slip state: mode = 3*stage + slip
// (slip -1 / 0 stuck / +1), so at most kMaxStickSlipStages stages per side fit the
// reported signed char.
#pragma once

#include <vector>

#include "gearcore/element.hpp"
#include "gearcore/stick_slip.hpp"

namespace gearcore {

struct ClutchStage {
    double end_angle = 0.0;  // rad, |delta| where the stage ends (> 0, increasing)
    double stiffness = 0.0;  // N m/rad (per unit of delta)
    double friction = 0.0;   // N m, hysteresis friction torque T_f (the loop is 2*T_f high)
    double damping = 0.0;    // N m s/rad, viscous
};

class ClutchDamper final : public Element {
public:
    // Stages at most kMaxStages per side (the mode is stored as a signed char).
    static constexpr int kMaxStages = 100;
    // With stick_slip: 3 * (stages + 2) + 1 <= 127 (a split idle stage shifts one side).
    static constexpr int kMaxStickSlipStages = 39;

    // drive: stages for delta > 0; coast: stages for delta < 0 (end angles as positive
    // magnitudes), empty for the mirror image of drive. end_stop_stiffness in N m/rad,
    // friction_speed (v_reg) in rad/s of delta'. Throws std::invalid_argument naming the
    // argument and its value.
    ClutchDamper(std::string name, std::vector<Term> terms, std::vector<ClutchStage> drive,
                 std::vector<ClutchStage> coast, double end_stop_stiffness, double friction_speed,
                 FrictionLaw friction_law = FrictionLaw::tanh);

    std::unique_ptr<Element> clone() const override;
    const char* kind() const override { return "clutch_damper"; }
    LawOutput evaluate(const LawInput& in) const override;
    // Stiffness of the stage holding zero twist (the mean of the two idle halves if they
    // differ: the slope seen by a small symmetric oscillation).
    double rest_stiffness() const override;
    // Viscous damping of that stage only. Friction is left out: at rest a Coulomb
    // friction sticks, which is no damping coefficient at all; the regularized slope
    // T_f/v_reg is an artefact of v_reg (it grows without bound as v_reg -> 0), and the
    // equivalent viscous damping of a sliding friction, 4 T_f/(pi omega A), depends on
    // the amplitude A, which a linearization at rest does not have.
    double rest_damping() const override;
    // The narrowest stage, so a stage below the default 1 urad position scale is resolved.
    double deflection_scale() const override;

    int num_surfaces() const override { return static_cast<int>(boundaries_.size()); }
    void surfaces(const LawInput& in, double* g) const override;
    int mode_for(const LawInput& in, const int* crossing) const override;
    void surface_rates(const LawInput& in, double accel, double phase_accel, double* dg,
                       double* d2g) const override;
    // The time to reach the nearer boundary of the current stage.
    double time_to_surface(const LawInput& in, double accel) const override;
    // The stage's T_f with stick_slip, else -1.
    double friction_limit(const LawInput& in) const override;

    // The spring torque of the curve at delta (friction and damping excluded).
    double spring_torque(double delta) const;
    // The mode of the region holding delta (boundaries belong to the inner region).
    int mode_at(double delta) const;
    // Lowest and highest mode.
    int min_mode() const { return -idle_; }
    int max_mode() const { return static_cast<int>(regions_.size()) - 1 - idle_; }
    // Switching surfaces, ascending in delta.
    const std::vector<double>& boundaries() const { return boundaries_; }
    // Whether zero twist is a boundary (the idle stage's law differs between the sides).
    bool idle_split() const { return split_; }

    const std::vector<ClutchStage>& drive() const { return drive_; }
    const std::vector<ClutchStage>& coast() const { return coast_; }
    double end_stop_stiffness() const { return end_stop_stiffness_; }
    double friction_speed() const { return friction_speed_; }
    FrictionLaw friction_law() const { return friction_law_; }
    // The stage of a mode (the mode itself with tanh, its base with stick_slip).
    int stage_of(int mode) const {
        return friction_law_ == FrictionLaw::stick_slip ? friction_base(mode) : mode;
    }

private:
    // One line of the curve: f = torque + stiffness*(delta - anchor) + damping*rate
    // + friction*tanh(rate/v_reg), anchored at its boundary nearer zero twist.
    struct Region {
        double stiffness, anchor, torque, friction, damping;
    };
    const Region& region(int mode) const;

    std::vector<ClutchStage> drive_, coast_;
    double end_stop_stiffness_;
    double friction_speed_;
    FrictionLaw friction_law_;
    std::vector<Region> regions_;     // ascending in delta
    std::vector<double> boundaries_;  // boundaries_[s] lies between regions s and s+1
    int idle_ = 0;                    // index of the region of mode 0
    bool split_ = false;              // zero twist is a boundary (asymmetric idle stage)
};

}  // namespace gearcore
