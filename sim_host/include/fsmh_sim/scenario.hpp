// fsmh-sim — the UN R157 cut-in scenario and its closed loop (host only).
//
// The `jrc` scenario reproduces the public JRC-FSM reference cut-in exactly
// (JRC_CUTIN.md): 10 Hz, pre-roll, lateral step profile, collision on index i.
// The same loop, extended, lets the ego integrate its commanded lateral
// acceleration (optionally rate-limited by the lateral jerk limit) so that
// FSM-LC and FSM-H can steer away; the collision test then uses the ego's
// lateral position. The host always computes in double; the library's scalar
// (double or float) is what the controller sees.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fsmh/controllers.hpp"

namespace fsmh_sim {

/// One logical-scenario case, in the units of the published case lists.
struct CaseSpec {
    double ego_kmh = 0.0;
    double cutin_kmh = 0.0;
    double long_dist_m = 0.0;  ///< initial bumper gap D
    double lat_vel_mps = 0.0;  ///< cut-in lateral speed w (> 0 towards the ego lane; 0: no cut-in)
};

enum class ParamSet : std::uint8_t { jrc = 0, paper = 1 };
const char* param_set_name(ParamSet set);

/// Lateral actuation of the simulated ego (MODEL_SPEC.md FSM-LC [decision]).
enum class LatActuation : std::uint8_t { limited = 0, unlimited = 1 };

struct SimConfig {
    fsmh::Model model = fsmh::Model::fsm;
    ParamSet param_set = ParamSet::paper;
    std::int32_t rate_hz = 10;                   ///< 10 (JRC) or 100; dt = 1/rate_hz
    LatActuation lat_actuation = LatActuation::unlimited;
    double sensor_range_m = 500.0;               ///< targets farther than this (|dx|) are not perceived
};

/// The parameters a configuration runs with (param set, dt = 1/rate).
fsmh::Params params_for(const SimConfig& config);

/// Interface between the world loop and the reference: `ideal` hands the
/// Perception to step() directly; later transports encode it onto a bus.
class Transport {
public:
    virtual ~Transport() = default;
    /// Start a new case (the controller state is reset).
    virtual void begin_case(fsmh::Model model) = 0;
    virtual fsmh::Command exchange(const fsmh::Perception& in) = 0;
};

/// In-process, no quantisation (paper reproduction).
class IdealTransport final : public Transport {
public:
    explicit IdealTransport(const fsmh::Setup& setup) : setup_(setup) {}
    void begin_case(fsmh::Model model) override { fsmh::reset(state_, model); }
    fsmh::Command exchange(const fsmh::Perception& in) override { return fsmh::step(setup_, in, state_); }

private:
    const fsmh::Setup& setup_;
    fsmh::AnyState state_{};
};

/// One tick of a trace: world truth, what the controller saw and answered.
struct TraceRow {
    std::int32_t index;       ///< loop index i (0 = first pre-roll sample)
    double time_s;            ///< i / rate
    double time_from_cutin_s; ///< (i - n_preroll) / rate: 0 when the cut-in starts moving laterally
    double ego_x_m, ego_y_m, ego_vx_mps, ego_vy_mps, ego_ax_mps2, ego_ay_mps2;
    double cut_x_m, cut_y_m, cut_vx_mps, cut_vy_mps;
    fsmh::Perception perception;
    fsmh::Command command;
    bool overlap;
};

struct CaseResult {
    bool crash = false;
    std::int32_t crash_type = 0;   ///< 0 none, 1 ego ahead of the cut-in's centre, 2 behind
    std::int32_t crash_step = -1;
    double impact_speed_ego = 0.0;  ///< valid when crash
    double impact_speed_rel = 0.0;  ///< du at the first overlap, valid when crash
    std::int32_t react_step = -1;   ///< first tick whose command left nominal
    double max_pfs = 0.0;
    double max_cfs = 0.0;           ///< FSM: CFS; lateral models: max |CFS-LC|
    double min_ttc = 0.0;
    bool steered = false;           ///< any evasive tick
    bool cfs_lc_steered = false;    ///< an evasive tick commanding a_y with CFS-LC > 0 (evasive, not PFS-LC comfort)
    bool pfs_only = false;          ///< reacted, never steered, no crash (braking alone resolved it)
    std::int32_t switch_step = -1;  ///< first evasive tick
    double switch_ttc = 0.0;        ///< gap/du at switch_step (valid when switch_step >= 0)
    double min_brake_ax = 0.0;      ///< most negative commanded a_x
    std::int32_t n_preroll = 0;
    std::int32_t n_samples = 0;
    std::uint16_t faults_seen = 0;
};

/// Run one case. `trace`, if given, receives one row per loop index.
CaseResult run_case(const CaseSpec& spec, const SimConfig& config, Transport& transport,
                    std::vector<TraceRow>* trace);

/// Convenience: ideal transport with the configuration's parameters.
CaseResult run_case_ideal(const CaseSpec& spec, const SimConfig& config, std::vector<TraceRow>* trace = nullptr);

/// Python's float floor division (a // b) for b > 0, used by the cut-in profile.
double python_floor_div(double a, double b);

}  // namespace fsmh_sim
