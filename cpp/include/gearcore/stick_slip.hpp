// Exact Coulomb friction (stick–slip) for the clutch damper's hysteresis and the drag's
// Coulomb part, the alternative to their tanh regularization (issue 24).
//
// With FrictionLaw::stick_slip an element's friction is no function of the relative rate
// delta'. It is one of three smooth laws, its slip state:
//     slip = +1   sliding, delta' > 0: the friction force is +T_f;
//     slip = -1   sliding, delta' < 0: the friction force is -T_f;
//     slip =  0   stuck: the friction force is the constraint force lambda that keeps the
//                 relative acceleration delta'' = 0, computed by the network from every
//                 other force (src/stick_slip.cpp); the element stays stuck while
//                 |lambda| <= T_f (static = kinetic friction, Karnopp's stick condition).
// The switching surfaces (the network's, after every element's own): while sliding
// g = delta' (the rate reaching zero: the element sticks if the constraint force it would
// need is within +-T_f, else it slides on with the opposite sign); while stuck g = T_f -
// lambda and T_f + lambda (break-away, in the direction of lambda).
//
// The element's mode packs the slip state beside its own discrete state `base` (a clutch
// damper's stage, 0 for a drag):
//     mode = 3 * base + slip,   base = round(mode / 3),   slip = mode - 3 * base.
// So a drag's mode is its slip state, and a clutch damper in its idle stage reads -1 / 0
// / +1, in drive stage 1 reads 2 / 3 / 4, in coast stage 1 reads -4 / -3 / -2. This is
// what Solution::mode and the event list report.
#pragma once

namespace gearcore {

enum class FrictionLaw {
    tanh,        // T_f * tanh(delta' / v_reg): smooth, the default
    stick_slip,  // exact Coulomb friction with stuck and sliding modes (above)
};

// The element's own mode (a clutch stage) of a packed mode.
constexpr int friction_base(int mode) { return mode >= -1 ? (mode + 1) / 3 : -((1 - mode) / 3); }
// The slip state (-1, 0, +1) of a packed mode.
constexpr int friction_slip(int mode) { return mode - 3 * friction_base(mode); }
// The packed mode of a base mode and a slip state.
constexpr int friction_mode(int base, int slip) { return 3 * base + slip; }

static_assert(friction_base(-5) == -2 && friction_slip(-5) == 1, "mode packing");
static_assert(friction_base(-4) == -1 && friction_slip(-4) == -1, "mode packing");
static_assert(friction_base(-2) == -1 && friction_slip(-2) == 1, "mode packing");
static_assert(friction_base(-1) == 0 && friction_slip(-1) == -1, "mode packing");
static_assert(friction_base(1) == 0 && friction_slip(1) == 1, "mode packing");
static_assert(friction_base(2) == 1 && friction_slip(2) == -1, "mode packing");

}  // namespace gearcore
