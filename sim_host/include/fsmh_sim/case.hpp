// fsmh-sim — what one simulated case is (its scenario parameters), how it is
// run (SimConfig) and what comes out of it (CaseResult, TraceRow). Host only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "fsmh/controllers.hpp"
#include "fsmh_sim/large_pages.hpp"

namespace fsmh_sim {

/// The UN R157 scenario families of the public reference (docs/reference-simulation.md).
enum class ScenarioKind : std::uint8_t {
    cut_in = 0,         ///< a vehicle cuts in from the adjacent lane (high and low speed grids)
    cut_out = 1,        ///< the lead vehicle changes lanes and reveals a stopped vehicle
    car_following = 2,  ///< the lead vehicle brakes to a stop
    /// fsmh's extension (docs/reference-simulation.md "The occupied cut-in"): the cut-in
    /// exactly, with vehicles in the adjacent lanes (the escape lane, or both).
    cut_in_occupied = 3,
};
constexpr std::uint8_t kScenarioCount = 4U;
/// "cut-in", "cut-out", "car-following", "cut-in-occupied"
const char* scenario_name(ScenarioKind kind);
bool parse_scenario(const std::string& text, ScenarioKind& kind);
/// The cut-in family (cut-in, cut-in-occupied): same world, risk rule and per-ego-speed tables.
inline bool is_cut_in_family(ScenarioKind kind) {
    return (kind == ScenarioKind::cut_in) || (kind == ScenarioKind::cut_in_occupied);
}

/// One case of a logical scenario, in the units of the published case lists.
/// Each scenario reads its own fields (ScenarioRules::columns() names them).
struct CaseSpec {
    // cut-in: the reference's ego_speed, cut_in_speed, long_dist, lat_vel.
    double ego_kmh = 0.0;
    double cutin_kmh = 0.0;
    double long_dist_m = 0.0;  ///< initial bumper gap D
    double lat_vel_mps = 0.0;  ///< cut-in lateral speed w (> 0 towards the ego lane; 0: no cut-in)
    // cut-out: velocity (ego and cut-out vehicle), front_distance, lateral_velocities.
    // car-following: max_deceleration, velocity (ego and lead).
    double velocity_kmh = 0.0;
    double front_distance_m = 0.0;      ///< cut-out: nominal gap cut-out vehicle -> stopped vehicle's centre minus 4.3 m
    double lateral_velocity_mps = 0.0;  ///< cut-out: the cut-out vehicle's lateral speed (< 0: away from the ego lane)
    double max_deceleration_g = 0.0;    ///< car-following: the lead's deceleration in g (9.81 m/s^2)
    /// cut-out, car-following: the initial gap between the ego and the vehicle ahead. NaN (the
    /// default): the model's own distance function, as the reference computes it; a case list may
    /// give it (optional column initial_distance), e.g. the reference's own value.
    double initial_distance_m = std::numeric_limits<double>::quiet_NaN();
    // cut-in-occupied: the cut-in's four fields and the adjacent lanes' occupants.
    double occupied_lanes = 0.0;   ///< 0 none, 1 the escape lane (right, away from the cut-in), 2 both adjacent lanes
    double occupant_dx_m = 0.0;    ///< each occupant's centre minus the ego's, along the road, when the cut-in starts
    double occupant_dv_kmh = 0.0;  ///< each occupant's constant speed minus the ego's initial speed
};

enum class ParamSet : std::uint8_t { jrc = 0, paper = 1 };
const char* param_set_name(ParamSet set);

/// Lateral actuation of the simulated ego (docs/models.md FSM-LC [decision]).
enum class LatActuation : std::uint8_t { limited = 0, unlimited = 1 };

/// Real-valued Params fields set on top of the parameter set (a sensitivity setting, `fsmh-sim
/// sensitivity --vary`): field = an index into fsmh::param_fields(), value in its unit. Fixed capacity
/// and plain data, so a SimConfig stays a value that compares and copies cheaply.
struct ParamOverrides {
    static constexpr std::size_t kCapacity = 8U;
    struct Entry {
        std::uint8_t field = 0U;
        double value = 0.0;
    };
    Entry entries[kCapacity]{};
    std::size_t count = 0U;
    bool empty() const { return count == 0U; }
    /// Sets (or replaces) a field; false when full.
    bool set(std::uint8_t field, double value);
    bool operator==(const ParamOverrides& other) const;
    bool operator!=(const ParamOverrides& other) const { return !(*this == other); }
};

/// The lateral command of FSM-LC and FSM-H (fsmh::Params::lat_jerk_limited; `fsmh-sim
/// --lat-command`). set_default: jerk-limited with the limited lateral actuation (whatever the
/// set), else the parameter set's (`jrc` jerk-limited, `paper` steps); steps with the
/// re-evaluated completion, which is defined for them only. Or either explicitly (steps on the
/// limited actuation: fsmh before the jerk-limited command, which drifts; for comparison).
enum class LatCommand : std::uint8_t { set_default = 0, jerk_limited = 1, step = 2 };

struct SimConfig {
    ScenarioKind scenario = ScenarioKind::cut_in;
    fsmh::Model model = fsmh::Model::fsm;
    ParamSet param_set = ParamSet::paper;
    std::int32_t rate_hz = 10;                   ///< 10 (JRC) or 100; dt = 1/rate_hz
    LatActuation lat_actuation = LatActuation::unlimited;
    double sensor_range_m = 500.0;               ///< targets farther than this (|dx|) are not perceived
    /// fsmh::Params::lat_completion_latched for FSM-LC and FSM-H: 1 latched (default), 0 eq. 6
    /// re-evaluated every tick (fsmh before issue 13; `fsmh-sim --lat-completion reevaluated`).
    std::uint8_t lat_completion_latched = 1U;
    LatCommand lat_command = LatCommand::set_default;
    /// End the exchange with the reference once the rest of the case is inert
    /// (CaseRunner::inert()): the remaining ticks are run with the nominal
    /// command the reference would give. Outcomes are unchanged (tested on the
    /// full paper grid); traces are not available for skipped ticks.
    bool fast_forward = false;
    /// Applied by params_for_set() after the set, dt, lateral completion and risk rule, so every
    /// path (fast, tick by tick, every transport in process) runs them; none by default.
    ParamOverrides overrides{};
};

/// "latched" or "reevaluated" (SimConfig::lat_completion_latched; fsmh-sim --lat-completion).
const char* lat_completion_name(const SimConfig& config);
/// "jerk-limited" or "step": the lateral command params_for_set() gives (SimConfig::lat_command resolved).
const char* lat_command_name(const SimConfig& config);

/// The parameter set with dt = 1/rate, the configuration's lateral completion and the
/// scenario's risk rule for the CC driver and Reg157 (the reference's cut-in checks in the
/// cut-in, its plain checks elsewhere), before the per-model delay counting (what an ECU is
/// configured with), and the configuration's overrides on top.
fsmh::Params params_for_set(const SimConfig& config);
/// The parameters a model runs with: params_for_set() with fsmh::params_for_model's counting.
fsmh::Params params_for(const SimConfig& config, fsmh::Model model);
fsmh::Params params_for(const SimConfig& config);

/// What one case gives (cases.csv columns; docs/reference-simulation.md "Outputs per case").
struct CaseResult {
    bool ok = true;                ///< false: the transport failed (bus error); the rest is meaningless
    bool crash = false;
    std::int32_t crash_type = 0;   ///< 0 none, 1 ego ahead of the other vehicle's centre, 2 behind
    std::int32_t crash_step = -1;
    std::int32_t crash_with = -1;  ///< index of the vehicle the ego hit (ScenarioRules::vehicle_name)
    double impact_speed_ego = 0.0;  ///< valid when crash
    double impact_speed_rel = 0.0;  ///< du at the first overlap, valid when crash
    std::int32_t react_step = -1;   ///< first tick whose command left nominal
    double max_pfs = 0.0;
    double max_cfs = 0.0;           ///< FSM: CFS; lateral models: CFS-LC (the largest signed value)
    double min_ttc = 0.0;           ///< cut-in only (has_min_ttc)
    bool has_min_ttc = true;
    bool steered = false;           ///< any evasive tick
    bool cfs_lc_steered = false;    ///< an evasive tick commanding a_y with CFS-LC > 0 (evasive, not PFS-LC comfort)
    bool pfs_only = false;          ///< reacted, never steered, no crash (braking alone resolved it)
    std::int32_t switch_step = -1;  ///< first evasive tick
    double switch_ttc = 0.0;        ///< gap/du at switch_step (valid when switch_step >= 0)
    double min_brake_ax = 0.0;      ///< most negative commanded a_x
    /// Most sign changes of the commanded a_y within one lateral manoeuvre (a run of
    /// evasive ticks; a tick where the ego's lateral speed is back to 0, |v_y| <=
    /// lat_stop_speed_mps, or has changed sign starts a new one; a_y = 0 ticks are skipped).
    std::int32_t ay_sign_changes_max = 0;
    /// The ego moved sideways with no lateral manoeuvre under way: after its first evasive tick, a
    /// tick whose command is not evasive while |v_y| > lat_stop_speed_mps (the lateral command's
    /// manoeuvre is over, or never started again, but the vehicle still drifts: a step command on
    /// the rate-limited actuation; docs/models.md "Jerk-limited lateral command").
    bool lat_drift = false;
    std::int32_t n_preroll = 0;
    std::int32_t n_samples = 0;
    std::uint16_t faults_seen = 0;
    // Scenario extras (docs/reference-simulation.md; -1 / 0 where a scenario has none).
    std::int32_t first_control_step = -1;  ///< first loop index with a control call
    std::int32_t end_step = -1;            ///< last loop index run
    std::int32_t large_ttc_step = -1;      ///< cut-in, CC driver: the large-TTC rule ended the run here
    double initial_distance_m = 0.0;       ///< cut-out, car-following: the model's initial gap
    bool other_crash = false;              ///< cut-out: the cut-out vehicle hit the stopped one (Crash_front)
    std::int32_t other_crash_step = -1;
    double jrc_pfs = 0.0;                  ///< cut-out: the PFS/CFS the reference writes (see the docs)
    double jrc_cfs = 0.0;
    double speed_difference = 0.0;         ///< car-following: v_ego - v_lead at the crash step
};

/// One model's results, case by case: a sweep's largest buffer, on large pages (large_pages.hpp).
using CaseResults = std::vector<CaseResult, LargePageAllocator<CaseResult>>;

/// One tick of a trace: world truth, what the controller saw and answered.
struct TraceRow {
    std::int32_t index;       ///< loop index i (0 = first pre-roll sample)
    double time_s;            ///< i / rate
    double time_from_cutin_s; ///< (i - n_preroll) / rate: 0 when the cut-in starts moving laterally
    double ego_x_m, ego_y_m, ego_vx_mps, ego_vy_mps, ego_ax_mps2, ego_ay_mps2;
    double cut_x_m, cut_y_m, cut_vx_mps, cut_vy_mps;  ///< the vehicle the ego reacts to (the first other when none)
    fsmh::Perception perception;
    fsmh::Command command;
    bool overlap;
    bool called;              ///< the controller was stepped at this index (false: the scenario made no call)
    std::int32_t target;      ///< index of the vehicle the ego reacted to, -1 none
};

}  // namespace fsmh_sim
