#include "gearcore/model.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>

#include "gearcore/elements/clearance.hpp"
#include "gearcore/elements/clutch_damper.hpp"
#include "gearcore/elements/drag.hpp"
#include "gearcore/elements/spring_damper.hpp"
#include "validate.hpp"

namespace gearcore {

namespace {

void check_harmonics(const std::vector<Harmonic>& harmonics, const std::string& where) {
    for (size_t k = 0; k < harmonics.size(); ++k) {
        const std::string at = where + ", harmonics[" + std::to_string(k) + "]";
        require_finite(harmonics[k].omega, "omega", at);
        require_finite(harmonics[k].amplitude, "amplitude", at);
        require_finite(harmonics[k].phase, "phase", at);
    }
}

}  // namespace

Model::Model(const Model& other) : dofs_(other.dofs_), loads_(other.loads_) {
    elements_.reserve(other.elements_.size());
    for (const ElementPtr& e : other.elements_) elements_.push_back(e->clone());
}

Model& Model::operator=(const Model& other) {
    if (this != &other) {
        Model copy(other);
        *this = std::move(copy);
    }
    return *this;
}

void Model::check_new_name(const std::string& name, const char* what) const {
    if (name.empty()) invalid(std::string(what) + " name must not be empty");
    for (const Dof& d : dofs_)
        if (d.name == name) invalid("name '" + name + "' is already used by a DOF");
    for (const ElementPtr& e : elements_)
        if (e->name() == name)
            invalid("name '" + name + "' is already used by element (" + e->kind() + ")");
    for (const Load& l : loads_)
        if (l.name == name) invalid("name '" + name + "' is already used by a load");
}

int Model::add_dof(const std::string& name, DofKind kind, double inertia, const char* what) {
    check_new_name(name, "DOF");
    const std::string where =
        std::string(kind == DofKind::rotational ? "add_inertia" : "add_mass") + " '" + name + "'";
    require_positive(inertia, what, where);
    Dof d;
    d.name = name;
    d.kind = kind;
    d.inertia = inertia;
    dofs_.push_back(std::move(d));
    return static_cast<int>(dofs_.size()) - 1;
}

int Model::add_inertia(const std::string& name, double inertia) {
    return add_dof(name, DofKind::rotational, inertia, "inertia");
}

int Model::add_mass(const std::string& name, double mass) {
    return add_dof(name, DofKind::translational, mass, "mass");
}

int Model::dof_index(const std::string& name) const {
    for (size_t i = 0; i < dofs_.size(); ++i)
        if (dofs_[i].name == name) return static_cast<int>(i);
    std::string known;
    for (const Dof& d : dofs_) known += (known.empty() ? "'" : ", '") + d.name + "'";
    invalid("unknown DOF '" + name + "' (known: " + (known.empty() ? "none" : known) + ")");
}

int Model::element_index(const std::string& name) const {
    for (size_t i = 0; i < elements_.size(); ++i)
        if (elements_[i]->name() == name) return static_cast<int>(i);
    invalid("unknown element '" + name + "'");
}

int Model::num_free() const {
    int n = 0;
    for (const Dof& d : dofs_) n += d.prescribed ? 0 : 1;
    return n;
}

void Model::prescribe(const std::string& dof, double position, double speed,
                      const std::vector<Harmonic>& harmonics) {
    const int i = dof_index(dof);
    Dof& d = dofs_[i];
    const std::string where = "prescribe '" + dof + "'";
    if (d.prescribed) invalid(where + ": DOF is already prescribed");
    if (d.initial_position || d.initial_velocity)
        invalid(where + ": DOF has an initial state; a prescribed motion defines it");
    for (const Load& l : loads_)
        if (l.dof == i) invalid(where + ": DOF carries load '" + l.name + "'");
    if (d.nominal.speed != 0.0 || d.nominal.acceleration != 0.0)
        invalid(where + ": DOF already has a nominal speed from set_speed");
    require_finite(position, "position", where);
    require_finite(speed, "speed", where);
    check_harmonics(harmonics, where);
    d.prescribed = true;
    d.nominal = NominalMotion{position, speed, 0.0};
    d.harmonics = harmonics;
}

void Model::set_speed(const std::string& dof, double speed, double acceleration, double position) {
    const int i = dof_index(dof);
    const std::string where = "set_speed '" + dof + "'";
    if (dofs_[i].prescribed)
        invalid(where + ": DOF is prescribed; its motion comes from prescribe");
    require_finite(speed, "speed", where);
    require_finite(acceleration, "acceleration", where);
    require_finite(position, "position", where);
    dofs_[i].nominal = NominalMotion{position, speed, acceleration};
}

void Model::set_initial(const std::string& dof, std::optional<double> position,
                        std::optional<double> velocity) {
    const int i = dof_index(dof);
    const std::string where = "set_initial '" + dof + "'";
    if (dofs_[i].prescribed)
        invalid(where + ": DOF is prescribed; its initial state follows its motion");
    if (position) require_finite(*position, "position", where);
    if (velocity) require_finite(*velocity, "velocity", where);
    if (position) dofs_[i].initial_position = position;
    if (velocity) dofs_[i].initial_velocity = velocity;
}

std::vector<Term> Model::two_point_terms(const std::string& element, const std::string& a,
                                         const std::string& b, double arm_a, double arm_b) const {
    const std::string where = "element '" + element + "'";
    require_finite(arm_a, "arms[0]", where);
    require_finite(arm_b, "arms[1]", where);
    if (arm_a == 0.0) invalid(where + ": arms[0] must be non-zero, got 0");
    std::vector<Term> terms{{dof_index(a), arm_a}};
    if (!b.empty()) {
        if (arm_b == 0.0) invalid(where + ": arms[1] must be non-zero, got 0");
        const int ib = dof_index(b);
        if (ib == terms[0].dof) invalid(where + ": a and b are the same DOF '" + a + "'");
        terms.push_back({ib, -arm_b});
    }
    return terms;
}

void Model::add_spring(const std::string& name, const std::string& a, const std::string& b,
                       double stiffness, double damping, double arm_a, double arm_b) {
    check_new_name(name, "element");
    elements_.push_back(std::make_unique<SpringDamper>(
        name, two_point_terms(name, a, b, arm_a, arm_b), stiffness, damping));
}

void Model::add_drag(const std::string& name, const std::string& a, const std::string& b,
                     double viscous, double coulomb, double coulomb_speed, double arm_a,
                     double arm_b, FrictionLaw friction_law) {
    check_new_name(name, "element");
    elements_.push_back(std::make_unique<Drag>(name, two_point_terms(name, a, b, arm_a, arm_b),
                                               viscous, coulomb, coulomb_speed, friction_law));
}

void Model::add_clearance(const std::string& name, const std::string& a, const std::string& b,
                          double stiffness, double backlash, double damping, double arm_a,
                          double arm_b, ContactLaw law) {
    check_new_name(name, "element");
    elements_.push_back(std::make_unique<Clearance>(name, two_point_terms(name, a, b, arm_a, arm_b),
                                                    stiffness, backlash, damping, law));
}

void Model::add_clutch_damper(const std::string& name, const std::string& a, const std::string& b,
                              const std::vector<ClutchStage>& drive,
                              const std::vector<ClutchStage>& coast, double end_stop_stiffness,
                              double friction_speed, double arm_a, double arm_b,
                              FrictionLaw friction_law) {
    check_new_name(name, "element");
    elements_.push_back(
        std::make_unique<ClutchDamper>(name, two_point_terms(name, a, b, arm_a, arm_b), drive,
                                       coast, end_stop_stiffness, friction_speed, friction_law));
}

void Model::add_gear_mesh(const std::string& name, const std::string& pinion,
                          const std::string& gear, GearMeshSpec spec,
                          const std::string& lateral_pinion, const std::string& lateral_gear) {
    check_new_name(name, "element");
    const std::string where = "gear mesh '" + name + "'";
    const int ip = dof_index(pinion);
    const int ig = dof_index(gear);
    if (ip == ig) invalid(where + ": pinion and gear are the same DOF '" + pinion + "'");
    for (const auto& [i, what] : {std::pair<int, const char*>{ip, "pinion"}, {ig, "gear"}})
        if (dofs_[i].kind != DofKind::rotational)
            invalid(where + ": " + what + " '" + dofs_[i].name +
                    "' must be a rotational DOF (add_inertia)");
    spec.lateral.clear();
    std::vector<int> used{ip, ig};
    for (const auto& [dof, coef, what] :
         {std::tuple<std::string, double, const char*>{lateral_pinion, 1.0, "lateral pinion"},
          {lateral_gear, -1.0, "lateral gear"}}) {
        if (dof.empty()) continue;
        const int i = dof_index(dof);
        if (dofs_[i].kind != DofKind::translational)
            invalid(where + ": " + what + " DOF '" + dof + "' must be translational (add_mass)");
        if (std::find(used.begin(), used.end(), i) != used.end())
            invalid(where + ": " + what + " DOF '" + dof + "' is already one of the mesh's DOFs");
        used.push_back(i);
        spec.lateral.push_back({i, coef});
    }
    elements_.push_back(std::make_unique<GearMesh>(name, ip, ig, std::move(spec)));
}

void Model::add_rack_mesh(const std::string& name, const std::string& gear,
                          const RackMeshSpec& spec) {
    check_new_name(name, "element");
    const std::string where = "rack mesh '" + name + "'";
    const int ig = dof_index(gear);
    if (dofs_[ig].kind != DofKind::rotational)
        invalid(where + ": gear '" + gear + "' must be a rotational DOF (add_inertia)");
    const double ca = std::cos(spec.pressure_angle), sa = std::sin(spec.pressure_angle);
    // delta = r_b theta - cos(alpha) x_rack + cos(alpha) x_carrier + sin(alpha) y_normal
    // + the extra terms: each a translational DOF, none twice.
    std::vector<int> used{ig};
    std::vector<Term> lateral;
    auto add_term = [&](const std::string& dof, double coef, const std::string& what) {
        const int i = dof_index(dof);
        if (dofs_[i].kind != DofKind::translational)
            invalid(where + ": " + what + " '" + dof + "' must be a translational DOF (add_mass)");
        if (std::find(used.begin(), used.end(), i) != used.end())
            invalid(where + ": " + what + " '" + dof + "' is already one of the mesh's DOFs");
        used.push_back(i);
        lateral.push_back({i, coef});
    };
    for (const auto& [dof, coef, what] :
         {std::tuple<const std::string&, double, const char*>{spec.rack, -ca, "rack"},
          {spec.carrier, ca, "carrier"},
          {spec.normal, sa, "normal"}})
        if (!dof.empty()) add_term(dof, coef, what);
    for (size_t k = 0; k < spec.extra_terms.size(); ++k) {
        const auto& [dof, coef] = spec.extra_terms[k];
        const std::string what = "extra_terms[" + std::to_string(k) + "]";
        require_finite(coef, (what + " coefficient").c_str(), where);
        add_term(dof, coef, what + " DOF");
    }
    GearMeshSpec mesh = rack_gear_mesh_spec(spec, where);
    mesh.lateral = std::move(lateral);
    elements_.push_back(std::make_unique<GearMesh>(name, ig, -1, std::move(mesh)));
}

void Model::add_element(ElementPtr element) {
    if (!element) invalid("add_element: element must not be null");
    check_new_name(element->name(), "element");
    if (element->terms().empty()) invalid("element '" + element->name() + "': it acts on no DOF");
    for (const Term& t : element->terms()) {
        if (t.dof < 0 || t.dof >= static_cast<int>(dofs_.size()))
            invalid("element '" + element->name() + "': DOF index " + std::to_string(t.dof) +
                    " out of range");
        require_finite(t.coef, "coefficient", "element '" + element->name() + "'");
    }
    elements_.push_back(std::move(element));
}

void Model::add_load(const std::string& name, const std::string& dof, double mean,
                     const std::vector<Harmonic>& harmonics) {
    check_new_name(name, "load");
    const int i = dof_index(dof);
    const std::string where = "add_load '" + name + "'";
    if (dofs_[i].prescribed)
        invalid(where + ": DOF '" + dof + "' is prescribed; a load on it has no effect");
    require_finite(mean, "mean", where);
    check_harmonics(harmonics, where);
    Load load;
    load.name = name;
    load.dof = i;
    load.mean = mean;
    load.harmonics = harmonics;
    loads_.push_back(std::move(load));
}

void Model::add_angle_load(const std::string& name, const std::string& dof,
                           const std::string& reference, double mean,
                           const std::vector<EngineOrder>& orders) {
    check_new_name(name, "load");
    const std::string where = "add_angle_load '" + name + "'";
    const int i = dof_index(dof);
    const int r = dof_index(reference);
    if (dofs_[i].prescribed)
        invalid(where + ": DOF '" + dof + "' is prescribed; a load on it has no effect");
    // Orders count cycles per revolution: a translational reference has no revolution.
    if (dofs_[r].kind != DofKind::rotational)
        invalid(where + ": reference '" + reference +
                "' is translational; engine orders need a rotational reference DOF");
    require_finite(mean, "mean", where);
    for (size_t k = 0; k < orders.size(); ++k) {
        const std::string at = where + ", orders[" + std::to_string(k) + "]";
        require_positive(orders[k].order, "order", at);
        require_finite(orders[k].amplitude, "amplitude", at);
        require_finite(orders[k].phase, "phase", at);
    }
    Load load;
    load.name = name;
    load.dof = i;
    load.mean = mean;
    load.reference = r;
    load.orders = orders;
    loads_.push_back(std::move(load));
}

void Model::check_complete() const {
    if (dofs_.empty()) invalid("model has no DOFs: add one with add_inertia or add_mass");
    if (num_free() == 0) invalid("model has no free DOF: every DOF is prescribed");
}

std::vector<double> initial_deviation_state(const Model& model, double t0) {
    const int n = model.num_free();
    std::vector<double> y(2 * static_cast<size_t>(n), 0.0);
    size_t s = 0;
    for (const Dof& d : model.dofs()) {
        if (d.prescribed) continue;
        if (d.initial_position) y[s] = *d.initial_position - d.nominal.at(t0);
        if (d.initial_velocity)
            y[static_cast<size_t>(n) + s] = *d.initial_velocity - d.nominal.rate(t0);
        ++s;
    }
    return y;
}

void subtract_nominal_motion(const Model& model, double t, double* state) {
    const auto n = static_cast<size_t>(model.num_free());
    size_t s = 0;
    for (const Dof& d : model.dofs()) {
        if (d.prescribed) continue;
        state[s] -= d.nominal.at(t);
        state[n + s] -= d.nominal.rate(t);
        ++s;
    }
}

std::vector<double> forcing_frequencies(const Model& model) {
    std::vector<double> out;
    auto add = [&out](double w) {
        if (std::abs(w) > 0.0 && std::isfinite(w)) out.push_back(std::abs(w));
    };
    for (const Dof& d : model.dofs())
        for (const Harmonic& h : d.harmonics)
            if (h.amplitude != 0.0) add(h.omega);
    for (const Load& l : model.loads()) {
        for (const Harmonic& h : l.harmonics)
            if (h.amplitude != 0.0) add(h.omega);
        if (l.reference >= 0)
            for (const EngineOrder& o : l.orders)
                if (o.amplitude != 0.0) add(o.order * model.dofs()[l.reference].nominal.speed);
    }
    for (const ElementPtr& e : model.elements()) {
        const auto* mesh = dynamic_cast<const GearMesh*>(e.get());
        if (!mesh) continue;
        const GearMeshSpec& spec = mesh->spec();
        const double pinion = model.dofs()[mesh->phase_dof()].nominal.speed;
        add(spec.teeth_pinion * pinion);
        bool pinion_teeth = !spec.pinion_errors.empty(), gear_teeth = !spec.gear_errors.empty();
        for (const ToothDefect& d : spec.defects) (d.on_gear ? gear_teeth : pinion_teeth) = true;
        if (pinion_teeth) add(pinion);
        // The gear turns at z_p/z_g of the pinion's rate on a consistent nominal motion.
        if (gear_teeth && !spec.rack)
            add(pinion * spec.teeth_pinion / static_cast<double>(spec.teeth_gear));
    }
    return out;
}

}  // namespace gearcore
