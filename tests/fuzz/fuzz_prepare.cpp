// fsmh fuzz target: prepare() with arbitrary parameter values, then step().
//
// Input: a list of edits applied to params_paper(), each 9 bytes: a field
// selector (modulo 42: 0..33 the real-valued fields in declaration order, 0..20
// the fuzzy models' and 21..33 those of cc_driver, rss and reg157; 34..41 the
// enum and flag fields: 34..39 as before, the risk rule at 39, then
// lat_completion_latched and lat_jerk_limited) and 8 bytes of an IEEE double (real
// fields; converted to real_t, so NaN, inf and huge values occur) or whose low
// byte is stored raw (enum/flag fields, so values outside the enums occur). Up
// to 16 edits; then the remaining bytes, if at least sizeof(Perception), are one
// perception stepped 8 times by each of the six controllers. prepare() must
// answer ok exactly when validate() does, and every step() answer must satisfy
// fuzz_check.hpp (an invalid Setup: the fail-safe with kParams).
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fsmh/controllers.hpp"
#include "fsmh/params.hpp"
#include "fuzz_check.hpp"

namespace {

using fsmh::Params;
using fsmh::real_t;

real_t Params::* const kReal[] = {
    &Params::dt_s, &Params::tau_s, &Params::tau_check_lane_s, &Params::d_margin_m, &Params::pfs_gap_margin_m,
    &Params::b_comf_mps2, &Params::b_max_mps2, &Params::b_lead_max_mps2, &Params::fsm_demand_b_max_mps2,
    &Params::decel_rise_limit_mps3, &Params::decel_cap_mps2, &Params::a_y_comf_mps2, &Params::a_y_evasive_mps2,
    &Params::lat_jerk_mps3, &Params::lane_width_m, &Params::lat_clearance_m, &Params::lat_stop_speed_mps,
    &Params::ego_length_m, &Params::ego_width_m, &Params::gate_time_margin_s, &Params::failsafe_decel_mps2,
    // the regulation's other reference models
    &Params::cc_reaction_time_s, &Params::cc_release_decel_mps2, &Params::cc_critical_ttc_s,
    &Params::rss_response_time_s, &Params::rss_accel_max_mps2, &Params::rss_brake_min_mps2,
    &Params::rss_lead_brake_max_mps2, &Params::rss_lat_accel_max_mps2, &Params::rss_lat_margin_m,
    &Params::reg157_reaction_time_s, &Params::reg157_decel_mps2, &Params::reg157_lat_safe_dist_m,
    &Params::reg157_ttc_margin_s,
};
constexpr std::size_t kRealCount = sizeof(kReal) / sizeof(kReal[0]);
constexpr std::size_t kEnumCount = 8U;
static_assert(kRealCount == 34U, "tests/fuzz/make_seeds.py numbers the fields the same way");

void apply(Params& p, std::uint8_t field, const std::uint8_t* bytes) {
    const std::size_t f = field % (kRealCount + kEnumCount);
    if (f < kRealCount) {
        double v;
        std::memcpy(&v, bytes, sizeof v);
        p.*kReal[f] = static_cast<real_t>(v);
        return;
    }
    const std::uint8_t raw = bytes[0];
    switch (f - kRealCount) {
        case 0U: std::memcpy(&p.tau_counting, &raw, 1U); break;
        case 1U: std::memcpy(&p.lane_check_counting, &raw, 1U); break;
        case 2U: p.fsm_h_brake_rise_limited = raw; break;
        case 3U: p.lat_gate_relative = raw; break;
        case 4U: std::memcpy(&p.escape_side_if_centred, &raw, 1U); break;
        case 5U: std::memcpy(&p.risk_rule, &raw, 1U); break;
        case 6U: p.lat_completion_latched = raw; break;
        default: p.lat_jerk_limited = raw; break;
    }
}

bool ticks_ok(std::int32_t ticks) { return (ticks >= 0) && (ticks <= fsmh::kMaxDelayTicks); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1U) {
        return 0;
    }
    Params p = fsmh::params_paper();
    const std::size_t edits = data[0] % 17U;
    std::size_t off = 1U;
    for (std::size_t i = 0U; (i < edits) && (off + 9U <= size); ++i) {
        apply(p, data[off], data + off + 1U);
        off += 9U;
    }
    fsmh::Setup setup{};
    const fsmh::ValidationResult v = fsmh::prepare(p, setup);
    const fsmh::ValidationResult v2 = fsmh::validate(p);
    fsmh_fuzz::require(v.status == v2.status);
    fsmh_fuzz::require((v.status == fsmh::Status::ok) == (setup.valid == 1U));
    fsmh_fuzz::require(v.field != nullptr);
    if (v.status == fsmh::Status::ok) {
        fsmh_fuzz::require(ticks_ok(setup.tau_ticks) && ticks_ok(setup.lane_check_ticks));
        fsmh_fuzz::require(ticks_ok(setup.cc_delay_ticks) && ticks_ok(setup.rss_delay_ticks) &&
                           ticks_ok(setup.reg157_delay_ticks));
    }
    fsmh::Perception in{};
    if (off + sizeof in <= size) {
        std::memcpy(&in, data + off, sizeof in);
    }
    fsmh::AnyState st[fsmh::kModelCount];
    for (std::uint8_t m = 0U; m < fsmh::kModelCount; ++m) {
        fsmh::reset(st[m], static_cast<fsmh::Model>(m));
    }
    for (int t = 0; t < 8; ++t) {
        for (std::uint8_t m = 0U; m < fsmh::kModelCount; ++m) {
            const fsmh::Command c = fsmh::step(setup, in, st[m]);
            fsmh_fuzz::check_command(setup, c);
            fsmh_fuzz::check_model_command(setup, static_cast<fsmh::Model>(m), c);
            if (setup.valid == 0U) {
                fsmh_fuzz::require(c.faults == fsmh::fault::kParams);
            }
        }
    }
    return 0;
}
