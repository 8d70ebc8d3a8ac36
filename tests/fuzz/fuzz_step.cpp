// fsmh fuzz target: step() of every controller with arbitrary perception bytes.
//
// Input: byte 0 selects the controller (0 fsm, 1 fsm_lc, 2 fsm_h, 3 cc_driver,
// 4 rss, 5 reg157; 6..255 the AnyState dispatcher with the raw model tag
// (byte0 - 6), so every model behind the dispatcher and tags outside the enum
// are exercised); byte 1 selects the parameters (bit 0 jrc instead of paper,
// bit 1 dt = 0.01 s, bit 2 lat_gate_relative, bit 3 fsm_h_brake_rise_limited,
// bit 4 escape right when centred, bit 5 leave the Setup unprepared, bit 6
// the immediate risk rule of cc_driver/reg157, bit 7 the re-evaluated (not
// latched) lateral completion of fsm_lc/fsm_h, with the step lateral command it
// needs; else the set's lateral command: jerk-limited with jrc, steps with
// paper); then up to 64 ticks of
// sizeof(Perception) raw bytes each, copied into a Perception as they are:
// NaN, inf, negative zero, denormals, flag bytes other than 0/1 and non-zero
// reserved fields all occur.
// Every answer must satisfy fuzz_check.hpp (the reference models' answers
// their own invariants too), and a second controller instance fed the same
// ticks must answer the same bytes (determinism). With the jerk-limited lateral
// command, FSM-LC's and FSM-H's a_y changes by at most J_y dt from one
// non-faulted tick to the next, whatever the perception does
// (docs/models.md "Jerk-limited lateral command").
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fsmh/controllers.hpp"
#include "fsmh/params.hpp"
#include "fuzz_check.hpp"

namespace {

constexpr std::uint8_t kTyped = fsmh::kModelCount;  // selectors below this are the typed step()s

fsmh::Setup make_setup(std::uint8_t sel) {
    fsmh::Params p = ((sel & 1U) != 0U) ? fsmh::params_jrc() : fsmh::params_paper();
    if ((sel & 2U) != 0U) {
        p.dt_s = static_cast<fsmh::real_t>(0.01);
    }
    p.lat_gate_relative = ((sel & 4U) != 0U) ? 1U : 0U;
    p.fsm_h_brake_rise_limited = ((sel & 8U) != 0U) ? 1U : 0U;
    p.escape_side_if_centred = ((sel & 16U) != 0U) ? -1 : 1;
    p.risk_rule = ((sel & 64U) != 0U) ? fsmh::RiskRule::immediate : fsmh::RiskRule::cut_in;
    p.lat_completion_latched = ((sel & 128U) != 0U) ? 0U : 1U;
    if (p.lat_completion_latched == 0U) {
        p.lat_jerk_limited = 0U;  // the re-evaluated completion is defined for the step command only
    }
    fsmh::Setup s{};
    if ((sel & 32U) == 0U) {
        fsmh_fuzz::require(fsmh::prepare(p, s).status == fsmh::Status::ok);
    }
    return s;
}

struct States {
    fsmh::fsm::State fsm;
    fsmh::fsm_lc::State fsm_lc;
    fsmh::fsm_h::State fsm_h;
    fsmh::cc_driver::State cc_driver;
    fsmh::rss::State rss;
    fsmh::reg157::State reg157;
    fsmh::AnyState any;
};

fsmh::Command step(std::uint8_t sel, const fsmh::Setup& setup, const fsmh::Perception& in, States& st) {
    switch (sel) {
        case 0U: return fsmh::fsm::step(setup, in, st.fsm);
        case 1U: return fsmh::fsm_lc::step(setup, in, st.fsm_lc);
        case 2U: return fsmh::fsm_h::step(setup, in, st.fsm_h);
        case 3U: return fsmh::cc_driver::step(setup, in, st.cc_driver);
        case 4U: return fsmh::rss::step(setup, in, st.rss);
        case 5U: return fsmh::reg157::step(setup, in, st.reg157);
        default: break;
    }
    return fsmh::step(setup, in, st.any);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 2U) {
        return 0;
    }
    const fsmh::Setup setup = make_setup(data[1]);
    const std::uint8_t sel = data[0];
    // The model whose invariants apply: the typed selector, or the dispatcher's tag.
    const std::uint8_t model = (sel < kTyped) ? sel : static_cast<std::uint8_t>(sel - kTyped);
    States st[2]{};
    for (States& s : st) {
        fsmh::fsm::reset(s.fsm);
        fsmh::fsm_lc::reset(s.fsm_lc);
        fsmh::fsm_h::reset(s.fsm_h);
        fsmh::cc_driver::reset(s.cc_driver);
        fsmh::rss::reset(s.rss);
        fsmh::reg157::reset(s.reg157);
        fsmh::reset(s.any, fsmh::Model::fsm);
        if (sel >= kTyped) {
            // Raw tag, possibly outside the enum: the dispatcher must answer the fail-safe.
            std::memcpy(&s.any.model, &model, 1U);
        }
    }
    const bool jerk_limited = (setup.valid != 0U) && (setup.params.lat_jerk_limited != 0U) &&
                              ((model == static_cast<std::uint8_t>(fsmh::Model::fsm_lc)) ||
                               (model == static_cast<std::uint8_t>(fsmh::Model::fsm_h)));
    bool have_previous = false;
    double previous_ay = 0.0;
    std::size_t off = 2U;
    for (int tick = 0; (tick < 64) && (off + sizeof(fsmh::Perception) <= size); ++tick) {
        fsmh::Perception in;
        std::memcpy(&in, data + off, sizeof in);
        off += sizeof in;
        const fsmh::Command c0 = step(sel, setup, in, st[0]);
        const fsmh::Command c1 = step(sel, setup, in, st[1]);
        fsmh_fuzz::check_command(setup, c0);
        if (model < fsmh::kModelCount) {
            fsmh_fuzz::check_model_command(setup, static_cast<fsmh::Model>(model), c0);
        } else {
            fsmh_fuzz::require((c0.phase == fsmh::Phase::fault) && ((c0.faults & fsmh::fault::kParams) != 0U));
        }
        fsmh_fuzz::check_same(c0, c1);
        if (jerk_limited && (c0.faults == 0U)) {
            // A faulted tick commands the fail-safe and leaves the state: the next command continues
            // from the last non-faulted one. Tolerance: the scalar's rounding of the tick means.
            const double ay = static_cast<double>(c0.ay_mps2);
            const double step = static_cast<double>(setup.params.lat_jerk_mps3) * static_cast<double>(setup.params.dt_s);
            fsmh_fuzz::require(!have_previous || (std::fabs(ay - previous_ay) <= step * (1.0 + 1e-5) + 1e-4));
            have_previous = true;
            previous_ay = ay;
        }
    }
    return 0;
}
