// fsmh Python module — numpy layouts of Perception and Command, and N controllers stepped at once.
//
// The structured dtypes fsmh.perception_dtype and fsmh.command_dtype are lib's structs byte for
// byte (names, offsets and item sizes come from here, offsetof on the real types), so step_many
// reads the caller's perception array and writes the command array in place: no per-instance
// Python work, no copy, the GIL released while the loop runs.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bindings.hpp"

namespace fsmh_py {

namespace {

/// One field of a layout: name, numpy format ("<f8", "u1", ... or another layout's name) and
/// offset; count > 1 is a subarray of that many elements.
py::tuple field(const char* name, const std::string& format, std::size_t offset, std::size_t count = 1U) {
    return py::make_tuple(name, format, offset, count);
}

const std::string kReal = (sizeof(fsmh::real_t) == 8U) ? "<f8" : "<f4";

py::dict layout(std::size_t itemsize, const std::vector<py::tuple>& fields) {
    py::dict d;
    d["itemsize"] = itemsize;
    py::list l;
    for (const py::tuple& f : fields) {
        l.append(f);
    }
    d["fields"] = l;
    return d;
}

#define FSMH_F(type, member, format) field(#member, format, offsetof(type, member))

py::dict layouts() {
    using fsmh::Command;
    using fsmh::Explanation;
    using fsmh::Metric;
    using fsmh::Object;
    using fsmh::Perception;
    using fsmh::RuleCheck;
    py::dict d;
    d["object"] = layout(sizeof(Object), {FSMH_F(Object, rel_x_m, kReal), FSMH_F(Object, rel_y_m, kReal),
                                          FSMH_F(Object, speed_mps, kReal), FSMH_F(Object, lat_speed_mps, kReal),
                                          FSMH_F(Object, length_m, kReal), FSMH_F(Object, width_m, kReal),
                                          FSMH_F(Object, valid, "u1"),
                                          field("reserved", "u1", offsetof(Object, reserved), sizeof(Object::reserved))});
    d["perception"] = layout(
        sizeof(Perception),
        {FSMH_F(Perception, ego_speed_mps, kReal), FSMH_F(Perception, ego_accel_mps2, kReal),
         FSMH_F(Perception, ego_lat_pos_m, kReal), FSMH_F(Perception, ego_lat_speed_mps, kReal),
         field("objects", "object", offsetof(Perception, objects), fsmh::kMaxObjects),
         FSMH_F(Perception, left_lane_free, "u1"), FSMH_F(Perception, right_lane_free, "u1"),
         field("reserved", "u1", offsetof(Perception, reserved), sizeof(Perception::reserved))});
    d["metric"] = layout(sizeof(Metric), {FSMH_F(Metric, value, kReal), FSMH_F(Metric, dist_m, kReal),
                                          FSMH_F(Metric, safe_dist_m, kReal), FSMH_F(Metric, unsafe_dist_m, kReal),
                                          FSMH_F(Metric, branch, "u1"),
                                          field("reserved", "u1", offsetof(Metric, reserved), sizeof(Metric::reserved))});
    d["rule"] = layout(sizeof(RuleCheck), {FSMH_F(RuleCheck, value, kReal), FSMH_F(RuleCheck, threshold, kReal),
                                           FSMH_F(RuleCheck, quantity, "u1"), FSMH_F(RuleCheck, branch, "u1"),
                                           FSMH_F(RuleCheck, large_ttc, "u1"), FSMH_F(RuleCheck, reserved0, "u1"),
                                           FSMH_F(RuleCheck, reserved1, "<u4")});
    d["explanation"] = layout(
        sizeof(Explanation),
        {FSMH_F(Explanation, pfs, "metric"), FSMH_F(Explanation, cfs, "metric"), FSMH_F(Explanation, pfs_lc, "metric"),
         FSMH_F(Explanation, cfs_lc, "metric"), FSMH_F(Explanation, rule, "rule"),
         FSMH_F(Explanation, lat_remaining_m, kReal), FSMH_F(Explanation, lat_stop_comf_m, kReal),
         FSMH_F(Explanation, lat_stop_evasive_m, kReal), FSMH_F(Explanation, brake_demand_mps2, kReal),
         FSMH_F(Explanation, ticks_left, "<i4"), FSMH_F(Explanation, escape_sign, "i1"),
         FSMH_F(Explanation, escape_blocked, "u1"), FSMH_F(Explanation, overlap, "u1"),
         FSMH_F(Explanation, reacted, "u1"), FSMH_F(Explanation, pfs_object, "u1"),
         FSMH_F(Explanation, cfs_object, "u1"), FSMH_F(Explanation, lat_object, "u1"),
         FSMH_F(Explanation, rule_object, "u1"), FSMH_F(Explanation, blocking_object, "u1"),
         field("reserved", "u1", offsetof(Explanation, reserved), sizeof(Explanation::reserved))});
    d["command"] = layout(sizeof(Command),
                          {FSMH_F(Command, ax_mps2, kReal), FSMH_F(Command, ay_mps2, kReal),
                           FSMH_F(Command, why, "explanation"), FSMH_F(Command, faults, "<u2"),
                           FSMH_F(Command, phase, "u1"), FSMH_F(Command, reserved0, "u1"),
                           FSMH_F(Command, reserved1, "<u4")});
    return d;
}

#undef FSMH_F

py::object module_dtype(const char* name) { return py::module_::import("fsmh._core").attr(name); }

/// The caller's array as a pointer to n elements of T: 1-D, n long, of the module's dtype,
/// C-contiguous and aligned (the Python layer makes it so; a direct caller gets one clear error).
template <typename T>
T* elements(const py::array& a, std::size_t n, const char* dtype_name, const char* what, bool writable) {
    if (!a.dtype().attr("__eq__")(module_dtype(dtype_name)).template cast<bool>()) {
        throw py::type_error(std::string("step_many: ") + what + " must have dtype fsmh." +
                             (dtype_name + 1) /* without the leading underscore */);
    }
    if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != n) {
        throw py::value_error(std::string("step_many: ") + what + " must have shape (" + std::to_string(n) + ",)");
    }
    const auto flags = a.flags();
    if ((flags & py::array::c_style) == 0 ||
        (reinterpret_cast<std::uintptr_t>(a.data()) % alignof(T)) != 0U) {
        throw py::value_error(std::string("step_many: ") + what + " must be C-contiguous and aligned");
    }
    if (writable && !a.writeable()) {
        throw py::value_error(std::string("step_many: ") + what + " is read-only");
    }
    return static_cast<T*>(const_cast<void*>(a.data()));
}

/// N independent controllers of one model with one Setup: fsmh.ControllerArray.
struct ControllerArray {
    fsmh::Model model{};
    fsmh::Setup setup{};
    std::vector<fsmh::AnyState> states;
};

ControllerArray make_array(const std::string& model_name, std::int64_t n, const py::object& params) {
    if (n < 0) {
        throw py::value_error("ControllerArray: n must be >= 0, not " + std::to_string(n));
    }
    ControllerArray a;
    a.model = parse_model(model_name, "ControllerArray");
    const fsmh::Params p = params.is_none() ? fsmh::params_for_model(fsmh::params_paper(), a.model)
                                            : params.cast<fsmh::Params>();
    a.setup = prepare_or_raise(p, "ControllerArray");
    a.states.resize(static_cast<std::size_t>(n));
    for (fsmh::AnyState& s : a.states) {
        fsmh::reset(s, a.model);
    }
    return a;
}

}  // namespace

void bind_arrays(py::module_& m) {
    m.def("_layouts", &layouts, "Names, formats and offsets of lib's Perception and Command (for the dtypes).");

    py::class_<ControllerArray>(m, "_ControllerArray")
        .def(py::init(&make_array), py::arg("model"), py::arg("n"), py::arg("params") = py::none())
        .def_property_readonly("model", [](const ControllerArray& a) { return fsmh::model_name(a.model); })
        .def_property_readonly("setup", [](const ControllerArray& a) { return a.setup; })
        .def("__len__", [](const ControllerArray& a) { return a.states.size(); })
        .def("_reset_all", [](ControllerArray& a) {
            for (fsmh::AnyState& s : a.states) {
                fsmh::reset(s, a.model);
            }
        })
        .def("_reset_indices", [](ControllerArray& a, const py::array_t<std::int64_t, py::array::c_style>& idx) {
            // Every index checked before any instance is reset: nothing half done.
            const std::int64_t n = static_cast<std::int64_t>(a.states.size());
            const std::int64_t* p = idx.data();
            for (py::ssize_t k = 0; k < idx.size(); ++k) {
                if (p[k] < 0 || p[k] >= n) {
                    throw py::index_error("ControllerArray.reset: index " + std::to_string(p[k]) +
                                          " out of range for " + std::to_string(n) + " controllers");
                }
            }
            for (py::ssize_t k = 0; k < idx.size(); ++k) {
                fsmh::reset(a.states[static_cast<std::size_t>(p[k])], a.model);
            }
        })
        .def("_step_many", [](ControllerArray& a, const py::array& in, py::array& out) {
            const std::size_t n = a.states.size();
            const fsmh::Perception* perception =
                elements<fsmh::Perception>(in, n, "_perception_dtype", "the perception array", false);
            fsmh::Command* commands = elements<fsmh::Command>(out, n, "_command_dtype", "out", true);
            const py::gil_scoped_release release;
            for (std::size_t k = 0; k < n; ++k) {
                commands[k] = fsmh::step(a.setup, perception[k], a.states[k]);
            }
        });
}

}  // namespace fsmh_py
