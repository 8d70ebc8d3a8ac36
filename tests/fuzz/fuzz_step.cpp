// fsmh fuzz target: step() of every controller with arbitrary perception bytes.
//
// Input: byte 0 selects the controller (0 fsm, 1 fsm_lc, 2 fsm_h; 3..255 the
// AnyState dispatcher with the raw model tag (byte0 - 3), so tags outside the
// enum are exercised); byte 1 selects the parameters (bit 0 jrc instead of
// paper, bit 1 dt = 0.01 s, bit 2 lat_gate_relative, bit 3
// fsm_h_brake_rise_limited, bit 4 escape right when centred, bit 5 leave the
// Setup unprepared, bit 6 the re-evaluated (not latched) lateral completion); then up to 64 ticks of sizeof(Perception) raw bytes each,
// copied into a Perception as they are: NaN, inf, negative zero, denormals,
// flag bytes other than 0/1 and non-zero reserved fields all occur.
// Every answer must satisfy fuzz_check.hpp, and a second controller instance
// fed the same ticks must answer the same bytes (determinism).
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fsmh/controllers.hpp"
#include "fsmh/params.hpp"
#include "fuzz_check.hpp"

namespace {

fsmh::Setup make_setup(std::uint8_t sel) {
    fsmh::Params p = ((sel & 1U) != 0U) ? fsmh::params_jrc() : fsmh::params_paper();
    if ((sel & 2U) != 0U) {
        p.dt_s = static_cast<fsmh::real_t>(0.01);
    }
    p.lat_gate_relative = ((sel & 4U) != 0U) ? 1U : 0U;
    p.fsm_h_brake_rise_limited = ((sel & 8U) != 0U) ? 1U : 0U;
    p.escape_side_if_centred = ((sel & 16U) != 0U) ? -1 : 1;
    p.lat_completion_latched = ((sel & 64U) != 0U) ? 0U : 1U;
    fsmh::Setup s{};
    if ((sel & 32U) == 0U) {
        fsmh_fuzz::require(fsmh::prepare(p, s).status == fsmh::Status::ok);
    }
    return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 2U) {
        return 0;
    }
    const fsmh::Setup setup = make_setup(data[1]);
    const std::uint8_t sel = data[0];
    fsmh::fsm::State s_fsm[2]{};
    fsmh::fsm_lc::State s_lc[2]{};
    fsmh::fsm_h::State s_h[2]{};
    fsmh::AnyState s_any[2]{};
    for (int k = 0; k < 2; ++k) {
        fsmh::fsm::reset(s_fsm[k]);
        fsmh::fsm_lc::reset(s_lc[k]);
        fsmh::fsm_h::reset(s_h[k]);
        fsmh::reset(s_any[k], fsmh::Model::fsm);
        if (sel >= 3U) {
            // Raw tag, possibly outside the enum: the dispatcher must answer the fail-safe.
            const std::uint8_t tag = static_cast<std::uint8_t>(sel - 3U);
            std::memcpy(&s_any[k].model, &tag, 1U);
        }
    }
    std::size_t off = 2U;
    for (int tick = 0; (tick < 64) && (off + sizeof(fsmh::Perception) <= size); ++tick) {
        fsmh::Perception in;
        std::memcpy(&in, data + off, sizeof in);
        off += sizeof in;
        fsmh::Command c[2];
        for (int k = 0; k < 2; ++k) {
            switch (sel) {
                case 0U: c[k] = fsmh::fsm::step(setup, in, s_fsm[k]); break;
                case 1U: c[k] = fsmh::fsm_lc::step(setup, in, s_lc[k]); break;
                case 2U: c[k] = fsmh::fsm_h::step(setup, in, s_h[k]); break;
                default: c[k] = fsmh::step(setup, in, s_any[k]); break;
            }
        }
        fsmh_fuzz::check_command(setup, c[0]);
        fsmh_fuzz::check_same(c[0], c[1]);
    }
    return 0;
}
