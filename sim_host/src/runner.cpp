// fsmh-sim — the closed loop shared by every scenario (docs/reference-simulation.md
// "The closed loop"), the ideal transport, and the per-model parameters.
#include <algorithm>
#include <cmath>
#include <limits>

#include "fsmh_sim/geometry.hpp"
#include "fsmh_sim/scenario.hpp"

namespace fsmh_sim {

namespace {
double clampd(double v, double lo, double hi) { return std::max(lo, std::min(v, hi)); }
bool is_zero(double v) { return std::fpclassify(v) == FP_ZERO; }
}  // namespace

const char* scenario_name(ScenarioKind kind) {
    switch (kind) {
        case ScenarioKind::cut_in:
            return "cut-in";
        case ScenarioKind::cut_out:
            return "cut-out";
        case ScenarioKind::car_following:
            return "car-following";
    }
    return "?";
}

bool parse_scenario(const std::string& text, ScenarioKind& kind) {
    for (std::uint8_t k = 0; k < kScenarioCount; ++k) {
        if (text == scenario_name(static_cast<ScenarioKind>(k))) {
            kind = static_cast<ScenarioKind>(k);
            return true;
        }
    }
    return false;
}

const char* param_set_name(ParamSet set) { return (set == ParamSet::jrc) ? "jrc" : "paper"; }

fsmh::Params params_for(ParamSet set, std::int32_t rate_hz, fsmh::Model model, ScenarioKind scenario) {
    fsmh::Params p = (set == ParamSet::jrc) ? fsmh::params_jrc() : fsmh::params_paper();
    p.dt_s = static_cast<fsmh::real_t>(1.0 / static_cast<double>(rate_hz));
    // The reference runs the CC driver and Reg157 with their cut-in checks in the cut-in and
    // with their plain checks (every reported target is a risk) in the other scenarios.
    p.risk_rule = (scenario == ScenarioKind::cut_in) ? fsmh::RiskRule::cut_in : fsmh::RiskRule::immediate;
    return fsmh::params_for_model(p, model);
}

fsmh::Params params_for(const SimConfig& config) {
    return params_for(config.param_set, config.rate_hz, config.model, config.scenario);
}

ModelSetups::ModelSetups(const SimConfig& config) {
    for (std::uint8_t m = 0; m < fsmh::kModelCount; ++m) {
        (void)fsmh::prepare(params_for(config.param_set, config.rate_hz, static_cast<fsmh::Model>(m), config.scenario),
                            setups[m]);
    }
}

IdealTransport::IdealTransport(const SimConfig& config, std::size_t slots) : setups_(config), states_(slots) {
    for (auto& st : states_) {
        fsmh::reset(st, fsmh::Model::fsm);
    }
}

void IdealTransport::begin_case(std::size_t slot, fsmh::Model model) { fsmh::reset(states_[slot], model); }

bool IdealTransport::exchange(std::size_t count, const std::uint8_t* active, const std::int32_t* /*tick*/,
                              const fsmh::Perception* in, fsmh::Command* out) {
    for (std::size_t k = 0; k < count; ++k) {
        if (active[k] != 0U) {
            out[k] = fsmh::step(setups_[states_[k].model], in[k], states_[k]);
        }
    }
    return true;
}

const ScenarioRules& cut_in_rules();
const ScenarioRules& cut_out_rules();
const ScenarioRules& car_following_rules();

const ScenarioRules& scenario_rules(ScenarioKind kind) {
    switch (kind) {
        case ScenarioKind::cut_out:
            return cut_out_rules();
        case ScenarioKind::car_following:
            return car_following_rules();
        default:
            break;
    }
    return cut_in_rules();
}

// ------------------------------------------------------------- CaseRunner --

CaseRunner::CaseRunner(const CaseSpec& spec, const SimConfig& config, std::vector<TraceRow>* trace) {
    start(spec, config, trace);
}

void CaseRunner::start(const CaseSpec& spec, const SimConfig& config, std::vector<TraceRow>* trace) {
    rules_ = &scenario_rules(config.scenario);
    config_ = config;
    trace_ = trace;
    rate_ = static_cast<double>(config.rate_hz);
    jerk_step_ = static_cast<double>(params_for(config).lat_jerk_mps3) / rate_;
    r_ = CaseResult{};
    r_.has_min_ttc = rules_->has_min_ttc();
    w_.frozen.fill(false);
    w_.recorded_first_call = false;
    w_.n_preroll = 0U;
    rules_->build(spec, config, w_, r_);
    w_.ego_ay.assign(w_.n_samples, 0.0);
    r_.n_preroll = static_cast<std::int32_t>(w_.n_preroll);
    r_.n_samples = static_cast<std::int32_t>(w_.n_samples);
    i_ = 0U;
    target_ = -1;
    calls_ = 0;
    done_ = false;
    ego_reacted_ = false;
    has_last_ = false;
    last_cmd_ = fsmh::Command{};
    if (trace_ != nullptr) {
        trace_->clear();
        trace_->reserve(w_.n_loop);
    }
    run_to_next_call();
}

void CaseRunner::run_to_next_call() {
    static const fsmh::Command kNoCall{};
    while (i_ < w_.n_loop) {
        target_ = rules_->before_tick(i_, w_, r_);
        if (target_ >= 0) {
            make_perception(static_cast<std::size_t>(target_));
            return;
        }
        // No control call at i: the ego keeps its precomputed sample i+1 and no overlap is tested.
        record(i_, -1, false, kNoCall, false);
        r_.end_step = static_cast<std::int32_t>(i_);
        if (!rules_->after_tick(i_, -1, w_, kNoCall, r_)) {
            done_ = true;
            return;
        }
        ++i_;
    }
    done_ = true;
}

void CaseRunner::make_perception(std::size_t target) {
    const std::size_t i = i_;
    const std::size_t prev = (i == 0) ? (w_.n_samples - 1) : (i - 1);  // Python v[-1] at i = 0
    const Track& e = w_.ego;
    const Track& o = w_.others[target];
    fsmh::Perception in{};
    in.ego_speed_mps = static_cast<fsmh::real_t>(e.vx[i]);
    in.ego_accel_mps2 = static_cast<fsmh::real_t>((e.vx[i] - e.vx[prev]) * rate_);
    in.ego_lat_pos_m = static_cast<fsmh::real_t>(e.y[i]);
    in.ego_lat_speed_mps = static_cast<fsmh::real_t>(e.vy[i]);
    // Sensor model: a target beyond the sensor's range is not reported. The
    // default range (500 m) exceeds every distance at which a metric can be
    // non-zero in these scenarios, so `ideal` still matches the reference.
    in.target_present = (std::fabs(o.x[i] - e.x[i]) <= config_.sensor_range_m) ? 1U : 0U;
    in.target_rel_x_m = static_cast<fsmh::real_t>(o.x[i] - e.x[i]);
    in.target_rel_y_m = static_cast<fsmh::real_t>(o.y[i] - e.y[i]);
    in.target_speed_mps = static_cast<fsmh::real_t>(o.vx[i]);
    in.target_lat_speed_mps = static_cast<fsmh::real_t>(o.vy[i]);
    in.target_length_m = static_cast<fsmh::real_t>(o.length_m);
    in.target_width_m = static_cast<fsmh::real_t>(o.width_m);
    in.left_lane_free = 1U;
    in.right_lane_free = 1U;
    in_ = in;
}

void CaseRunner::record(std::size_t i, std::int32_t target, bool called, const fsmh::Command& cmd, bool overlap) {
    if (trace_ == nullptr) {
        return;
    }
    const Track& e = w_.ego;
    const Track& o = w_.others[(target >= 0) ? static_cast<std::size_t>(target) : 0U];
    TraceRow row{};
    row.index = static_cast<std::int32_t>(i);
    row.time_s = static_cast<double>(i) / rate_;
    row.time_from_cutin_s = (static_cast<double>(i) - static_cast<double>(w_.n_preroll)) / rate_;
    row.ego_x_m = e.x[i];
    row.ego_y_m = e.y[i];
    row.ego_vx_mps = e.vx[i];
    row.ego_vy_mps = e.vy[i];
    row.ego_ax_mps2 = (e.vx[i + 1] - e.vx[i]) * rate_;
    row.ego_ay_mps2 = w_.ego_ay[i + 1];
    row.cut_x_m = o.x[i];
    row.cut_y_m = o.y[i];
    row.cut_vx_mps = o.vx[i];
    row.cut_vy_mps = o.vy[i];
    row.perception = called ? in_ : fsmh::Perception{};
    row.command = cmd;
    row.overlap = overlap;
    row.called = called;
    row.target = target;
    trace_->push_back(row);
}

void CaseRunner::apply(const fsmh::Command& cmd) {
    if (done_) {
        return;
    }
    const std::size_t i = i_;
    const double rate = rate_;
    Track& e = w_.ego;
    const Track& o = w_.others[static_cast<std::size_t>(target_)];
    CaseResult& r = r_;
    r.faults_seen = static_cast<std::uint16_t>(r.faults_seen | cmd.faults);
    const bool intervening = (cmd.phase != fsmh::Phase::nominal);
    const auto idx = static_cast<std::int32_t>(i);
    if (r.first_control_step < 0) {
        r.first_control_step = idx;
    }
    if (intervening && (r.react_step < 0)) {
        r.react_step = idx;
    }

    // Telemetry of the metrics (max_pfs / max_cfs per model, see README); the
    // regulation's rule-based models have none (the reference writes PFS/CFS for the FSM only).
    switch (config_.model) {
        case fsmh::Model::fsm:
            r.max_pfs = std::max(r.max_pfs, static_cast<double>(cmd.why.pfs.value));
            r.max_cfs = std::max(r.max_cfs, static_cast<double>(cmd.why.cfs.value));
            break;
        case fsmh::Model::fsm_lc:
            r.max_pfs = std::max(r.max_pfs, static_cast<double>(cmd.why.pfs_lc.value));
            r.max_cfs = std::max(r.max_cfs, static_cast<double>(cmd.why.cfs_lc.value));
            break;
        case fsmh::Model::fsm_h:
            r.max_pfs = std::max(r.max_pfs, static_cast<double>(cmd.why.pfs.value));
            r.max_cfs = std::max(r.max_cfs, static_cast<double>(cmd.why.cfs_lc.value));
            break;
        default:
            break;
    }
    r.min_brake_ax = std::min(r.min_brake_ax, static_cast<double>(cmd.ax_mps2));
    if (cmd.phase == fsmh::Phase::evasive && cmd.why.cfs_lc.value > fsmh::R(0.0)) {
        r.cfs_lc_steered = true;
    }
    if (cmd.phase == fsmh::Phase::evasive && !r.steered) {
        r.steered = true;
        r.switch_step = idx;
        const double gap = (std::fabs(o.x[i] - e.x[i]) - e.length_m / 2.0) - o.length_m / 2.0;
        const double du = e.vx[i] - o.vx[i];
        r.switch_ttc = (du > 0.0) ? gap / du : std::numeric_limits<double>::infinity();
    }

    // Ego speed for i+1 (docs/reference-simulation.md "The closed loop", step 2).
    const double v = e.vx[i];
    double v_next;
    if (!intervening && !ego_reacted_) {
        // Follow the profile speed, limited to +-1 m/s^2 (the reference's min/max form).
        v_next = std::max(std::min(e.vx[i + 1], v + 1.0 / rate), v - 1.0 / rate);
    } else if (!intervening) {
        v_next = v;  // reacted before: hold, no re-acceleration
    } else {
        v_next = std::max(v + static_cast<double>(cmd.ax_mps2) / rate, 0.0);
    }
    ego_reacted_ = ego_reacted_ || intervening;
    e.vx[i + 1] = v_next;

    // Lateral: commanded a_y, optionally rate-limited by the lateral jerk limit.
    const double ay_cmd = static_cast<double>(cmd.ay_mps2);
    const double ay = (config_.lat_actuation == LatActuation::limited)
                          ? w_.ego_ay[i] + clampd(ay_cmd - w_.ego_ay[i], -jerk_step_, jerk_step_)
                          : ay_cmd;
    w_.ego_ay[i + 1] = ay;
    e.vy[i + 1] = e.vy[i] + ay / rate;

    // Step 3: positions for i+1.
    e.x[i + 1] = e.x[i] + e.vx[i + 1] / rate;
    e.y[i + 1] = e.y[i] + e.vy[i + 1] / rate;

    // Step 4: collision with the vehicle reacted to, on the positions at index i.
    const bool overlap = footprints_overlap(e.x[i] - o.x[i], e.y[i] - o.y[i], e.length_m, e.width_m, o.length_m,
                                            o.width_m);
    if (overlap && !r.crash) {
        r.crash = true;
        r.crash_step = idx;
        r.crash_with = target_;
        r.crash_type = (e.x[i] > o.x[i]) ? 1 : 2;
        r.impact_speed_ego = e.vx[i];
        r.impact_speed_rel = e.vx[i] - o.vx[i];
    }
    record(i, target_, true, cmd, overlap);
    last_cmd_ = cmd;
    has_last_ = true;
    ++calls_;
    r.end_step = idx;
    if (!rules_->after_tick(i, target_, w_, cmd, r)) {
        done_ = true;
        return;
    }
    ++i_;
    run_to_next_call();
}

bool CaseRunner::inert() const {
    if (!has_last_ || done_ || config_.scenario != ScenarioKind::cut_in || target_ != 0) {
        return false;
    }
    const fsmh::Command& c = last_cmd_;
    const bool zero = (c.phase == fsmh::Phase::nominal) && (c.faults == 0U) &&
                      !(c.ax_mps2 < fsmh::R(0.0)) && !(c.ax_mps2 > fsmh::R(0.0)) &&
                      !(c.ay_mps2 < fsmh::R(0.0)) && !(c.ay_mps2 > fsmh::R(0.0));
    const std::size_t i = i_;
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    const bool still = is_zero(e.vy[i]) && is_zero(w_.ego_ay[i]);
    if (!zero || !still) {
        return false;
    }
    const double ahead_gap = (e.x[i] - o.x[i]) - e.length_m;   // > 0: ego fully ahead
    const double behind_gap = (o.x[i] - e.x[i]) - e.length_m;  // > 0: ego fully behind
    const double v = e.vx[i];
    const double u = o.vx[i];
    // (a) Ahead and not slower: the gate's "ego ahead" early-out holds for ever,
    // so every metric is 0 and every model nominal.
    if (ahead_gap > 0.0 && v >= u) {
        return true;
    }
    // (b) Behind, not faster: the gap never shrinks, CFS/CFS-LC are 0 (du <= 0),
    // and PFS/PFS-LC stay 0 if they are 0 now with a margin (S is constant: both
    // speeds are constant while nominal). Only the fuzzy models are covered.
    const bool fuzzy = (config_.model == fsmh::Model::fsm) || (config_.model == fsmh::Model::fsm_lc) ||
                       (config_.model == fsmh::Model::fsm_h);
    if (fuzzy && behind_gap > 0.0 && v <= u) {
        // Distances from the world (the wire does not carry Metric::dist_m); a
        // 2 cm margin covers the wire's 0.01 m resolution of S.
        constexpr double kMargin_m = 0.02;
        const double pfs_gap_margin = static_cast<double>(fsmh::Params{}.pfs_gap_margin_m);
        auto safe = [&](const fsmh::Metric& m, double dist) {
            return m.branch == fsmh::Branch::not_evaluated ||
                   (m.branch == fsmh::Branch::safe && dist - static_cast<double>(m.safe_dist_m) > kMargin_m);
        };
        auto zero_metric = [](const fsmh::Metric& m) {
            return !(m.value > fsmh::R(0.0)) && !(m.value < fsmh::R(0.0));
        };
        return safe(c.why.pfs, behind_gap - pfs_gap_margin) && safe(c.why.pfs_lc, behind_gap) &&
               zero_metric(c.why.cfs) && zero_metric(c.why.cfs_lc);
    }
    return false;
}

void CaseRunner::fast_forward() {
    fsmh::Command nominal{};
    nominal.phase = fsmh::Phase::nominal;
    while (!done_) {
        apply(nominal);
    }
}

CaseResult CaseRunner::finish() {
    CaseResult& r = r_;
    r.pfs_only = (r.react_step >= 0) && !r.steered && !r.crash;
    if (r.has_min_ttc) {
        // min_ttc over all samples (docs/reference-simulation.md "Outputs per case"): np.nanmin.
        const Track& e = w_.ego;
        const Track& o = w_.others[0];
        double min_ttc = std::numeric_limits<double>::quiet_NaN();
        for (std::size_t k = 0; k < w_.n_samples; ++k) {
            const double t = ttc_sample(o.x[k], e.x[k], o.y[k], e.y[k], e.vx[k], o.vx[k], o.vy[k], e.length_m,
                                        e.width_m);
            if (!std::isnan(t) && (std::isnan(min_ttc) || t < min_ttc)) {
                min_ttc = t;
            }
        }
        r.min_ttc = min_ttc;
    }
    return r;
}

CaseResult run_case(const CaseSpec& spec, const SimConfig& config, Transport& transport,
                    std::vector<TraceRow>* trace) {
    CaseRunner runner(spec, config, trace);
    transport.begin_case(0, config.model);
    const std::uint8_t active = 1U;
    while (!runner.done()) {
        fsmh::Command cmd{};
        const std::int32_t tick = runner.tick();
        if (!transport.exchange(1, &active, &tick, &runner.perception(), &cmd)) {
            CaseResult failed;
            failed.ok = false;
            return failed;
        }
        runner.apply(cmd);
        if (config.fast_forward && trace == nullptr && runner.inert()) {
            runner.fast_forward();
        }
    }
    return runner.finish();
}

CaseResult run_case_ideal(const CaseSpec& spec, const SimConfig& config, std::vector<TraceRow>* trace) {
    IdealTransport transport(config, 1);
    return run_case(spec, config, transport, trace);
}

}  // namespace fsmh_sim
