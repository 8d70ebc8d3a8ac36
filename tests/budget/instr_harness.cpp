// fsmh — instruction counts per step(), for callgrind (tests/budget/run_instructions.py).
//
// Drives each controller (fsm, fsm_lc, fsm_h; cc_driver, rss, reg157) through
// closed-loop scenarios that reach every phase it has, plus a set of faulty inputs. Around every
// step() call, callgrind's collection is switched on and off (client requests,
// valgrind/callgrind.h), and after it the counters are dumped with the label
// "<model> <phase>", so each dump holds exactly the instructions of one step
// (the call, the body, the libm calls it makes, the return). Outside callgrind
// the client requests are no-ops and the program just runs.
//
// Every scenario runs with both parameter sets: `paper` (FSM-LC and FSM-H command eq. 6 as
// steps) and `jrc` (their jerk-limited lateral command, the library's default); the maximum
// per controller and phase covers both.
//
// Scenarios (ego follows the command, 0.1 s ticks, the target keeps its speed):
//   nominal  lead 150 m ahead in the ego lane at the ego's speed
//   braking  slower lead 40 m ahead in the ego lane, both adjacent lanes blocked
//   evasive  cut-in from the left 15 m ahead, 10 m/s slower, right lane free
//   fault    NaN/inf/out-of-range/flag faults, and an unprepared Setup
// cc_driver, rss and reg157 reach nominal, perceiving and braking in these scenarios (CC and
// Reg157 perceive the slower lead once its TTC falls below their thresholds; the cut-in once it
// overlaps the ego laterally); they have no lane_check or evasive phase.
#include <valgrind/callgrind.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "fsmh/controllers.hpp"
#include "fsmh/params.hpp"

namespace {

using fsmh::Command;
using fsmh::Perception;
using fsmh::real_t;

struct Scenario {
    const char* name;
    double ego_speed;
    double lead_speed;
    double rel_x;
    double rel_y;
    double lead_lat_speed;  ///< towards the ego lane; the lead stops at y = 0
    bool left_free;
    bool right_free;
    int ticks;
};

constexpr Scenario kScenarios[] = {
    {"nominal", 25.0, 25.0, 150.0, 0.0, 0.0, true, true, 30},
    {"braking", 25.0, 15.0, 40.0, 0.0, 0.0, false, false, 60},
    {"evasive", 25.0, 15.0, 15.0, 2.5, -1.5, false, true, 60},
};

real_t r(double v) { return static_cast<real_t>(v); }

struct World {
    double ego_speed, ego_accel, ego_y, ego_vy, gap_x, tgt_y, tgt_speed, tgt_vy;
    bool left_free, right_free;

    explicit World(const Scenario& s)
        : ego_speed(s.ego_speed), ego_accel(0.0), ego_y(0.0), ego_vy(0.0), gap_x(s.rel_x), tgt_y(s.rel_y),
          tgt_speed(s.lead_speed), tgt_vy(s.lead_lat_speed), left_free(s.left_free), right_free(s.right_free) {}

    Perception perceive() const {
        Perception in{};
        in.ego_speed_mps = r(ego_speed);
        in.ego_accel_mps2 = r(ego_accel);
        in.ego_lat_pos_m = r(ego_y);
        in.ego_lat_speed_mps = r(ego_vy);
        in.objects[0].valid = 1U;
        in.objects[0].rel_x_m = r(gap_x);
        in.objects[0].rel_y_m = r(tgt_y - ego_y);
        in.objects[0].speed_mps = r(tgt_speed);
        in.objects[0].lat_speed_mps = r(tgt_vy);
        in.objects[0].length_m = r(4.3);
        in.objects[0].width_m = r(1.9);
        in.left_lane_free = left_free ? 1U : 0U;
        in.right_lane_free = right_free ? 1U : 0U;
        return in;
    }

    void advance(const Command& c) {
        const double dt = 0.1;
        ego_accel = static_cast<double>(c.ax_mps2);
        ego_speed = std::fmax(0.0, ego_speed + ego_accel * dt);
        ego_vy += static_cast<double>(c.ay_mps2) * dt;
        ego_y += ego_vy * dt;
        gap_x += (tgt_speed - ego_speed) * dt;
        const double y_next = tgt_y + tgt_vy * dt;
        if ((tgt_y > 0.0) != (y_next > 0.0)) {
            tgt_y = 0.0;
            tgt_vy = 0.0;
        } else {
            tgt_y = y_next;
        }
    }
};

enum class Model { fsm, fsm_lc, fsm_h, cc_driver, rss, reg157 };
constexpr Model kModels[] = {Model::fsm, Model::fsm_lc, Model::fsm_h, Model::cc_driver, Model::rss, Model::reg157};

const char* model_label(Model m) {
    switch (m) {
        case Model::fsm: return "fsm";
        case Model::fsm_lc: return "fsm_lc";
        case Model::fsm_h: return "fsm_h";
        case Model::cc_driver: return "cc_driver";
        case Model::rss: return "rss";
        default: break;
    }
    return "reg157";
}

struct States {
    fsmh::fsm::State fsm{};
    fsmh::fsm_lc::State fsm_lc{};
    fsmh::fsm_h::State fsm_h{};
    fsmh::cc_driver::State cc_driver{};
    fsmh::rss::State rss{};
    fsmh::reg157::State reg157{};
    void reset() {
        fsmh::fsm::reset(fsm);
        fsmh::fsm_lc::reset(fsm_lc);
        fsmh::fsm_h::reset(fsm_h);
        fsmh::cc_driver::reset(cc_driver);
        fsmh::rss::reset(rss);
        fsmh::reg157::reset(reg157);
    }
};

__attribute__((noinline)) Command measured_step(Model m, const fsmh::Setup& s, const Perception& in, States& st) {
    Command c{};
    CALLGRIND_TOGGLE_COLLECT;
    switch (m) {
        case Model::fsm: c = fsmh::fsm::step(s, in, st.fsm); break;
        case Model::fsm_lc: c = fsmh::fsm_lc::step(s, in, st.fsm_lc); break;
        case Model::fsm_h: c = fsmh::fsm_h::step(s, in, st.fsm_h); break;
        case Model::cc_driver: c = fsmh::cc_driver::step(s, in, st.cc_driver); break;
        case Model::rss: c = fsmh::rss::step(s, in, st.rss); break;
        default: c = fsmh::reg157::step(s, in, st.reg157); break;
    }
    CALLGRIND_TOGGLE_COLLECT;
    return c;
}

int g_dumps = 0;

void dump(Model m, const Command& c, const char* scenario) {
    char label[96];
    std::snprintf(label, sizeof label, "%s %s %s", model_label(m), fsmh::phase_name(c.phase), scenario);
    CALLGRIND_DUMP_STATS_AT(label);
    ++g_dumps;
}

/// The closed-loop scenarios of one controller with one parameter set.
void run_scenarios(Model m, const fsmh::Setup& setup) {
    for (const Scenario& sc : kScenarios) {
        World w(sc);
        States st;
        st.reset();
        for (int t = 0; t < sc.ticks; ++t) {
            const Command c = measured_step(m, setup, w.perceive(), st);
            dump(m, c, sc.name);
            w.advance(c);
        }
    }
}

}  // namespace

int main() {
    fsmh::Setup setups[2]{};
    if ((fsmh::prepare(fsmh::params_paper(), setups[0]).status != fsmh::Status::ok) ||
        (fsmh::prepare(fsmh::params_jrc(), setups[1]).status != fsmh::Status::ok)) {
        std::fprintf(stderr, "instr_harness: prepare failed\n");
        return 2;
    }
    CALLGRIND_ZERO_STATS;
    for (const Model m : kModels) {
        for (const fsmh::Setup& s : setups) {
            run_scenarios(m, s);
        }
        const fsmh::Setup& setup = setups[0];
        // Faults: each from the middle of a reaction (state untouched by a faulted tick).
        const World base(kScenarios[2]);
        Perception bad[6];
        for (Perception& p : bad) {
            p = base.perceive();
        }
        bad[0].ego_speed_mps = std::nan("");
        bad[1].objects[0].rel_x_m = fsmh::kInf;
        bad[2].ego_speed_mps = r(-1.0);
        bad[3].objects[0].width_m = r(0.0);
        bad[4].left_lane_free = 7U;
        States st;
        st.reset();
        for (const Perception& p : bad) {
            if (&p == &bad[5]) {
                break;
            }
            const Command c = measured_step(m, setup, p, st);
            dump(m, c, "fault");
        }
        const fsmh::Setup unprepared{};
        const Command c = measured_step(m, unprepared, bad[5], st);
        dump(m, c, "fault");
    }
    std::printf("instr_harness: %d measured steps\n", g_dumps);
    return 0;
}
