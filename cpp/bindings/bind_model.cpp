// Model builder: forwards to gearcore::Model, which validates every argument.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <memory>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "enums.hpp"
#include "gearcore/elements/gear_mesh.hpp"
#include "gearcore/elements/rack_mesh.hpp"
#include "gearcore/model.hpp"

namespace py = pybind11;
using gearcore::Harmonic;
using gearcore::Model;
using gearcore::RackMeshSpec;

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
// Rows (side "pinion" | "gear", tooth, width m, k_unit N/m/m (0: default), depth m,
// start, end: the depth's extent, fractions of the path of contact; 0, 0: all of it).
using DefectRow = std::tuple<std::string, int, double, double, double, double, double>;

std::vector<gearcore::ToothDefect> to_defects(const std::vector<DefectRow>& rows) {
    std::vector<gearcore::ToothDefect> out;
    for (size_t k = 0; k < rows.size(); ++k) {
        const auto& [side, tooth, width, k_unit, depth, start, end] = rows[k];
        if (side != "pinion" && side != "gear")
            throw std::invalid_argument("defects[" + std::to_string(k) +
                                        "]: gear must be 'pinion' or 'gear', got '" + side + "'");
        out.push_back(
            gearcore::ToothDefect{side == "gear", tooth, width, k_unit, depth, start, end});
    }
    return out;
}

// The rack errors as Python tuples: (tooth, deviation m), (position m, step m),
// (start m, end m, change m).
using DeviationRow = std::pair<long, double>;
using StepRow = std::pair<double, double>;
using DriftRow = std::tuple<double, double, double>;

std::vector<DeviationRow> deviation_rows(const RackMeshSpec& s) {
    std::vector<DeviationRow> out;
    for (const auto& d : s.pitch_deviations) out.emplace_back(d.tooth, d.deviation);
    return out;
}
std::vector<gearcore::RackPitchDeviation> to_deviations(const std::vector<DeviationRow>& rows) {
    std::vector<gearcore::RackPitchDeviation> out;
    for (const auto& [tooth, deviation] : rows) out.push_back({tooth, deviation});
    return out;
}
std::vector<StepRow> step_rows(const RackMeshSpec& s) {
    std::vector<StepRow> out;
    for (const auto& st : s.centre_steps) out.emplace_back(st.position, st.step);
    return out;
}
std::vector<gearcore::RackCentreStep> to_steps(const std::vector<StepRow>& rows) {
    std::vector<gearcore::RackCentreStep> out;
    for (const auto& [position, step] : rows) out.push_back({position, step});
    return out;
}
std::vector<DriftRow> drift_rows(const RackMeshSpec& s) {
    std::vector<DriftRow> out;
    for (const auto& d : s.centre_drifts) out.emplace_back(d.start, d.end, d.change);
    return out;
}
std::vector<gearcore::RackCentreDrift> to_drifts(const std::vector<DriftRow>& rows) {
    std::vector<gearcore::RackCentreDrift> out;
    for (const auto& [start, end, change] : rows) out.push_back({start, end, change});
    return out;
}

const gearcore::GearMesh& gear_mesh(const Model& self, const std::string& name) {
    const auto* mesh =
        dynamic_cast<const gearcore::GearMesh*>(self.elements()[self.element_index(name)].get());
    if (!mesh) throw std::invalid_argument("element '" + name + "' is not a gear mesh");
    return *mesh;
}

// RackMeshSpec and the types of its fields, keyword-settable: the physical description,
// validated by the core in Model::add_rack_mesh.
void bind_rack_mesh(py::module_& m) {
    using gearcore::PairProfile;
    py::class_<PairProfile>(m, "PairProfile")
        .def(py::init([](std::vector<double> knots, std::vector<Cubic> stiffness,
                         std::vector<Cubic> error) {
                 return PairProfile{std::move(knots), std::move(stiffness), std::move(error)};
             }),
             py::kw_only(), py::arg("knots") = std::vector<double>{},
             py::arg("stiffness") = std::vector<Cubic>{}, py::arg("error") = std::vector<Cubic>{})
        .def_readwrite("knots", &PairProfile::knots)
        .def_readwrite("stiffness", &PairProfile::stiffness)
        .def_readwrite("error", &PairProfile::error);

    const RackMeshSpec d;  // the core's defaults, in one place
    py::class_<RackMeshSpec>(m, "RackMeshSpec")
        .def(py::init([](double base_radius, double pitch_radius, int teeth, double pressure_angle,
                         double rack_pitch, double pitch_point_phase, double face_width,
                         PairProfile profile, double backlash, double damping,
                         const std::string& law, double phase_offset, long rack_tooth,
                         bool error_in_damping, bool geometric, double jump_threshold,
                         double jump_width, const std::vector<DeviationRow>& pitch_deviations,
                         const std::vector<StepRow>& centre_steps,
                         const std::vector<DriftRow>& centre_drifts, std::string rack,
                         std::string carrier, std::string normal,
                         std::vector<std::pair<std::string, double>> extra_terms, long max_teeth) {
                 RackMeshSpec s;
                 s.base_radius = base_radius;
                 s.pitch_radius = pitch_radius;
                 s.teeth = teeth;
                 s.pressure_angle = pressure_angle;
                 s.rack_pitch = rack_pitch;
                 s.pitch_point_phase = pitch_point_phase;
                 s.face_width = face_width;
                 s.profile = std::move(profile);
                 s.backlash = backlash;
                 s.damping = damping;
                 s.law = gearcore::bindings::parse_contact_law(law);
                 s.phase_offset = phase_offset;
                 s.rack_tooth = rack_tooth;
                 s.error_in_damping = error_in_damping;
                 s.geometric = geometric;
                 s.jump_threshold = jump_threshold;
                 s.jump_width = jump_width;
                 s.pitch_deviations = to_deviations(pitch_deviations);
                 s.centre_steps = to_steps(centre_steps);
                 s.centre_drifts = to_drifts(centre_drifts);
                 s.rack = std::move(rack);
                 s.carrier = std::move(carrier);
                 s.normal = std::move(normal);
                 s.extra_terms = std::move(extra_terms);
                 s.max_teeth = max_teeth;
                 return s;
             }),
             py::kw_only(), py::arg("base_radius") = d.base_radius,
             py::arg("pitch_radius") = d.pitch_radius, py::arg("teeth") = d.teeth,
             py::arg("pressure_angle") = d.pressure_angle, py::arg("rack_pitch") = d.rack_pitch,
             py::arg("pitch_point_phase") = d.pitch_point_phase,
             py::arg("face_width") = d.face_width, py::arg("profile") = d.profile,
             py::arg("backlash") = d.backlash, py::arg("damping") = d.damping,
             py::arg("law") = std::string(gearcore::bindings::contact_law_name(d.law)),
             py::arg("phase_offset") = d.phase_offset, py::arg("rack_tooth") = d.rack_tooth,
             py::arg("error_in_damping") = d.error_in_damping, py::arg("geometric") = d.geometric,
             py::arg("jump_threshold") = d.jump_threshold, py::arg("jump_width") = d.jump_width,
             py::arg("pitch_deviations") = deviation_rows(d),
             py::arg("centre_steps") = step_rows(d), py::arg("centre_drifts") = drift_rows(d),
             py::arg("rack") = d.rack, py::arg("carrier") = d.carrier, py::arg("normal") = d.normal,
             py::arg("extra_terms") = d.extra_terms, py::arg("max_teeth") = d.max_teeth)
        .def_readwrite("base_radius", &RackMeshSpec::base_radius)
        .def_readwrite("pitch_radius", &RackMeshSpec::pitch_radius)
        .def_readwrite("teeth", &RackMeshSpec::teeth)
        .def_readwrite("pressure_angle", &RackMeshSpec::pressure_angle)
        .def_readwrite("rack_pitch", &RackMeshSpec::rack_pitch)
        .def_readwrite("pitch_point_phase", &RackMeshSpec::pitch_point_phase)
        .def_readwrite("face_width", &RackMeshSpec::face_width)
        .def_readwrite("profile", &RackMeshSpec::profile)
        .def_readwrite("backlash", &RackMeshSpec::backlash)
        .def_readwrite("damping", &RackMeshSpec::damping)
        .def_property(
            "law",
            [](const RackMeshSpec& s) {
                return std::string(gearcore::bindings::contact_law_name(s.law));
            },
            [](RackMeshSpec& s, const std::string& law) {
                s.law = gearcore::bindings::parse_contact_law(law);
            })
        .def_readwrite("phase_offset", &RackMeshSpec::phase_offset)
        .def_readwrite("rack_tooth", &RackMeshSpec::rack_tooth)
        .def_readwrite("error_in_damping", &RackMeshSpec::error_in_damping)
        .def_readwrite("geometric", &RackMeshSpec::geometric)
        .def_readwrite("jump_threshold", &RackMeshSpec::jump_threshold)
        .def_readwrite("jump_width", &RackMeshSpec::jump_width)
        .def_property("pitch_deviations", &deviation_rows,
                      [](RackMeshSpec& s, const std::vector<DeviationRow>& v) {
                          s.pitch_deviations = to_deviations(v);
                      })
        .def_property(
            "centre_steps", &step_rows,
            [](RackMeshSpec& s, const std::vector<StepRow>& v) { s.centre_steps = to_steps(v); })
        .def_property(
            "centre_drifts", &drift_rows,
            [](RackMeshSpec& s, const std::vector<DriftRow>& v) { s.centre_drifts = to_drifts(v); })
        .def_readwrite("rack", &RackMeshSpec::rack)
        .def_readwrite("carrier", &RackMeshSpec::carrier)
        .def_readwrite("normal", &RackMeshSpec::normal)
        .def_readwrite("extra_terms", &RackMeshSpec::extra_terms)
        .def_readwrite("max_teeth", &RackMeshSpec::max_teeth);
}

std::vector<DefectRow> defect_rows(const gearcore::GearMeshSpec& s) {
    std::vector<DefectRow> out;
    for (const auto& d : s.defects)
        out.emplace_back(d.on_gear ? "gear" : "pinion", d.tooth, d.width, d.k_unit, d.depth,
                         d.start, d.end);
    return out;
}

// A gear (or rack) mesh's spec with named fields (elements/gear_mesh.hpp), the core's defaults in
// one place; its DOF terms (GearMeshSpec::lateral) are given by name to add_mesh.
void bind_gear_mesh_spec(py::module_& m) {
    using gearcore::GearMeshSpec;
    using gearcore::MeshOffset;
    py::class_<MeshOffset>(m, "MeshOffset")
        .def(py::init([](std::vector<double> knots, std::vector<Cubic> error,
                         std::vector<Cubic> backlash) {
                 return MeshOffset{std::move(knots), std::move(error), std::move(backlash)};
             }),
             py::kw_only(), py::arg("knots") = std::vector<double>{},
             py::arg("error") = std::vector<Cubic>{}, py::arg("backlash") = std::vector<Cubic>{})
        .def_readwrite("knots", &MeshOffset::knots)
        .def_readwrite("error", &MeshOffset::error)
        .def_readwrite("backlash", &MeshOffset::backlash);

    const GearMeshSpec d;
    py::class_<GearMeshSpec>(m, "GearMeshSpec")
        .def(py::init([](double base_radius_pinion, double base_radius_gear, int teeth_pinion,
                         int teeth_gear, gearcore::PairProfile profile, double backlash,
                         double damping, const std::string& law, double phase_offset,
                         std::vector<double> pinion_errors, std::vector<double> gear_errors,
                         const std::vector<DefectRow>& defects, double face_width,
                         bool error_in_damping, double jump_threshold, double jump_width, bool rack,
                         std::vector<double> rack_errors, long rack_first_tooth, MeshOffset offset,
                         bool geometric, double pressure_angle, double contact_start) {
                 GearMeshSpec s;
                 s.base_radius_pinion = base_radius_pinion;
                 s.base_radius_gear = base_radius_gear;
                 s.teeth_pinion = teeth_pinion;
                 s.teeth_gear = teeth_gear;
                 s.profile = std::move(profile);
                 s.backlash = backlash;
                 s.damping = damping;
                 s.law = gearcore::bindings::parse_contact_law(law);
                 s.phase_offset = phase_offset;
                 s.pinion_errors = std::move(pinion_errors);
                 s.gear_errors = std::move(gear_errors);
                 s.defects = to_defects(defects);
                 s.face_width = face_width;
                 s.error_in_damping = error_in_damping;
                 s.jump_threshold = jump_threshold;
                 s.jump_width = jump_width;
                 s.rack = rack;
                 s.rack_errors = std::move(rack_errors);
                 s.rack_first_tooth = rack_first_tooth;
                 s.offset = std::move(offset);
                 s.geometric = geometric;
                 s.pressure_angle = pressure_angle;
                 s.contact_start = contact_start;
                 return s;
             }),
             py::kw_only(), py::arg("base_radius_pinion") = d.base_radius_pinion,
             py::arg("base_radius_gear") = d.base_radius_gear,
             py::arg("teeth_pinion") = d.teeth_pinion, py::arg("teeth_gear") = d.teeth_gear,
             py::arg("profile") = d.profile, py::arg("backlash") = d.backlash,
             py::arg("damping") = d.damping,
             py::arg("law") = std::string(gearcore::bindings::contact_law_name(d.law)),
             py::arg("phase_offset") = d.phase_offset, py::arg("pinion_errors") = d.pinion_errors,
             py::arg("gear_errors") = d.gear_errors, py::arg("defects") = defect_rows(d),
             py::arg("face_width") = d.face_width, py::arg("error_in_damping") = d.error_in_damping,
             py::arg("jump_threshold") = d.jump_threshold, py::arg("jump_width") = d.jump_width,
             py::arg("rack") = d.rack, py::arg("rack_errors") = d.rack_errors,
             py::arg("rack_first_tooth") = d.rack_first_tooth, py::arg("offset") = d.offset,
             py::arg("geometric") = d.geometric, py::arg("pressure_angle") = d.pressure_angle,
             py::arg("contact_start") = d.contact_start)
        .def_readwrite("base_radius_pinion", &GearMeshSpec::base_radius_pinion)
        .def_readwrite("base_radius_gear", &GearMeshSpec::base_radius_gear)
        .def_readwrite("teeth_pinion", &GearMeshSpec::teeth_pinion)
        .def_readwrite("teeth_gear", &GearMeshSpec::teeth_gear)
        .def_readwrite("profile", &GearMeshSpec::profile)
        .def_readwrite("backlash", &GearMeshSpec::backlash)
        .def_readwrite("damping", &GearMeshSpec::damping)
        .def_property(
            "law",
            [](const GearMeshSpec& s) {
                return std::string(gearcore::bindings::contact_law_name(s.law));
            },
            [](GearMeshSpec& s, const std::string& law) {
                s.law = gearcore::bindings::parse_contact_law(law);
            })
        .def_readwrite("phase_offset", &GearMeshSpec::phase_offset)
        .def_readwrite("pinion_errors", &GearMeshSpec::pinion_errors)
        .def_readwrite("gear_errors", &GearMeshSpec::gear_errors)
        .def_property("defects", &defect_rows,
                      [](GearMeshSpec& s, const std::vector<DefectRow>& rows) {
                          s.defects = to_defects(rows);
                      })
        .def_readwrite("face_width", &GearMeshSpec::face_width)
        .def_readwrite("error_in_damping", &GearMeshSpec::error_in_damping)
        .def_readwrite("jump_threshold", &GearMeshSpec::jump_threshold)
        .def_readwrite("jump_width", &GearMeshSpec::jump_width)
        .def_readwrite("rack", &GearMeshSpec::rack)
        .def_readwrite("rack_errors", &GearMeshSpec::rack_errors)
        .def_readwrite("rack_first_tooth", &GearMeshSpec::rack_first_tooth)
        .def_readwrite("offset", &GearMeshSpec::offset)
        .def_readwrite("geometric", &GearMeshSpec::geometric)
        .def_readwrite("pressure_angle", &GearMeshSpec::pressure_angle)
        .def_readwrite("contact_start", &GearMeshSpec::contact_start);
}

}  // namespace

void bind_model(py::module_& m) {
    bind_rack_mesh(m);
    bind_gear_mesh_spec(m);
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
               double coulomb_speed, double arm_a, double arm_b, const std::string& friction_law) {
                self.add_drag(name, a, or_ground(b), viscous, coulomb, coulomb_speed, arm_a, arm_b,
                              gearcore::bindings::parse_friction_law(friction_law));
            },
            py::arg("name"), py::arg("a"), py::arg("b"), py::arg("viscous"), py::arg("coulomb"),
            py::arg("coulomb_speed"), py::arg("arm_a"), py::arg("arm_b"),
            py::arg("friction_law") = "tanh")
        .def(
            "add_clearance",
            [](Model& self, const std::string& name, const std::string& a,
               const std::optional<std::string>& b, double stiffness, double backlash,
               double damping, double arm_a, double arm_b, const std::string& law) {
                self.add_clearance(name, a, or_ground(b), stiffness, backlash, damping, arm_a,
                                   arm_b, gearcore::bindings::parse_contact_law(law));
            },
            py::arg("name"), py::arg("a"), py::arg("b"), py::arg("stiffness"), py::arg("backlash"),
            py::arg("damping"), py::arg("arm_a"), py::arg("arm_b"), py::arg("law"))
        .def(
            "add_clutch_damper",
            [](Model& self, const std::string& name, const std::string& a,
               const std::optional<std::string>& b, const std::vector<std::array<double, 4>>& drive,
               const std::vector<std::array<double, 4>>& coast, double end_stop_stiffness,
               double friction_speed, double arm_a, double arm_b, const std::string& friction_law) {
                self.add_clutch_damper(name, a, or_ground(b), to_stages(drive), to_stages(coast),
                                       end_stop_stiffness, friction_speed, arm_a, arm_b,
                                       gearcore::bindings::parse_friction_law(friction_law));
            },
            py::arg("name"), py::arg("a"), py::arg("b"), py::arg("drive"), py::arg("coast"),
            py::arg("end_stop_stiffness"), py::arg("friction_speed"), py::arg("arm_a"),
            py::arg("arm_b"), py::arg("friction_law") = "tanh")
        .def("add_gear_mesh", &Model::add_gear_mesh, py::arg("name"), py::arg("pinion"),
             py::arg("gear"), py::arg("spec"), py::arg("lateral_pinion") = std::string(),
             py::arg("lateral_gear") = std::string())
        .def(
            // A gear or rack mesh with terms of any coefficient (a rack's and its
            // carrier's translations, a floating shaft's slider DOFs): the GearMesh built
            // here and added as a generic element (the core checks the DOF indices).
            "add_mesh",
            [](Model& self, const std::string& name, const std::string& pinion,
               const std::string& gear, gearcore::GearMeshSpec spec,
               const std::vector<std::pair<std::string, double>>& terms) {
                for (const auto& [dof, coef] : terms)
                    spec.lateral.push_back({self.dof_index(dof), coef});
                const int ip = self.dof_index(pinion);
                const int ig = spec.rack ? -1 : self.dof_index(gear);
                self.add_element(
                    std::make_unique<gearcore::GearMesh>(name, ip, ig, std::move(spec)));
            },
            py::arg("name"), py::arg("pinion"), py::arg("gear"), py::arg("spec"), py::arg("terms"))
        .def("add_rack_mesh", &Model::add_rack_mesh, py::arg("name"), py::arg("gear"),
             py::arg("spec"))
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
            "gear_mesh_pair_clearance",
            [](const Model& self, const std::string& name, long pair,
               const std::vector<double>& s) {
                const gearcore::GearMesh& g = gear_mesh(self, name);
                std::vector<std::array<double, 3>> out;
                out.reserve(s.size());
                for (double x : s) {
                    std::array<double, 3> v{};
                    g.pair_clearance(pair, x, &v[0], &v[1], &v[2]);
                    out.push_back(v);
                }
                return out;
            },
            py::arg("name"), py::arg("pair"), py::arg("s"))
        .def(
            // The offset's knots and cubics as the mesh holds them (its spec): a rack mesh's
            // centre-distance pieces, compared bit for bit by tests/gears/test_rack_mesh_core.py.
            "gear_mesh_offset_cubics",
            [](const Model& self, const std::string& name) {
                const gearcore::MeshOffset& off = gear_mesh(self, name).spec().offset;
                return std::make_tuple(off.knots, off.error, off.backlash);
            },
            py::arg("name"))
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
