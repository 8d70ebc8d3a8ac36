// fsmh fuzz target: prepare() with arbitrary parameter values, then step().
//
// Input: a list of edits applied to params_paper(), each 9 bytes: a field
// selector (modulo 26: 0..20 the real-valued fields, 21..25 the enum and flag fields) and
// 8 bytes of an IEEE double (real fields; converted to real_t, so NaN, inf and
// huge values occur) or whose low byte is stored raw (enum/flag fields, so
// values outside the enums occur). Up to 16 edits; then the remaining bytes,
// if at least sizeof(Perception), are one perception stepped 8 times by each
// controller. prepare() must answer ok exactly when validate() does, and every
// step() answer must satisfy fuzz_check.hpp (an invalid Setup: the fail-safe
// with kParams).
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
};
constexpr std::size_t kRealCount = sizeof(kReal) / sizeof(kReal[0]);

void apply(Params& p, std::uint8_t field, const std::uint8_t* bytes) {
    const std::size_t f = field % (kRealCount + 5U);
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
        default: std::memcpy(&p.escape_side_if_centred, &raw, 1U); break;
    }
}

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
        fsmh_fuzz::require((setup.tau_ticks >= 0) && (setup.tau_ticks <= fsmh::kMaxDelayTicks));
        fsmh_fuzz::require((setup.lane_check_ticks >= 0) && (setup.lane_check_ticks <= fsmh::kMaxDelayTicks));
    }
    fsmh::Perception in{};
    if (off + sizeof in <= size) {
        std::memcpy(&in, data + off, sizeof in);
    }
    fsmh::fsm::State a{};
    fsmh::fsm_lc::State b{};
    fsmh::fsm_h::State c{};
    fsmh::fsm::reset(a);
    fsmh::fsm_lc::reset(b);
    fsmh::fsm_h::reset(c);
    for (int t = 0; t < 8; ++t) {
        const fsmh::Command ca = fsmh::fsm::step(setup, in, a);
        const fsmh::Command cb = fsmh::fsm_lc::step(setup, in, b);
        const fsmh::Command cc = fsmh::fsm_h::step(setup, in, c);
        fsmh_fuzz::check_command(setup, ca);
        fsmh_fuzz::check_command(setup, cb);
        fsmh_fuzz::check_command(setup, cc);
        if (setup.valid == 0U) {
            fsmh_fuzz::require(ca.faults == fsmh::fault::kParams);
        }
    }
    return 0;
}
