// fsmh — the C ABI (c_api/include/fsmh_c.h) over lib/.
//
// A boundary adapter in the way port's ECU core is one: it converts between the ABI's
// fixed-layout C structs (double reals) and lib's types (real_t), and keeps a controller
// (Setup + AnyState) in the caller's memory. The rules are lib's (docs/design.md "Layers and
// dependencies"): no heap, no exceptions, no RTTI, no OS, no mutable statics; compiled with
// -fno-exceptions -fno-rtti -fno-threadsafe-statics and hidden visibility, only the ABI's
// functions exported. ctest -L capi proves it (nm and objdump on both libraries, a C program
// linked without the C++ runtime, the equivalence with the C++ API).
#include "fsmh_c.h"

#include <cstddef>
#include <cstdint>
#include <new>

#include "fsmh/controllers.hpp"

#ifndef FSMH_VERSION_MAJOR
#error "FSMH_VERSION_MAJOR/MINOR/PATCH/STRING come from the project version (c_api/CMakeLists.txt)"
#endif

/// The object behind an fsmh_controller* (opaque to C). Plain data: copyable byte for byte.
struct fsmh_controller {
    std::uint32_t magic;
    fsmh_model model;
    fsmh_params given;     ///< the parameters as given to init (fsmh_controller_params)
    fsmh::Setup setup;     ///< prepared once by init
    fsmh::AnyState state;
};

namespace {

/// "fsmh" + ABI version 1: marks an initialised block (a guard against stepping raw memory).
constexpr std::uint32_t kMagic = 0x68736D66U ^ static_cast<std::uint32_t>(FSMH_C_ABI_VERSION);

using fsmh::real_t;

constexpr real_t to_real(double v) noexcept { return static_cast<real_t>(v); }
constexpr double to_double(real_t v) noexcept { return static_cast<double>(v); }

// ---- layouts: the C structs must have exactly the documented sizes (the header asserts the
// offsets too); in the double build they coincide with lib's structs.
static_assert(sizeof(fsmh_perception) == 488U, "fsmh_perception layout");
static_assert(sizeof(fsmh_command) == 256U, "fsmh_command layout");
static_assert(sizeof(fsmh_params) == 296U, "fsmh_params layout");
static_assert(FSMH_MAX_OBJECTS == fsmh::kMaxObjects, "object list capacity");
static_assert(FSMH_NO_OBJECT == fsmh::kNoObject, "no-object index");
static_assert(FSMH_MODEL_COUNT == fsmh::kModelCount, "model count");
static_assert(FSMH_MODEL_REG157 == static_cast<int>(fsmh::Model::reg157), "model numbers");
static_assert(FSMH_PHASE_FAULT == static_cast<int>(fsmh::Phase::fault), "phase numbers");
static_assert(FSMH_BRANCH_COMPLETION == static_cast<int>(fsmh::Branch::completion), "branch numbers");
static_assert(FSMH_RULE_TTC_S == static_cast<int>(fsmh::RuleQuantity::ttc_s), "rule quantity numbers");
static_assert(FSMH_FAULT_FLAGS == fsmh::fault::kFlags && FSMH_FAULT_PARAMS == fsmh::fault::kParams,
              "fault bits");
static_assert(FSMH_COUNTING_JRC_FLOAT == static_cast<int>(fsmh::DelayCounting::jrc_float), "counting numbers");
static_assert(FSMH_RISK_IMMEDIATE == static_cast<int>(fsmh::RiskRule::immediate), "risk rule numbers");

// ---- parameters -------------------------------------------------------------------------

/// One real field of both parameter structs (the table keeps the two in step: a field missing
/// here fails `capi: every parameter field round-trips`).
struct RealField {
    double fsmh_params::*c;
    real_t fsmh::Params::*cpp;
};

constexpr RealField kRealFields[] = {
    {&fsmh_params::dt_s, &fsmh::Params::dt_s},
    {&fsmh_params::tau_s, &fsmh::Params::tau_s},
    {&fsmh_params::tau_check_lane_s, &fsmh::Params::tau_check_lane_s},
    {&fsmh_params::d_margin_m, &fsmh::Params::d_margin_m},
    {&fsmh_params::pfs_gap_margin_m, &fsmh::Params::pfs_gap_margin_m},
    {&fsmh_params::b_comf_mps2, &fsmh::Params::b_comf_mps2},
    {&fsmh_params::b_max_mps2, &fsmh::Params::b_max_mps2},
    {&fsmh_params::b_lead_max_mps2, &fsmh::Params::b_lead_max_mps2},
    {&fsmh_params::fsm_demand_b_max_mps2, &fsmh::Params::fsm_demand_b_max_mps2},
    {&fsmh_params::decel_rise_limit_mps3, &fsmh::Params::decel_rise_limit_mps3},
    {&fsmh_params::decel_cap_mps2, &fsmh::Params::decel_cap_mps2},
    {&fsmh_params::a_y_comf_mps2, &fsmh::Params::a_y_comf_mps2},
    {&fsmh_params::a_y_evasive_mps2, &fsmh::Params::a_y_evasive_mps2},
    {&fsmh_params::lat_jerk_mps3, &fsmh::Params::lat_jerk_mps3},
    {&fsmh_params::lane_width_m, &fsmh::Params::lane_width_m},
    {&fsmh_params::lat_clearance_m, &fsmh::Params::lat_clearance_m},
    {&fsmh_params::lat_stop_speed_mps, &fsmh::Params::lat_stop_speed_mps},
    {&fsmh_params::ego_length_m, &fsmh::Params::ego_length_m},
    {&fsmh_params::ego_width_m, &fsmh::Params::ego_width_m},
    {&fsmh_params::gate_time_margin_s, &fsmh::Params::gate_time_margin_s},
    {&fsmh_params::failsafe_decel_mps2, &fsmh::Params::failsafe_decel_mps2},
    {&fsmh_params::corridor_margin_lat_m, &fsmh::Params::corridor_margin_lat_m},
    {&fsmh_params::corridor_margin_lon_m, &fsmh::Params::corridor_margin_lon_m},
    {&fsmh_params::cc_reaction_time_s, &fsmh::Params::cc_reaction_time_s},
    {&fsmh_params::cc_release_decel_mps2, &fsmh::Params::cc_release_decel_mps2},
    {&fsmh_params::cc_critical_ttc_s, &fsmh::Params::cc_critical_ttc_s},
    {&fsmh_params::rss_response_time_s, &fsmh::Params::rss_response_time_s},
    {&fsmh_params::rss_accel_max_mps2, &fsmh::Params::rss_accel_max_mps2},
    {&fsmh_params::rss_brake_min_mps2, &fsmh::Params::rss_brake_min_mps2},
    {&fsmh_params::rss_lead_brake_max_mps2, &fsmh::Params::rss_lead_brake_max_mps2},
    {&fsmh_params::rss_lat_accel_max_mps2, &fsmh::Params::rss_lat_accel_max_mps2},
    {&fsmh_params::rss_lat_margin_m, &fsmh::Params::rss_lat_margin_m},
    {&fsmh_params::reg157_reaction_time_s, &fsmh::Params::reg157_reaction_time_s},
    {&fsmh_params::reg157_decel_mps2, &fsmh::Params::reg157_decel_mps2},
    {&fsmh_params::reg157_lat_safe_dist_m, &fsmh::Params::reg157_lat_safe_dist_m},
    {&fsmh_params::reg157_ttc_margin_s, &fsmh::Params::reg157_ttc_margin_s},
};
static_assert(sizeof(kRealFields) / sizeof(kRealFields[0]) == 36U, "fsmh_params has 36 real fields");

fsmh_params to_c(const fsmh::Params& p) noexcept {
    fsmh_params out{};
    for (const RealField& f : kRealFields) {
        out.*(f.c) = to_double(p.*(f.cpp));
    }
    out.tau_counting = static_cast<std::uint8_t>(p.tau_counting);
    out.lane_check_counting = static_cast<std::uint8_t>(p.lane_check_counting);
    out.fsm_h_brake_rise_limited = p.fsm_h_brake_rise_limited;
    out.lat_gate_relative = p.lat_gate_relative;
    out.lat_completion_latched = p.lat_completion_latched;
    out.escape_side_if_centred = p.escape_side_if_centred;
    out.risk_rule = static_cast<std::uint8_t>(p.risk_rule);
    out.lat_jerk_limited = p.lat_jerk_limited;
    return out;
}

/// The enumerated fields keep their raw value (validate() rejects one outside its enum).
fsmh::Params to_cpp(const fsmh_params& p) noexcept {
    fsmh::Params out{};
    for (const RealField& f : kRealFields) {
        out.*(f.cpp) = to_real(p.*(f.c));
    }
    out.tau_counting = static_cast<fsmh::DelayCounting>(p.tau_counting);
    out.lane_check_counting = static_cast<fsmh::DelayCounting>(p.lane_check_counting);
    out.fsm_h_brake_rise_limited = p.fsm_h_brake_rise_limited;
    out.lat_gate_relative = p.lat_gate_relative;
    out.lat_completion_latched = p.lat_completion_latched;
    out.escape_side_if_centred = p.escape_side_if_centred;
    out.risk_rule = static_cast<fsmh::RiskRule>(p.risk_rule);
    out.lat_jerk_limited = p.lat_jerk_limited;
    return out;
}

// ---- perception and command ----------------------------------------------------------------

fsmh::Perception to_cpp(const fsmh_perception& in) noexcept {
    fsmh::Perception p{};
    p.ego_speed_mps = to_real(in.ego_speed_mps);
    p.ego_accel_mps2 = to_real(in.ego_accel_mps2);
    p.ego_lat_pos_m = to_real(in.ego_lat_pos_m);
    p.ego_lat_speed_mps = to_real(in.ego_lat_speed_mps);
    for (std::size_t k = 0U; k < fsmh::kMaxObjects; ++k) {
        const fsmh_object& o = in.objects[k];
        fsmh::Object& d = p.objects[k];
        d.rel_x_m = to_real(o.rel_x_m);
        d.rel_y_m = to_real(o.rel_y_m);
        d.speed_mps = to_real(o.speed_mps);
        d.lat_speed_mps = to_real(o.lat_speed_mps);
        d.length_m = to_real(o.length_m);
        d.width_m = to_real(o.width_m);
        d.valid = o.valid;
    }
    p.left_lane_free = in.left_lane_free;
    p.right_lane_free = in.right_lane_free;
    return p;
}

fsmh_metric to_c(const fsmh::Metric& m) noexcept {
    fsmh_metric out{};
    out.value = to_double(m.value);
    out.dist_m = to_double(m.dist_m);
    out.safe_dist_m = to_double(m.safe_dist_m);
    out.unsafe_dist_m = to_double(m.unsafe_dist_m);
    out.branch = static_cast<std::uint8_t>(m.branch);
    return out;
}

fsmh_command to_c(const fsmh::Command& c) noexcept {
    fsmh_command out{};
    out.ax_mps2 = to_double(c.ax_mps2);
    out.ay_mps2 = to_double(c.ay_mps2);
    const fsmh::Explanation& w = c.why;
    out.why.pfs = to_c(w.pfs);
    out.why.cfs = to_c(w.cfs);
    out.why.pfs_lc = to_c(w.pfs_lc);
    out.why.cfs_lc = to_c(w.cfs_lc);
    out.why.rule.value = to_double(w.rule.value);
    out.why.rule.threshold = to_double(w.rule.threshold);
    out.why.rule.quantity = static_cast<std::uint8_t>(w.rule.quantity);
    out.why.rule.branch = static_cast<std::uint8_t>(w.rule.branch);
    out.why.rule.large_ttc = w.rule.large_ttc;
    out.why.lat_remaining_m = to_double(w.lat_remaining_m);
    out.why.lat_stop_comf_m = to_double(w.lat_stop_comf_m);
    out.why.lat_stop_evasive_m = to_double(w.lat_stop_evasive_m);
    out.why.brake_demand_mps2 = to_double(w.brake_demand_mps2);
    out.why.ticks_left = w.ticks_left;
    out.why.escape_sign = w.escape_sign;
    out.why.escape_blocked = w.escape_blocked;
    out.why.overlap = w.overlap;
    out.why.reacted = w.reacted;
    out.why.pfs_object = w.pfs_object;
    out.why.cfs_object = w.cfs_object;
    out.why.lat_object = w.lat_object;
    out.why.rule_object = w.rule_object;
    out.why.blocking_object = w.blocking_object;
    out.why.brake_committed = w.brake_committed;
    out.faults = c.faults;
    out.phase = static_cast<std::uint8_t>(c.phase);
    return out;
}

/// The library's own answer to an unusable Setup (fault::kParams, its fixed fail-safe
/// deceleration): what a step on a non-controller or without a perception commands.
fsmh_command params_failsafe() noexcept {
    const fsmh::Setup unprepared{};  // valid == 0
    fsmh::AnyState state{};
    fsmh::reset(state, fsmh::Model::fsm);
    const fsmh::Perception none{};
    return to_c(fsmh::step(unprepared, none, state));
}

bool is_controller(const fsmh_controller* c) noexcept {
    return (c != nullptr) && (c->magic == kMagic) && (c->model < FSMH_MODEL_COUNT) && (c->setup.valid == 1U);
}

}  // namespace

extern "C" {

FSMH_C_API std::uint32_t fsmh_abi_version(void) { return static_cast<std::uint32_t>(FSMH_C_ABI_VERSION); }

FSMH_C_API std::uint32_t fsmh_version(void) {
    return (static_cast<std::uint32_t>(FSMH_VERSION_MAJOR) << 16U) |
           (static_cast<std::uint32_t>(FSMH_VERSION_MINOR) << 8U) | static_cast<std::uint32_t>(FSMH_VERSION_PATCH);
}

FSMH_C_API const char* fsmh_version_string(void) { return FSMH_VERSION_STRING; }

FSMH_C_API std::uint32_t fsmh_scalar_bits(void) { return static_cast<std::uint32_t>(8U * sizeof(real_t)); }

FSMH_C_API const char* fsmh_status_text(fsmh_status status) {
    switch (status) {
        case FSMH_OK:
            return "ok";
        case FSMH_E_NULL:
            return "null pointer";
        case FSMH_E_SIZE:
            return "memory block too small (fsmh_controller_size)";
        case FSMH_E_ALIGN:
            return "memory block misaligned (fsmh_controller_align)";
        case FSMH_E_MODEL:
            return "unknown model";
        case FSMH_E_PARAMS:
            return "invalid parameters";
        case FSMH_E_HANDLE:
            return "not an initialised controller";
        default:
            break;
    }
    return "unknown status";
}

FSMH_C_API const char* fsmh_model_name(fsmh_model model) {
    return (model < FSMH_MODEL_COUNT) ? fsmh::model_name(static_cast<fsmh::Model>(model)) : "unknown";
}

FSMH_C_API fsmh_status fsmh_params_jrc(fsmh_params* out) {
    if (out == nullptr) {
        return FSMH_E_NULL;
    }
    *out = to_c(fsmh::params_jrc());
    return FSMH_OK;
}

FSMH_C_API fsmh_status fsmh_params_paper(fsmh_params* out) {
    if (out == nullptr) {
        return FSMH_E_NULL;
    }
    *out = to_c(fsmh::params_paper());
    return FSMH_OK;
}

FSMH_C_API fsmh_status fsmh_params_for_model(const fsmh_params* set, fsmh_model model, fsmh_params* out) {
    if ((set == nullptr) || (out == nullptr)) {
        return FSMH_E_NULL;
    }
    if (model >= FSMH_MODEL_COUNT) {
        return FSMH_E_MODEL;
    }
    // Only the delay counting changes; the other fields are carried over bit for bit.
    const fsmh::Params p = fsmh::params_for_model(to_cpp(*set), static_cast<fsmh::Model>(model));
    fsmh_params result = *set;
    result.tau_counting = static_cast<std::uint8_t>(p.tau_counting);
    result.lane_check_counting = static_cast<std::uint8_t>(p.lane_check_counting);
    *out = result;
    return FSMH_OK;
}

FSMH_C_API fsmh_status fsmh_params_check(const fsmh_params* params, const char** bad_field) {
    if (params == nullptr) {
        return FSMH_E_NULL;
    }
    const fsmh::ValidationResult v = fsmh::validate(to_cpp(*params));
    if (bad_field != nullptr) {
        *bad_field = v.field;
    }
    return (v.status == fsmh::Status::ok) ? FSMH_OK : FSMH_E_PARAMS;
}

FSMH_C_API std::size_t fsmh_controller_size(void) { return sizeof(fsmh_controller); }

FSMH_C_API std::size_t fsmh_controller_align(void) { return alignof(fsmh_controller); }

FSMH_C_API fsmh_status fsmh_controller_init(void* memory, std::size_t memory_size, fsmh_model model,
                                            const fsmh_params* params, fsmh_controller** out,
                                            const char** bad_field) {
    if (out != nullptr) {
        *out = nullptr;
    }
    if (bad_field != nullptr) {
        *bad_field = "";
    }
    if ((memory == nullptr) || (params == nullptr) || (out == nullptr)) {
        return FSMH_E_NULL;
    }
    if (memory_size < sizeof(fsmh_controller)) {
        return FSMH_E_SIZE;
    }
    // The only pointer-to-integer conversion of the ABI: the caller's block must be aligned.
    if ((reinterpret_cast<std::uintptr_t>(memory) % alignof(fsmh_controller)) != 0U) {
        return FSMH_E_ALIGN;
    }
    // Placement construction into the caller's block: the object's lifetime begins here,
    // nothing is allocated (<new>'s placement form is inline and allocation-free).
    fsmh_controller* const c = ::new (memory) fsmh_controller{};
    c->magic = 0U;
    if (model >= FSMH_MODEL_COUNT) {
        return FSMH_E_MODEL;
    }
    const fsmh::ValidationResult v = fsmh::prepare(to_cpp(*params), c->setup);
    if (v.status != fsmh::Status::ok) {
        if (bad_field != nullptr) {
            *bad_field = v.field;
        }
        return FSMH_E_PARAMS;
    }
    c->model = model;
    c->given = *params;
    fsmh::reset(c->state, static_cast<fsmh::Model>(model));
    c->magic = kMagic;
    *out = c;
    return FSMH_OK;
}

FSMH_C_API fsmh_status fsmh_controller_reset(fsmh_controller* controller) {
    if (controller == nullptr) {
        return FSMH_E_NULL;
    }
    if (!is_controller(controller)) {
        return FSMH_E_HANDLE;
    }
    fsmh::reset(controller->state, static_cast<fsmh::Model>(controller->model));
    return FSMH_OK;
}

FSMH_C_API fsmh_status fsmh_controller_step(fsmh_controller* controller, const fsmh_perception* in,
                                            fsmh_command* out) {
    if (out == nullptr) {
        return FSMH_E_NULL;
    }
    if (controller == nullptr) {
        *out = params_failsafe();
        return FSMH_E_NULL;
    }
    if (!is_controller(controller)) {
        *out = params_failsafe();
        return FSMH_E_HANDLE;
    }
    if (in == nullptr) {
        *out = params_failsafe();
        return FSMH_E_NULL;
    }
    *out = to_c(fsmh::step(controller->setup, to_cpp(*in), controller->state));
    return FSMH_OK;
}

FSMH_C_API fsmh_status fsmh_controller_model(const fsmh_controller* controller, fsmh_model* out) {
    if ((controller == nullptr) || (out == nullptr)) {
        return FSMH_E_NULL;
    }
    if (!is_controller(controller)) {
        return FSMH_E_HANDLE;
    }
    *out = controller->model;
    return FSMH_OK;
}

FSMH_C_API fsmh_status fsmh_controller_params(const fsmh_controller* controller, fsmh_params* out) {
    if ((controller == nullptr) || (out == nullptr)) {
        return FSMH_E_NULL;
    }
    if (!is_controller(controller)) {
        return FSMH_E_HANDLE;
    }
    *out = controller->given;
    return FSMH_OK;
}

}  // extern "C"
