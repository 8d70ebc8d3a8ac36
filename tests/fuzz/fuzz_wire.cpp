// fsmh fuzz target: step() behind the CAN wire, with arbitrary perception bytes.
//
// Input as fuzz_step.cpp (byte 0 the model, modulo the six models; byte 1
// parameters, bit 0 jrc, bit 1 dt = 0.01 s, bit 6 the immediate risk rule; then
// raw Perception ticks). Each tick's perception goes through the codec exactly as
// on a bus (fsmh_can::quantize: to messages, encode, decode, back), is
// stepped, and the command goes back through the codec. NaN is sent as 0 and
// out-of-range values saturate (mapping.hpp), so the received perception is
// always finite; the received command must be a valid command again.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fsmh/controllers.hpp"
#include "fsmh/params.hpp"
#include "fsmh_can/mapping.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 2U) {
        return 0;
    }
    fsmh::Params p = ((data[1] & 1U) != 0U) ? fsmh::params_jrc() : fsmh::params_paper();
    if ((data[1] & 2U) != 0U) {
        p.dt_s = static_cast<fsmh::real_t>(0.01);
    }
    p.risk_rule = ((data[1] & 64U) != 0U) ? fsmh::RiskRule::immediate : fsmh::RiskRule::cut_in;
    fsmh::Setup setup{};
    fsmh_fuzz::require(fsmh::prepare(p, setup).status == fsmh::Status::ok);
    fsmh::AnyState state{};
    const auto model = static_cast<fsmh::Model>(data[0] % fsmh::kModelCount);
    fsmh::reset(state, model);
    std::size_t off = 2U;
    for (std::uint32_t tick = 0U; (tick < 64U) && (off + sizeof(fsmh::Perception) <= size); ++tick) {
        fsmh::Perception raw;
        std::memcpy(&raw, data + off, sizeof raw);
        off += sizeof raw;
        fsmh_can::EncodeStatus st = fsmh_can::EncodeStatus::ok;
        const fsmh::Perception in = fsmh_can::quantize(raw, st);
        fsmh_fuzz::require(st != fsmh_can::EncodeStatus::bad_slot);
        const fsmh::real_t fields[] = {in.ego_speed_mps, in.ego_accel_mps2, in.ego_lat_pos_m, in.ego_lat_speed_mps,
                                       in.objects[0].rel_x_m, in.objects[0].rel_y_m, in.objects[0].speed_mps,
                                       in.objects[0].lat_speed_mps, in.objects[0].length_m, in.objects[0].width_m};
        for (const fsmh::real_t v : fields) {
            fsmh_fuzz::require(std::isfinite(static_cast<double>(v)));
        }
        // The wire carries 1-bit flags: what arrives is 0 or 1.
        fsmh_fuzz::require((in.objects[0].valid <= 1U) && (in.left_lane_free <= 1U) && (in.right_lane_free <= 1U));
        const fsmh::Command c = fsmh::step(setup, in, state);
        fsmh_fuzz::check_command(setup, c);
        fsmh_fuzz::check_model_command(setup, model, c);
        const fsmh::Command q = fsmh_can::quantize(c, tick);
        fsmh_fuzz::require(std::isfinite(static_cast<double>(q.ax_mps2)) && std::isfinite(static_cast<double>(q.ay_mps2)));
        fsmh_fuzz::require(static_cast<std::uint8_t>(q.phase) <= static_cast<std::uint8_t>(fsmh::Phase::fault));
        fsmh_fuzz::require(q.phase == c.phase);
    }
    return 0;
}
