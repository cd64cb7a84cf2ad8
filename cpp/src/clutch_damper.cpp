#include "gearcore/elements/clutch_damper.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "validate.hpp"

namespace gearcore {

namespace {

void check_side(const std::vector<ClutchStage>& stages, const char* side,
                const std::string& where) {
    if (stages.empty()) invalid(where + ": " + side + " needs at least one stage, got none");
    if (stages.size() > static_cast<size_t>(ClutchDamper::kMaxStages))
        invalid(where + ": " + side + " may have at most " +
                std::to_string(ClutchDamper::kMaxStages) + " stages, got " +
                std::to_string(stages.size()));
    for (size_t i = 0; i < stages.size(); ++i) {
        const std::string arg = std::string(side) + "[" + std::to_string(i) + "]";
        const ClutchStage& s = stages[i];
        require_positive(s.end_angle, (arg + " end_angle").c_str(), where);
        if (i > 0 && !(s.end_angle > stages[i - 1].end_angle))
            invalid(where + ": " + arg + " end_angle must be greater than the previous stage's (" +
                    format_value(stages[i - 1].end_angle) + " rad), got " +
                    format_value(s.end_angle) + ": end angles must increase strictly");
        require_positive(s.stiffness, (arg + " stiffness").c_str(), where);
        require_non_negative(s.friction, (arg + " friction").c_str(), where);
        require_non_negative(s.damping, (arg + " damping").c_str(), where);
    }
}

}  // namespace

ClutchDamper::ClutchDamper(std::string name, std::vector<Term> terms,
                           std::vector<ClutchStage> drive, std::vector<ClutchStage> coast,
                           double end_stop_stiffness, double friction_speed,
                           FrictionLaw friction_law)
    : Element(std::move(name), std::move(terms)), drive_(std::move(drive)),
      coast_(std::move(coast)), end_stop_stiffness_(end_stop_stiffness),
      friction_speed_(friction_speed), friction_law_(friction_law) {
    const std::string where = "clutch_damper '" + this->name() + "'";
    check_side(drive_, "drive_stages", where);
    if (coast_.empty()) coast_ = drive_;
    check_side(coast_, "coast_stages", where);
    if (friction_law_ == FrictionLaw::stick_slip)
        for (const auto* side : {&drive_, &coast_})
            if (side->size() > static_cast<size_t>(kMaxStickSlipStages))
                invalid(where + ": friction_law 'stick_slip' allows at most " +
                        std::to_string(kMaxStickSlipStages) +
                        " stages per side (the mode packs stage and slip state), got " +
                        std::to_string(side->size()));
    require_positive(end_stop_stiffness, "end_stop_stiffness", where);
    require_positive(friction_speed, "friction_speed", where);

    // Each region is anchored at its boundary nearer zero twist, where its torque is
    // known, so f = torque + k*(delta - anchor) is exact there and continuous at the next.
    auto side = [&](const std::vector<ClutchStage>& stages, double sign) {
        std::vector<Region> out;
        double start = 0.0, torque = 0.0;
        for (const ClutchStage& s : stages) {
            out.push_back({s.stiffness, sign * start, sign * torque, s.friction, s.damping});
            torque += s.stiffness * (s.end_angle - start);
            start = s.end_angle;
        }
        const ClutchStage& last = stages.back();
        out.push_back(
            {end_stop_stiffness_, sign * start, sign * torque, last.friction, last.damping});
        return out;
    };
    const std::vector<Region> d = side(drive_, 1.0), c = side(coast_, -1.0);
    const ClutchStage &d0 = drive_.front(), &c0 = coast_.front();
    // The idle stage is one line through zero twist unless its law differs between sides.
    split_ =
        !(d0.stiffness == c0.stiffness && d0.friction == c0.friction && d0.damping == c0.damping);

    regions_.assign(c.rbegin(), c.rend());  // coast end stop ... coast idle stage
    for (auto s = coast_.rbegin(); s != coast_.rend(); ++s) boundaries_.push_back(-s->end_angle);
    if (split_) {
        boundaries_.push_back(0.0);
    } else {
        regions_.pop_back();  // drive's idle line continues through zero twist
    }
    idle_ = static_cast<int>(regions_.size());
    regions_.insert(regions_.end(), d.begin(), d.end());
    for (const ClutchStage& s : drive_) boundaries_.push_back(s.end_angle);
}

std::unique_ptr<Element> ClutchDamper::clone() const {
    return std::make_unique<ClutchDamper>(*this);
}

const ClutchDamper::Region& ClutchDamper::region(int mode) const {
    // A mode outside the curve (never set by the solver) reads the nearest end stop.
    const int last = static_cast<int>(regions_.size()) - 1;
    return regions_[static_cast<size_t>(std::clamp(mode + idle_, 0, last))];
}

LawOutput ClutchDamper::evaluate(const LawInput& in) const {
    if (friction_law_ == FrictionLaw::stick_slip) {
        // Sliding: +-T_f, constant in the rate; stuck (slip 0): the network's constraint.
        const Region& r = region(friction_base(in.mode));
        const double spring = r.torque + r.stiffness * (in.delta - r.anchor);
        return {spring + r.damping * in.rate + r.friction * friction_slip(in.mode), r.stiffness,
                r.damping};
    }
    const Region& r = region(in.mode);
    const double th = std::tanh(in.rate / friction_speed_);
    const double spring = r.torque + r.stiffness * (in.delta - r.anchor);
    return {spring + r.damping * in.rate + r.friction * th, r.stiffness,
            r.damping + r.friction * (1.0 - th * th) / friction_speed_};
}

double ClutchDamper::rest_stiffness() const {
    return 0.5 * (drive_.front().stiffness + coast_.front().stiffness);
}

double ClutchDamper::rest_damping() const {
    return 0.5 * (drive_.front().damping + coast_.front().damping);
}

double ClutchDamper::deflection_scale() const {
    double narrowest = drive_.front().end_angle;
    for (const std::vector<ClutchStage>* side : {&drive_, &coast_})
        for (size_t i = 0; i < side->size(); ++i)
            narrowest = std::min(narrowest,
                                 (*side)[i].end_angle - (i > 0 ? (*side)[i - 1].end_angle : 0.0));
    return narrowest;
}

void ClutchDamper::surfaces(const LawInput& in, double* g) const {
    for (size_t s = 0; s < boundaries_.size(); ++s) g[s] = in.delta - boundaries_[s];
}

void ClutchDamper::surface_rates(const LawInput& in, double accel, double /*phase_accel*/,
                                 double* dg, double* d2g) const {
    std::fill(dg, dg + boundaries_.size(), in.rate);  // every surface is delta - boundary
    std::fill(d2g, d2g + boundaries_.size(), accel);
}

double ClutchDamper::time_to_surface(const LawInput& in, double accel) const {
    const int last = static_cast<int>(regions_.size()) - 1;
    const int region = std::clamp(stage_of(in.mode) + idle_, 0, last);
    double distance = std::numeric_limits<double>::infinity();
    if (region > 0) distance = std::min(distance, in.delta - boundaries_[region - 1]);
    if (region < last) distance = std::min(distance, boundaries_[region] - in.delta);
    if (!std::isfinite(distance)) return std::numeric_limits<double>::infinity();
    return time_to_cover(distance, in.rate, accel);
}

int ClutchDamper::mode_for(const LawInput& in, const int* crossing) const {
    // The region index is the number of boundaries below delta. At a root the surface
    // value is zero to rounding, so CVODE's crossing direction decides; exactly on a
    // boundary with no crossing reported, the current mode stands if it borders it.
    const int last = static_cast<int>(regions_.size()) - 1;
    const int current = std::clamp(stage_of(in.mode) + idle_, 0, last);
    int j = 0;
    for (size_t s = 0; s < boundaries_.size(); ++s) {
        const int below = static_cast<int>(s);  // region s lies below boundary s
        const double b = boundaries_[s];
        bool above;
        if (crossing[s] > 0) {
            above = true;
        } else if (crossing[s] < 0) {
            above = false;
        } else if (in.delta != b) {
            above = in.delta > b;
        } else if (current == below || current == below + 1) {
            above = current == below + 1;
        } else {
            above = b <= 0.0;  // the inner region, as mode_at
        }
        j += above ? 1 : 0;
    }
    // The slip state is the network's (stick_slip.cpp): kept as it is.
    if (friction_law_ == FrictionLaw::stick_slip)
        return friction_mode(j - idle_, friction_slip(in.mode));
    return j - idle_;
}

double ClutchDamper::friction_limit(const LawInput& in) const {
    if (friction_law_ != FrictionLaw::stick_slip) return -1.0;
    return region(friction_base(in.mode)).friction;
}

double ClutchDamper::spring_torque(double delta) const {
    const Region& r = region(mode_at(delta));
    return r.torque + r.stiffness * (delta - r.anchor);
}

int ClutchDamper::mode_at(double delta) const {
    int j = 0;
    for (double b : boundaries_) j += (delta > b || (delta == b && b <= 0.0)) ? 1 : 0;
    return j - idle_;
}

}  // namespace gearcore
