// Model builder: forwards to gearcore::Model, which validates every argument.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <memory>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "gearcore/gear_mesh.hpp"
#include "gearcore/model.hpp"

namespace py = pybind11;
using gearcore::Harmonic;
using gearcore::Model;

namespace {

std::vector<Harmonic> to_harmonics(const std::vector<std::array<double, 3>>& rows) {
    std::vector<Harmonic> out;
    out.reserve(rows.size());
    for (const auto& r : rows) out.push_back(Harmonic{r[0], r[1], r[2]});
    return out;
}

// Rows (order, amplitude N m or N, phase rad).
std::vector<gearcore::EngineOrder> to_orders(const std::vector<std::array<double, 3>>& rows) {
    std::vector<gearcore::EngineOrder> out;
    out.reserve(rows.size());
    for (const auto& r : rows) out.push_back(gearcore::EngineOrder{r[0], r[1], r[2]});
    return out;
}

// Rows (end_angle rad, stiffness N m/rad, friction N m, damping N m s/rad).
std::vector<gearcore::ClutchStage> to_stages(const std::vector<std::array<double, 4>>& rows) {
    std::vector<gearcore::ClutchStage> out;
    out.reserve(rows.size());
    for (const auto& r : rows) out.push_back(gearcore::ClutchStage{r[0], r[1], r[2], r[3]});
    return out;
}

std::string or_ground(const std::optional<std::string>& b) { return b ? *b : std::string(); }

using Cubic = std::array<double, 4>;
// Rows (side "pinion" | "gear", tooth, width m, k_unit N/m/m (0: default), depth m).
using DefectRow = std::tuple<std::string, int, double, double, double>;

std::vector<gearcore::ToothDefect> to_defects(const std::vector<DefectRow>& rows) {
    std::vector<gearcore::ToothDefect> out;
    for (size_t k = 0; k < rows.size(); ++k) {
        const auto& [side, tooth, width, k_unit, depth] = rows[k];
        if (side != "pinion" && side != "gear")
            throw std::invalid_argument("defects[" + std::to_string(k) +
                                        "]: gear must be 'pinion' or 'gear', got '" + side + "'");
        out.push_back(gearcore::ToothDefect{side == "gear", tooth, width, k_unit, depth});
    }
    return out;
}

const gearcore::GearMesh& gear_mesh(const Model& self, const std::string& name) {
    const auto* mesh =
        dynamic_cast<const gearcore::GearMesh*>(self.elements()[self.element_index(name)].get());
    if (!mesh) throw std::invalid_argument("element '" + name + "' is not a gear mesh");
    return *mesh;
}

}  // namespace

void bind_model(py::module_& m) {
    py::class_<Model>(m, "Model")
        .def(py::init<>())
        .def("copy", [](const Model& self) { return Model(self); })
        .def("add_inertia", &Model::add_inertia, py::arg("name"), py::arg("inertia"))
        .def("add_mass", &Model::add_mass, py::arg("name"), py::arg("mass"))
        .def(
            "prescribe",
            [](Model& self, const std::string& dof, double position, double speed,
               const std::vector<std::array<double, 3>>& harmonics) {
                self.prescribe(dof, position, speed, to_harmonics(harmonics));
            },
            py::arg("dof"), py::arg("position"), py::arg("speed"), py::arg("harmonics"))
        .def("set_speed", &Model::set_speed, py::arg("dof"), py::arg("speed"),
             py::arg("acceleration"), py::arg("position"))
        .def("set_initial", &Model::set_initial, py::arg("dof"), py::arg("position"),
             py::arg("velocity"))
        .def(
            "add_spring",
            [](Model& self, const std::string& name, const std::string& a,
               const std::optional<std::string>& b, double stiffness, double damping, double arm_a,
               double arm_b) {
                self.add_spring(name, a, or_ground(b), stiffness, damping, arm_a, arm_b);
            },
            py::arg("name"), py::arg("a"), py::arg("b"), py::arg("stiffness"), py::arg("damping"),
            py::arg("arm_a"), py::arg("arm_b"))
        .def(
            "add_drag",
            [](Model& self, const std::string& name, const std::string& a,
               const std::optional<std::string>& b, double viscous, double coulomb,
               double coulomb_speed, double arm_a, double arm_b) {
                self.add_drag(name, a, or_ground(b), viscous, coulomb, coulomb_speed, arm_a, arm_b);
            },
            py::arg("name"), py::arg("a"), py::arg("b"), py::arg("viscous"), py::arg("coulomb"),
            py::arg("coulomb_speed"), py::arg("arm_a"), py::arg("arm_b"))
        .def(
            "add_clearance",
            [](Model& self, const std::string& name, const std::string& a,
               const std::optional<std::string>& b, double stiffness, double backlash,
               double damping, double arm_a, double arm_b, const std::string& law) {
                self.add_clearance(name, a, or_ground(b), stiffness, backlash, damping, arm_a,
                                   arm_b, law);
            },
            py::arg("name"), py::arg("a"), py::arg("b"), py::arg("stiffness"), py::arg("backlash"),
            py::arg("damping"), py::arg("arm_a"), py::arg("arm_b"), py::arg("law"))
        .def(
            "add_clutch_damper",
            [](Model& self, const std::string& name, const std::string& a,
               const std::optional<std::string>& b, const std::vector<std::array<double, 4>>& drive,
               const std::vector<std::array<double, 4>>& coast, double end_stop_stiffness,
               double friction_speed, double arm_a, double arm_b) {
                self.add_clutch_damper(name, a, or_ground(b), to_stages(drive), to_stages(coast),
                                       end_stop_stiffness, friction_speed, arm_a, arm_b);
            },
            py::arg("name"), py::arg("a"), py::arg("b"), py::arg("drive"), py::arg("coast"),
            py::arg("end_stop_stiffness"), py::arg("friction_speed"), py::arg("arm_a"),
            py::arg("arm_b"))
        .def(
            "add_gear_mesh",
            [](Model& self, const std::string& name, const std::string& pinion,
               const std::string& gear, double r_pinion, double r_gear, int z_pinion, int z_gear,
               const std::vector<double>& knots, const std::vector<Cubic>& stiffness,
               const std::vector<Cubic>& error, double backlash, double damping,
               const std::string& law, double phase_offset,
               const std::vector<double>& pinion_errors, const std::vector<double>& gear_errors,
               const std::vector<DefectRow>& defects, double face_width, bool error_in_damping,
               double jump_threshold, double jump_width, const std::string& lateral_pinion,
               const std::string& lateral_gear) {
                gearcore::GearMeshSpec spec;
                spec.base_radius_pinion = r_pinion;
                spec.base_radius_gear = r_gear;
                spec.teeth_pinion = z_pinion;
                spec.teeth_gear = z_gear;
                spec.profile = gearcore::PairProfile{knots, stiffness, error};
                spec.backlash = backlash;
                spec.damping = damping;
                spec.law = gearcore::parse_contact_law(law);
                spec.phase_offset = phase_offset;
                spec.pinion_errors = pinion_errors;
                spec.gear_errors = gear_errors;
                spec.defects = to_defects(defects);
                spec.face_width = face_width;
                spec.error_in_damping = error_in_damping;
                spec.jump_threshold = jump_threshold;
                spec.jump_width = jump_width;
                self.add_gear_mesh(name, pinion, gear, std::move(spec), lateral_pinion,
                                   lateral_gear);
            },
            py::arg("name"), py::arg("pinion"), py::arg("gear"), py::arg("r_pinion"),
            py::arg("r_gear"), py::arg("z_pinion"), py::arg("z_gear"), py::arg("knots"),
            py::arg("stiffness"), py::arg("error"), py::arg("backlash"), py::arg("damping"),
            py::arg("law"), py::arg("phase_offset"), py::arg("pinion_errors"),
            py::arg("gear_errors"), py::arg("defects"), py::arg("face_width"),
            py::arg("error_in_damping"), py::arg("jump_threshold"), py::arg("jump_width"),
            py::arg("lateral_pinion"), py::arg("lateral_gear"))
        .def(
            // A gear or rack mesh with terms of any coefficient (a rack's and its
            // carrier's translations, a floating shaft's slider DOFs): the GearMesh built
            // here and added as a generic element (the core checks the DOF indices).
            "add_mesh",
            [](Model& self, const std::string& name, const std::string& pinion,
               const std::string& gear, bool rack, double r_pinion, double r_gear, int z_pinion,
               int z_gear, const std::vector<double>& knots, const std::vector<Cubic>& stiffness,
               const std::vector<Cubic>& error, double backlash, double damping,
               const std::string& law, double phase_offset,
               const std::vector<double>& pinion_errors, const std::vector<double>& gear_errors,
               const std::vector<double>& rack_errors, long rack_first_tooth,
               const std::vector<double>& offset_knots, const std::vector<Cubic>& offset_error,
               const std::vector<Cubic>& offset_backlash, const std::vector<DefectRow>& defects,
               double face_width, bool error_in_damping, double jump_threshold, double jump_width,
               const std::vector<std::pair<std::string, double>>& terms) {
                gearcore::GearMeshSpec spec;
                spec.base_radius_pinion = r_pinion;
                spec.base_radius_gear = r_gear;
                spec.teeth_pinion = z_pinion;
                spec.teeth_gear = z_gear;
                spec.profile = gearcore::PairProfile{knots, stiffness, error};
                spec.backlash = backlash;
                spec.damping = damping;
                spec.law = gearcore::parse_contact_law(law);
                spec.phase_offset = phase_offset;
                spec.pinion_errors = pinion_errors;
                spec.gear_errors = gear_errors;
                spec.rack = rack;
                spec.rack_errors = rack_errors;
                spec.rack_first_tooth = rack_first_tooth;
                spec.offset = gearcore::MeshOffset{offset_knots, offset_error, offset_backlash};
                spec.defects = to_defects(defects);
                spec.face_width = face_width;
                spec.error_in_damping = error_in_damping;
                spec.jump_threshold = jump_threshold;
                spec.jump_width = jump_width;
                for (const auto& [dof, coef] : terms)
                    spec.lateral.push_back({self.dof_index(dof), coef});
                const int ip = self.dof_index(pinion);
                const int ig = rack ? -1 : self.dof_index(gear);
                self.add_element(
                    std::make_unique<gearcore::GearMesh>(name, ip, ig, std::move(spec)));
            },
            py::arg("name"), py::arg("pinion"), py::arg("gear"), py::arg("rack"),
            py::arg("r_pinion"), py::arg("r_gear"), py::arg("z_pinion"), py::arg("z_gear"),
            py::arg("knots"), py::arg("stiffness"), py::arg("error"), py::arg("backlash"),
            py::arg("damping"), py::arg("law"), py::arg("phase_offset"), py::arg("pinion_errors"),
            py::arg("gear_errors"), py::arg("rack_errors"), py::arg("rack_first_tooth"),
            py::arg("offset_knots"), py::arg("offset_error"), py::arg("offset_backlash"),
            py::arg("defects"), py::arg("face_width"), py::arg("error_in_damping"),
            py::arg("jump_threshold"), py::arg("jump_width"), py::arg("terms"))
        .def(
            "gear_mesh_offset",
            [](const Model& self, const std::string& name, const std::vector<double>& phi) {
                const gearcore::GearMesh& g = gear_mesh(self, name);
                std::vector<std::pair<double, double>> out;
                out.reserve(phi.size());
                for (double x : phi) {
                    double e, b;
                    g.offset_at(x, &e, &b);
                    out.emplace_back(e, b);
                }
                return out;
            },
            py::arg("name"), py::arg("phi"))
        .def(
            "gear_mesh_info",
            [](const Model& self, const std::string& name) {
                const gearcore::GearMesh& g = gear_mesh(self, name);
                py::dict d;
                d["period"] = g.period();
                d["contact_length"] = g.contact_length();
                d["mean_stiffness"] = g.mean_stiffness();
                d["pair_stiffness"] = g.pair_stiffness();
                d["slots"] = g.slots();
                d["phase_points"] = g.phase_points();
                d["bridged_jumps"] = g.bridged_jumps();
                d["offset_jumps"] = g.offset_jumps();
                return d;
            },
            py::arg("name"))
        .def(
            "gear_mesh_stiffness",
            [](const Model& self, const std::string& name, const std::vector<double>& phi) {
                const gearcore::GearMesh& g = gear_mesh(self, name);
                std::vector<double> out;
                out.reserve(phi.size());
                for (double x : phi) out.push_back(g.mesh_stiffness(x));
                return out;
            },
            py::arg("name"), py::arg("phi"))
        .def(
            "add_load",
            [](Model& self, const std::string& name, const std::string& dof, double mean,
               const std::vector<std::array<double, 3>>& harmonics) {
                self.add_load(name, dof, mean, to_harmonics(harmonics));
            },
            py::arg("name"), py::arg("dof"), py::arg("mean"), py::arg("harmonics"))
        .def(
            "add_angle_load",
            [](Model& self, const std::string& name, const std::string& dof,
               const std::string& reference, double mean,
               const std::vector<std::array<double, 3>>& orders) {
                self.add_angle_load(name, dof, reference, mean, to_orders(orders));
            },
            py::arg("name"), py::arg("dof"), py::arg("reference"), py::arg("mean"),
            py::arg("orders"))
        .def("forcing_frequencies", [](const Model& self) { return forcing_frequencies(self); })
        .def("dof_index", &Model::dof_index, py::arg("name"))
        .def("element_index", &Model::element_index, py::arg("name"))
        .def_property_readonly("num_free", &Model::num_free)
        .def_property_readonly("dof_names",
                               [](const Model& self) {
                                   std::vector<std::string> out;
                                   for (const auto& d : self.dofs()) out.push_back(d.name);
                                   return out;
                               })
        .def_property_readonly("dof_kinds",
                               [](const Model& self) {
                                   std::vector<std::string> out;
                                   for (const auto& d : self.dofs())
                                       out.push_back(d.kind == gearcore::DofKind::rotational
                                                         ? "rotational"
                                                         : "translational");
                                   return out;
                               })
        .def_property_readonly("prescribed",
                               [](const Model& self) {
                                   std::vector<bool> out;
                                   for (const auto& d : self.dofs()) out.push_back(d.prescribed);
                                   return out;
                               })
        .def_property_readonly("element_names",
                               [](const Model& self) {
                                   std::vector<std::string> out;
                                   for (const auto& e : self.elements()) out.push_back(e->name());
                                   return out;
                               })
        .def_property_readonly("element_kinds",
                               [](const Model& self) {
                                   std::vector<std::string> out;
                                   for (const auto& e : self.elements()) out.push_back(e->kind());
                                   return out;
                               })
        .def_property_readonly("load_names", [](const Model& self) {
            std::vector<std::string> out;
            for (const auto& l : self.loads()) out.push_back(l.name);
            return out;
        });
}
