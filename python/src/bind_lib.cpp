// fsmh Python module — the step API: Params, prepare, Perception, Command, Controller.
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "bindings.hpp"

namespace fsmh_py {

namespace {

const char* status_text(fsmh::Status s) {
    switch (s) {
        case fsmh::Status::ok:
            return "ok";
        case fsmh::Status::out_of_range:
            return "is not finite or is outside its valid range (the table in lib/include/fsmh/params.hpp)";
        case fsmh::Status::inconsistent:
            return "breaks a cross-field rule (b_comf < b_max, b_comf < fsm_demand_b_max, a_y_comf < a_y_evasive)";
        case fsmh::Status::too_many_ticks:
            return "converts to more than 100000 ticks at this dt";
    }
    return "is invalid";
}

/// Python's repr of a Python float (shortest round-trip text).
std::string num(double v) { return py::repr(py::float_(v)).cast<std::string>(); }

/// Every Params field, for keyword construction, to_dict() and repr (declaration order).
const std::vector<const char*>& param_field_names() {
    static const std::vector<const char*> kNames = {
        "dt_s", "tau_s", "tau_check_lane_s", "tau_counting", "lane_check_counting", "d_margin_m", "pfs_gap_margin_m",
        "b_comf_mps2", "b_max_mps2", "b_lead_max_mps2", "fsm_demand_b_max_mps2", "decel_rise_limit_mps3",
        "decel_cap_mps2", "fsm_h_brake_rise_limited", "a_y_comf_mps2", "a_y_evasive_mps2", "lat_jerk_mps3",
        "lane_width_m", "lat_clearance_m", "lat_stop_speed_mps", "ego_length_m", "ego_width_m", "gate_time_margin_s",
        "lat_gate_relative", "lat_completion_latched", "lat_jerk_limited", "failsafe_decel_mps2", "corridor_margin_lat_m",
        "corridor_margin_lon_m", "escape_side_if_centred", "risk_rule", "cc_reaction_time_s",
        "cc_release_decel_mps2", "cc_critical_ttc_s", "rss_response_time_s", "rss_accel_max_mps2",
        "rss_brake_min_mps2", "rss_lead_brake_max_mps2", "rss_lat_accel_max_mps2", "rss_lat_margin_m",
        "reg157_reaction_time_s", "reg157_decel_mps2", "reg157_lat_safe_dist_m", "reg157_ttc_margin_s"};
    return kNames;
}

/// Set fields from keywords; a name that is not a field is a TypeError (as for any Python callable).
void set_from_kwargs(py::object& target, const py::kwargs& kwargs, const char* who,
                     const std::vector<const char*>& fields) {
    for (const auto& kv : kwargs) {
        const std::string key = py::str(kv.first);
        bool known = false;
        for (const char* f : fields) {
            known = known || (key == f);
        }
        if (!known) {
            throw py::type_error(std::string(who) + "() got an unexpected keyword argument '" + key + "'");
        }
        target.attr(key.c_str()) = kv.second;
    }
}

const std::vector<const char*> kObjectFields = {"rel_x_m", "rel_y_m", "speed_mps", "lat_speed_mps",
                                                "length_m", "width_m", "valid"};
const std::vector<const char*> kPerceptionFields = {"ego_speed_mps", "ego_accel_mps2", "ego_lat_pos_m",
                                                    "ego_lat_speed_mps", "objects", "left_lane_free",
                                                    "right_lane_free"};

/// One controller instance of any model (AnyState): the Python `fsmh.Controller`.
struct PyController {
    fsmh::Model model{};
    fsmh::Setup setup{};
    fsmh::AnyState state{};
};

PyController make_controller(const std::string& model_name, const py::object& params) {
    PyController c;
    c.model = parse_model(model_name, "Controller");
    fsmh::Params p = params.is_none() ? fsmh::params_for_model(fsmh::params_paper(), c.model)
                                      : params.cast<fsmh::Params>();
    c.setup = prepare_or_raise(p, "Controller");
    fsmh::reset(c.state, c.model);
    return c;
}

}  // namespace

fsmh::Model parse_model(const std::string& name, const char* who) {
    std::string names;
    for (std::uint8_t k = 0; k < fsmh::kModelCount; ++k) {
        const auto m = static_cast<fsmh::Model>(k);
        if (name == fsmh::model_name(m)) {
            return m;
        }
        names += std::string(k == 0 ? "" : ", ") + fsmh::model_name(m);
    }
    throw py::value_error(std::string(who) + ": unknown model '" + name + "' (one of " + names + ")");
}

fsmh::Params params_by_name(const std::string& name, const char* who) {
    if (name == "paper") {
        return fsmh::params_paper();
    }
    if (name == "jrc") {
        return fsmh::params_jrc();
    }
    throw py::value_error(std::string(who) + ": unknown parameter set '" + name + "' (paper or jrc)");
}

fsmh::Setup prepare_or_raise(const fsmh::Params& params, const char* who) {
    fsmh::Setup setup{};
    const fsmh::ValidationResult v = fsmh::prepare(params, setup);
    if (v.status != fsmh::Status::ok) {
        throw py::value_error(std::string(who) + ": parameter " + v.field + " " + status_text(v.status));
    }
    return setup;
}

void bind_lib(py::module_& m) {
    py::enum_<fsmh::Phase>(m, "Phase", "Command.phase (lib/include/fsmh/types.hpp)")
        .value("nominal", fsmh::Phase::nominal)
        .value("perceiving", fsmh::Phase::perceiving)
        .value("braking", fsmh::Phase::braking)
        .value("lane_check", fsmh::Phase::lane_check)
        .value("evasive", fsmh::Phase::evasive)
        .value("fault", fsmh::Phase::fault);
    py::enum_<fsmh::Branch>(m, "Branch", "How a metric's value was decided (Metric.branch, RuleCheck.branch)")
        .value("not_evaluated", fsmh::Branch::not_evaluated)
        .value("no_target", fsmh::Branch::no_target)
        .value("gate_ahead", fsmh::Branch::gate_ahead)
        .value("gate_lateral", fsmh::Branch::gate_lateral)
        .value("not_closing", fsmh::Branch::not_closing)
        .value("safe", fsmh::Branch::safe)
        .value("ramp", fsmh::Branch::ramp)
        .value("unsafe", fsmh::Branch::unsafe)
        .value("crisp", fsmh::Branch::crisp)
        .value("completion", fsmh::Branch::completion);
    py::enum_<fsmh::RuleQuantity>(m, "RuleQuantity", "What a regulation model's check compared")
        .value("none", fsmh::RuleQuantity::none)
        .value("gap_m", fsmh::RuleQuantity::gap_m)
        .value("lat_gap_m", fsmh::RuleQuantity::lat_gap_m)
        .value("ttc_s", fsmh::RuleQuantity::ttc_s);
    py::enum_<fsmh::DelayCounting>(m, "DelayCounting", "How a delay in seconds becomes whole ticks")
        .value("exact", fsmh::DelayCounting::exact)
        .value("jrc_float", fsmh::DelayCounting::jrc_float);
    py::enum_<fsmh::RiskRule>(m, "RiskRule", "When the CC driver and Reg157 perceive a risk")
        .value("cut_in", fsmh::RiskRule::cut_in)
        .value("immediate", fsmh::RiskRule::immediate);

    // ---- Params: every field, read/write; validation happens in prepare().
    py::class_<fsmh::Params> params(m, "Params",
                                    "Every model parameter (lib/include/fsmh/params.hpp: defaults, units, valid "
                                    "ranges). Params() holds the table's defaults; fsmh.params('jrc'|'paper') the "
                                    "named sets. Keywords set fields: Params(b_comf_mps2=3.5).");
    params.def(py::init([](const py::kwargs& kwargs) {
        py::object o = py::cast(fsmh::Params{});
        set_from_kwargs(o, kwargs, "Params", param_field_names());
        return o.cast<fsmh::Params>();
    }));
#define FSMH_PY_FIELD(name) params.def_readwrite(#name, &fsmh::Params::name)
    FSMH_PY_FIELD(dt_s);
    FSMH_PY_FIELD(tau_s);
    FSMH_PY_FIELD(tau_check_lane_s);
    FSMH_PY_FIELD(tau_counting);
    FSMH_PY_FIELD(lane_check_counting);
    FSMH_PY_FIELD(d_margin_m);
    FSMH_PY_FIELD(pfs_gap_margin_m);
    FSMH_PY_FIELD(b_comf_mps2);
    FSMH_PY_FIELD(b_max_mps2);
    FSMH_PY_FIELD(b_lead_max_mps2);
    FSMH_PY_FIELD(fsm_demand_b_max_mps2);
    FSMH_PY_FIELD(decel_rise_limit_mps3);
    FSMH_PY_FIELD(decel_cap_mps2);
    FSMH_PY_FIELD(fsm_h_brake_rise_limited);
    FSMH_PY_FIELD(a_y_comf_mps2);
    FSMH_PY_FIELD(a_y_evasive_mps2);
    FSMH_PY_FIELD(lat_jerk_mps3);
    FSMH_PY_FIELD(lane_width_m);
    FSMH_PY_FIELD(lat_clearance_m);
    FSMH_PY_FIELD(lat_stop_speed_mps);
    FSMH_PY_FIELD(ego_length_m);
    FSMH_PY_FIELD(ego_width_m);
    FSMH_PY_FIELD(gate_time_margin_s);
    FSMH_PY_FIELD(lat_gate_relative);
    FSMH_PY_FIELD(lat_completion_latched);
    FSMH_PY_FIELD(lat_jerk_limited);
    FSMH_PY_FIELD(failsafe_decel_mps2);
    FSMH_PY_FIELD(corridor_margin_lat_m);
    FSMH_PY_FIELD(corridor_margin_lon_m);
    FSMH_PY_FIELD(escape_side_if_centred);
    FSMH_PY_FIELD(risk_rule);
    FSMH_PY_FIELD(cc_reaction_time_s);
    FSMH_PY_FIELD(cc_release_decel_mps2);
    FSMH_PY_FIELD(cc_critical_ttc_s);
    FSMH_PY_FIELD(rss_response_time_s);
    FSMH_PY_FIELD(rss_accel_max_mps2);
    FSMH_PY_FIELD(rss_brake_min_mps2);
    FSMH_PY_FIELD(rss_lead_brake_max_mps2);
    FSMH_PY_FIELD(rss_lat_accel_max_mps2);
    FSMH_PY_FIELD(rss_lat_margin_m);
    FSMH_PY_FIELD(reg157_reaction_time_s);
    FSMH_PY_FIELD(reg157_decel_mps2);
    FSMH_PY_FIELD(reg157_lat_safe_dist_m);
    FSMH_PY_FIELD(reg157_ttc_margin_s);
#undef FSMH_PY_FIELD
    params.def_property_readonly_static("fields", [](const py::object&) {
        py::tuple t(param_field_names().size());
        for (std::size_t k = 0; k < param_field_names().size(); ++k) {
            t[k] = py::str(param_field_names()[k]);
        }
        return t;
    }, "The field names, in declaration order.");
    params.def("to_dict", [](const py::object& self) {
        py::dict d;
        for (const char* name : param_field_names()) {
            d[name] = self.attr(name);
        }
        return d;
    }, "The fields as a dict (name -> value).");
    params.def("copy", [](const fsmh::Params& self) { return self; });
    params.def("__copy__", [](const fsmh::Params& self) { return self; });
    params.def("__deepcopy__", [](const fsmh::Params& self, const py::object&) { return self; });
    params.def("__eq__", [](const py::object& self, const py::object& other) {
        if (!py::isinstance<fsmh::Params>(other)) {
            return false;
        }
        return self.attr("to_dict")().equal(other.attr("to_dict")());
    });
    params.def("__repr__", [](const py::object& self) {
        std::string out = "fsmh.Params(";
        bool first = true;
        for (const char* name : param_field_names()) {
            out += (first ? "" : ", ") + std::string(name) + "=" + py::repr(self.attr(name)).cast<std::string>();
            first = false;
        }
        return out + ")";
    });

    py::class_<fsmh::Setup>(m, "Setup", "Parameters after validation, with the derived constants (fsmh.prepare).")
        .def_readonly("params", &fsmh::Setup::params)
        .def_readonly("tau_ticks", &fsmh::Setup::tau_ticks)
        .def_readonly("lane_check_ticks", &fsmh::Setup::lane_check_ticks)
        .def_readonly("decel_rise_per_tick_mps2", &fsmh::Setup::decel_rise_per_tick_mps2)
        .def_readonly("t_lc_comf_s", &fsmh::Setup::t_lc_comf_s)
        .def_readonly("t_lc_evasive_s", &fsmh::Setup::t_lc_evasive_s)
        .def_readonly("cc_delay_ticks", &fsmh::Setup::cc_delay_ticks)
        .def_readonly("rss_delay_ticks", &fsmh::Setup::rss_delay_ticks)
        .def_readonly("reg157_delay_ticks", &fsmh::Setup::reg157_delay_ticks);

    m.def("prepare", [](const fsmh::Params& p) { return prepare_or_raise(p, "prepare"); }, py::arg("params"),
          "Validate and derive (delays to ticks, ...). ValueError naming the first bad field.");
    m.def("params_for_model", [](const fsmh::Params& p, const std::string& model) {
        return fsmh::params_for_model(p, parse_model(model, "params_for_model"));
    }, py::arg("params"), py::arg("model"),
          "The parameters a model runs with from a set: FSM-LC and FSM-H count their delays exactly, the "
          "other models keep the set's counting (what fsmh-sim does).");
    m.def("_params_by_name", [](const std::string& name) { return params_by_name(name, "params"); });

    // ---- Perception and its objects.
    py::class_<fsmh::Object>(m, "Object",
                             "One object around the ego, relative to the ego's centre. Object(**fields): valid "
                             "defaults to 1, length_m to 4.3 and width_m to 1.9 (the reference scenarios' vehicle), "
                             "the rest to 0.")
        .def(py::init([](const py::kwargs& kwargs) {
            fsmh::Object o{};
            o.valid = 1U;
            o.length_m = fsmh::R(4.3);
            o.width_m = fsmh::R(1.9);
            py::object obj = py::cast(o);
            set_from_kwargs(obj, kwargs, "Object", kObjectFields);
            return obj.cast<fsmh::Object>();
        }))
        .def_readwrite("rel_x_m", &fsmh::Object::rel_x_m)
        .def_readwrite("rel_y_m", &fsmh::Object::rel_y_m)
        .def_readwrite("speed_mps", &fsmh::Object::speed_mps)
        .def_readwrite("lat_speed_mps", &fsmh::Object::lat_speed_mps)
        .def_readwrite("length_m", &fsmh::Object::length_m)
        .def_readwrite("width_m", &fsmh::Object::width_m)
        .def_readwrite("valid", &fsmh::Object::valid)
        .def("__repr__", [](const fsmh::Object& o) {
            return "fsmh.Object(rel_x_m=" + num(o.rel_x_m) + ", rel_y_m=" + num(o.rel_y_m) + ", speed_mps=" +
                   num(o.speed_mps) + ", lat_speed_mps=" + num(o.lat_speed_mps) + ", length_m=" + num(o.length_m) +
                   ", width_m=" + num(o.width_m) + ", valid=" + std::to_string(o.valid) + ")";
        });

    py::class_<fsmh::Perception>(m, "Perception",
                                 "What a controller reads each tick (lib/include/fsmh/types.hpp has every field's "
                                 "valid range). Perception(**fields, objects=[Object, ...]): both lanes free (1) "
                                 "unless given, up to 8 objects in slots 0.., the other slots empty.")
        .def(py::init([](const py::kwargs& kwargs) {
            fsmh::Perception p{};
            p.left_lane_free = 1U;
            p.right_lane_free = 1U;
            py::object obj = py::cast(p);
            set_from_kwargs(obj, kwargs, "Perception", kPerceptionFields);
            return obj.cast<fsmh::Perception>();
        }))
        .def_readwrite("ego_speed_mps", &fsmh::Perception::ego_speed_mps)
        .def_readwrite("ego_accel_mps2", &fsmh::Perception::ego_accel_mps2)
        .def_readwrite("ego_lat_pos_m", &fsmh::Perception::ego_lat_pos_m)
        .def_readwrite("ego_lat_speed_mps", &fsmh::Perception::ego_lat_speed_mps)
        .def_readwrite("left_lane_free", &fsmh::Perception::left_lane_free)
        .def_readwrite("right_lane_free", &fsmh::Perception::right_lane_free)
        .def_property(
            "objects",
            [](py::object self) {
                // Views into this perception: p.objects[0].rel_x_m = 12.0 changes p.
                auto& p = self.cast<fsmh::Perception&>();
                py::tuple t(fsmh::kMaxObjects);
                for (std::size_t k = 0; k < fsmh::kMaxObjects; ++k) {
                    t[k] = py::cast(&p.objects[k], py::return_value_policy::reference_internal, self);
                }
                return t;
            },
            [](fsmh::Perception& p, const std::vector<fsmh::Object>& objects) {
                if (objects.size() > fsmh::kMaxObjects) {
                    throw py::value_error("Perception.objects: at most 8 objects, not " +
                                          std::to_string(objects.size()));
                }
                for (std::size_t k = 0; k < fsmh::kMaxObjects; ++k) {
                    p.objects[k] = (k < objects.size()) ? objects[k] : fsmh::Object{};
                }
            },
            "The 8 object slots (views); assign a list of up to 8 Objects to replace them.");

    // ---- Command and its explanation (read-only results).
    py::class_<fsmh::Metric>(m, "Metric", "One metric with the distances it compared")
        .def_readonly("value", &fsmh::Metric::value)
        .def_readonly("dist_m", &fsmh::Metric::dist_m)
        .def_readonly("safe_dist_m", &fsmh::Metric::safe_dist_m)
        .def_readonly("unsafe_dist_m", &fsmh::Metric::unsafe_dist_m)
        .def_readonly("branch", &fsmh::Metric::branch)
        .def("__repr__", [](const fsmh::Metric& x) {
            return "fsmh.Metric(value=" + num(x.value) + ", dist_m=" + num(x.dist_m) + ", safe_dist_m=" +
                   num(x.safe_dist_m) + ", unsafe_dist_m=" + num(x.unsafe_dist_m) + ", branch=" +
                   py::str(py::cast(x.branch)).cast<std::string>() + ")";
        });
    py::class_<fsmh::RuleCheck>(m, "RuleCheck", "What a regulation model's check compared (cc-driver, rss, reg157)")
        .def_readonly("value", &fsmh::RuleCheck::value)
        .def_readonly("threshold", &fsmh::RuleCheck::threshold)
        .def_readonly("quantity", &fsmh::RuleCheck::quantity)
        .def_readonly("branch", &fsmh::RuleCheck::branch)
        .def_readonly("large_ttc", &fsmh::RuleCheck::large_ttc);
    py::class_<fsmh::Explanation>(m, "Explanation", "Why the command is what it is")
        .def_readonly("pfs", &fsmh::Explanation::pfs)
        .def_readonly("cfs", &fsmh::Explanation::cfs)
        .def_readonly("pfs_lc", &fsmh::Explanation::pfs_lc)
        .def_readonly("cfs_lc", &fsmh::Explanation::cfs_lc)
        .def_readonly("rule", &fsmh::Explanation::rule)
        .def_readonly("lat_remaining_m", &fsmh::Explanation::lat_remaining_m)
        .def_readonly("lat_stop_comf_m", &fsmh::Explanation::lat_stop_comf_m)
        .def_readonly("lat_stop_evasive_m", &fsmh::Explanation::lat_stop_evasive_m)
        .def_readonly("brake_demand_mps2", &fsmh::Explanation::brake_demand_mps2)
        .def_readonly("ticks_left", &fsmh::Explanation::ticks_left)
        .def_readonly("escape_sign", &fsmh::Explanation::escape_sign)
        .def_readonly("escape_blocked", &fsmh::Explanation::escape_blocked)
        .def_readonly("overlap", &fsmh::Explanation::overlap)
        .def_readonly("reacted", &fsmh::Explanation::reacted)
        .def_readonly("pfs_object", &fsmh::Explanation::pfs_object)
        .def_readonly("cfs_object", &fsmh::Explanation::cfs_object)
        .def_readonly("lat_object", &fsmh::Explanation::lat_object)
        .def_readonly("rule_object", &fsmh::Explanation::rule_object)
        .def_readonly("blocking_object", &fsmh::Explanation::blocking_object);
    py::class_<fsmh::Command>(m, "Command", "A controller's answer for one tick")
        .def_readonly("ax_mps2", &fsmh::Command::ax_mps2)
        .def_readonly("ay_mps2", &fsmh::Command::ay_mps2)
        .def_readonly("why", &fsmh::Command::why)
        .def_readonly("faults", &fsmh::Command::faults)
        .def_readonly("phase", &fsmh::Command::phase)
        .def("__repr__", [](const fsmh::Command& c) {
            return "fsmh.Command(ax_mps2=" + num(c.ax_mps2) + ", ay_mps2=" + num(c.ay_mps2) + ", phase=" +
                   py::str(py::cast(c.phase)).cast<std::string>() + ", faults=" + std::to_string(c.faults) + ")";
        });

    // ---- one controller instance of a model.
    py::class_<PyController>(m, "Controller",
                             "One controller of a model ('fsm', 'fsm-lc', 'fsm-h', 'cc-driver', 'rss', 'reg157'). "
                             "params: a Params (validated here, ValueError naming the bad field), used as given; "
                             "default: fsmh.params('paper', model=model).")
        .def(py::init(&make_controller), py::arg("model"), py::arg("params") = py::none())
        .def_property_readonly("model", [](const PyController& c) { return fsmh::model_name(c.model); })
        .def_property_readonly("setup", [](const PyController& c) { return c.setup; })
        .def("reset", [](PyController& c) { fsmh::reset(c.state, c.model); }, "Back to the initial state.")
        .def("step", [](PyController& c, const fsmh::Perception& in) { return fsmh::step(c.setup, in, c.state); },
             py::arg("perception"),
             "One tick: the Command for the perception. Total: a perception outside its valid range gives the "
             "documented fail-safe command (phase fault, a fault bit), never an exception.");

    m.attr("MODELS") = [] {
        py::tuple t(fsmh::kModelCount);
        for (std::uint8_t k = 0; k < fsmh::kModelCount; ++k) {
            t[k] = py::str(fsmh::model_name(static_cast<fsmh::Model>(k)));
        }
        return t;
    }();
    m.attr("MAX_OBJECTS") = fsmh::kMaxObjects;
    m.attr("NO_OBJECT") = fsmh::kNoObject;
    m.attr("FAULT_PARAMS") = fsmh::fault::kParams;
    m.attr("FAULT_EGO_NON_FINITE") = fsmh::fault::kEgoNonFinite;
    m.attr("FAULT_EGO_RANGE") = fsmh::fault::kEgoRange;
    m.attr("FAULT_TARGET_NON_FINITE") = fsmh::fault::kTargetNonFinite;
    m.attr("FAULT_TARGET_RANGE") = fsmh::fault::kTargetRange;
    m.attr("FAULT_FLAGS") = fsmh::fault::kFlags;
}

}  // namespace fsmh_py
