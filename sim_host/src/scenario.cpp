// fsmh-sim — the cut-in scenario (docs/reference-simulation.md, every step cited inline).
#include "fsmh_sim/scenario.hpp"

#include "fsmh_sim/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fsmh_sim {

namespace {

// docs/reference-simulation.md "Constants": both vehicles 4.3 m x 1.9 m.
constexpr double kVehicleLength_m = 4.3;
constexpr double kVehicleWidth_m = 1.9;
// Main horizon 35 s (350 samples at 10 Hz); cut-in lane offset 1.6 + 1.9 = 3.5 m;
// lateral travel 3.5 m (35.0 // w at 10 Hz); pre-roll lateral ramp 1.5 m/s^2 (0.15 per 0.1 s).
constexpr double kHorizon_s = 35.0;
constexpr double kLateralTravel_m = 3.5;
constexpr double kPrerollRamp_mps2 = 1.5;

double clampd(double v, double lo, double hi) { return std::max(lo, std::min(v, hi)); }

/// Exact zero test without -Wfloat-equal noise (the reference compares with 0 exactly).
bool is_zero(double v) { return std::fpclassify(v) == FP_ZERO; }

/// Positions per docs/reference-simulation.md: pre-roll summed backwards from p0 (sample k is
/// p0 + sum_{j=k}^{n-1} (-v_j/rate)), then p0 itself, then the main profile as
/// the running sum of speed, divided by the rate, plus p0 (sample 0 is p0 + v/rate).
void fill_positions(const std::vector<double>& v, std::size_t n_pre, double p0, double rate,
                    std::vector<double>& pos) {
    pos.assign(v.size(), 0.0);
    double back = 0.0;
    for (std::size_t k = n_pre; k-- > 0;) {
        back += -v[k] / rate;
        pos[k] = p0 + back;
    }
    pos[n_pre] = p0;
    double running = 0.0;
    for (std::size_t k = n_pre + 1; k < v.size(); ++k) {
        running += v[k];
        pos[k] = running / rate + p0;
    }
}

}  // namespace

const char* param_set_name(ParamSet set) { return (set == ParamSet::jrc) ? "jrc" : "paper"; }

const char* lat_completion_name(const SimConfig& config) {
    return (config.lat_completion_latched != 0U) ? "latched" : "reevaluated";
}

fsmh::Params params_for_set(const SimConfig& config) {
    fsmh::Params p = (config.param_set == ParamSet::jrc) ? fsmh::params_jrc() : fsmh::params_paper();
    p.dt_s = static_cast<fsmh::real_t>(1.0 / static_cast<double>(config.rate_hz));
    p.lat_completion_latched = config.lat_completion_latched;
    return p;
}

fsmh::Params params_for(const SimConfig& config, fsmh::Model model) {
    return fsmh::params_for_model(params_for_set(config), model);
}

fsmh::Params params_for(const SimConfig& config) { return params_for(config, config.model); }

IdealTransport::IdealTransport(const SimConfig& config, std::size_t slots) : states_(slots) {
    for (int m = 0; m < 3; ++m) {
        (void)fsmh::prepare(params_for(config, static_cast<fsmh::Model>(m)), setups_[m]);
    }
    for (auto& st : states_) {
        fsmh::reset(st, fsmh::Model::fsm);
    }
}

void IdealTransport::begin_case(std::size_t slot, fsmh::Model model) { fsmh::reset(states_[slot], model); }

bool IdealTransport::exchange(std::size_t count, const std::uint8_t* active, const std::int32_t* /*tick*/,
                              const fsmh::Perception* in, fsmh::Command* out) {
    for (std::size_t k = 0; k < count; ++k) {
        if (active[k] != 0U) {
            out[k] = fsmh::step(setups_[static_cast<int>(states_[k].model)], in[k], states_[k]);
        }
    }
    return true;
}

double python_floor_div(double a, double b) {
    // CPython float_floor_div: fmod-based, then floor with the 0.5 correction.
    double mod = std::fmod(a, b);
    double div = (a - mod) / b;
    if (!is_zero(mod)) {
        if ((b < 0.0) != (mod < 0.0)) {
            mod += b;
            div -= 1.0;
        }
    }
    double floordiv;
    if (!is_zero(div)) {
        floordiv = std::floor(div);
        if (div - floordiv > 0.5) {
            floordiv += 1.0;
        }
    } else {
        floordiv = std::copysign(0.0, a / b);
    }
    return floordiv;
}

CaseRunner::CaseRunner(const CaseSpec& spec, const SimConfig& config, std::vector<TraceRow>* trace)
    : config_(config), trace_(trace) {
    rate_ = static_cast<double>(config.rate_hz);
    const fsmh::Params params = params_for(config);
    u_e_ = spec.ego_kmh / 3.6;
    const double u_c = spec.cutin_kmh / 3.6;
    const double w = spec.lat_vel_mps;

    // --- The cut-in's open-loop trajectory (docs/reference-simulation.md "The cut-in's trajectory").
    const std::size_t n_main = static_cast<std::size_t>(std::lround(kHorizon_s * rate_));
    const double ramp_step = kPrerollRamp_mps2 / rate_;
    // numpy.arange(0, -w, -0.15) has ceil((stop - start)/step) elements: with
    // the division rounded first (0.9/0.15 is exactly 6.0 in double: 6 samples).
    n_pre_ = (w > 0.0) ? static_cast<std::size_t>(std::ceil((-w - 0.0) / (-ramp_step))) : 0U;
    const double m_lat = (w > 0.0) ? (python_floor_div(kLateralTravel_m * rate_, w) + 1.0) : 0.0;
    n_ = n_pre_ + 1 + n_main;

    cut_vx_.assign(n_, u_c);
    cut_vy_.assign(n_, 0.0);
    for (std::size_t k = 0; k < n_pre_; ++k) {
        cut_vy_[k] = static_cast<double>(k) * (-ramp_step);
    }
    cut_vy_[n_pre_] = -w;
    for (std::size_t j = 0; j < n_main; ++j) {
        cut_vy_[n_pre_ + 1 + j] = (static_cast<double>(j) < m_lat) ? -w : 0.0;
    }
    fill_positions(cut_vx_, n_pre_, spec.long_dist_m + kVehicleLength_m, rate_, cut_x_);
    fill_positions(cut_vy_, n_pre_, 1.6 + 1.9, rate_, cut_y_);

    // --- The ego: same pre-roll at constant u_e, ending at x = 0 at index n_pre.
    ego_vx_.assign(n_, u_e_);
    ego_vy_.assign(n_, 0.0);
    fill_positions(ego_vx_, n_pre_, 0.0, rate_, ego_x_);
    ego_y_.assign(n_, 0.0);
    ego_ay_.assign(n_, 0.0);

    r_.n_preroll = static_cast<std::int32_t>(n_pre_);
    r_.n_samples = static_cast<std::int32_t>(n_);
    jerk_step_ = static_cast<double>(params.lat_jerk_mps3) / rate_;
    lat_stop_speed_mps_ = static_cast<double>(params.lat_stop_speed_mps);
    if (trace_ != nullptr) {
        trace_->clear();
        trace_->reserve(n_);
    }
    make_perception();
}

void CaseRunner::make_perception() {
    const std::size_t i = i_;
    const std::size_t prev = (i == 0) ? (n_ - 1) : (i - 1);  // Python v[-1] at i = 0
    fsmh::Perception in{};
    in.ego_speed_mps = static_cast<fsmh::real_t>(ego_vx_[i]);
    in.ego_accel_mps2 = static_cast<fsmh::real_t>((ego_vx_[i] - ego_vx_[prev]) * rate_);
    in.ego_lat_pos_m = static_cast<fsmh::real_t>(ego_y_[i]);
    in.ego_lat_speed_mps = static_cast<fsmh::real_t>(ego_vy_[i]);
    // Sensor model: a target beyond the sensor's range is not reported. The
    // default range (500 m) exceeds every distance at which a metric can be
    // non-zero in these scenarios, so `ideal` still matches the reference.
    in.target_present = (std::fabs(cut_x_[i] - ego_x_[i]) <= config_.sensor_range_m) ? 1U : 0U;
    in.target_rel_x_m = static_cast<fsmh::real_t>(cut_x_[i] - ego_x_[i]);
    in.target_rel_y_m = static_cast<fsmh::real_t>(cut_y_[i] - ego_y_[i]);
    in.target_speed_mps = static_cast<fsmh::real_t>(cut_vx_[i]);
    in.target_lat_speed_mps = static_cast<fsmh::real_t>(cut_vy_[i]);
    in.target_length_m = static_cast<fsmh::real_t>(kVehicleLength_m);
    in.target_width_m = static_cast<fsmh::real_t>(kVehicleWidth_m);
    in.left_lane_free = 1U;
    in.right_lane_free = 1U;
    in_ = in;
}

void CaseRunner::apply(const fsmh::Command& cmd) {
    const std::size_t i = i_;
    const double rate = rate_;
    const double half_len = kVehicleLength_m / 2.0;
    CaseResult& r = r_;
    r.faults_seen = static_cast<std::uint16_t>(r.faults_seen | cmd.faults);
    const bool intervening = (cmd.phase != fsmh::Phase::nominal);
    const std::int32_t idx = static_cast<std::int32_t>(i);
    if (intervening && (r.react_step < 0)) {
        r.react_step = idx;
    }

    // Telemetry of the metrics (max_pfs / max_cfs per model, see README).
    if (config_.model == fsmh::Model::fsm_lc) {
        r.max_pfs = std::max(r.max_pfs, static_cast<double>(cmd.why.pfs_lc.value));
    } else {
        r.max_pfs = std::max(r.max_pfs, static_cast<double>(cmd.why.pfs.value));
    }
    if (config_.model == fsmh::Model::fsm) {
        r.max_cfs = std::max(r.max_cfs, static_cast<double>(cmd.why.cfs.value));
    } else {
        r.max_cfs = std::max(r.max_cfs, static_cast<double>(cmd.why.cfs_lc.value));
    }
    r.min_brake_ax = std::min(r.min_brake_ax, static_cast<double>(cmd.ax_mps2));
    if (cmd.phase == fsmh::Phase::evasive && cmd.why.cfs_lc.value > fsmh::R(0.0)) {
        r.cfs_lc_steered = true;
    }
    if (cmd.phase == fsmh::Phase::evasive && !r.steered) {
        r.steered = true;
        r.switch_step = idx;
        const double gap = (std::fabs(cut_x_[i] - ego_x_[i]) - half_len) - half_len;
        const double du = ego_vx_[i] - cut_vx_[i];
        r.switch_ttc = (du > 0.0) ? gap / du : std::numeric_limits<double>::infinity();
    }

    // Lateral chatter (issue 13): sign changes of the commanded a_y within one manoeuvre.
    const double vy_now = ego_vy_[i];
    const bool lateral_rest =
        (std::fabs(vy_now) <= lat_stop_speed_mps_) || ((i > 0) && (vy_now * ego_vy_[i - 1] < 0.0));
    if ((cmd.phase != fsmh::Phase::evasive) || lateral_rest) {
        manoeuvre_ay_sign_ = 0;
        manoeuvre_ay_changes_ = 0;
    }
    if (cmd.phase == fsmh::Phase::evasive) {
        const std::int32_t sign = (cmd.ay_mps2 > fsmh::R(0.0)) ? 1 : ((cmd.ay_mps2 < fsmh::R(0.0)) ? -1 : 0);
        if ((sign != 0) && (manoeuvre_ay_sign_ != 0) && (sign != manoeuvre_ay_sign_)) {
            ++manoeuvre_ay_changes_;
            r.ay_sign_changes_max = std::max(r.ay_sign_changes_max, manoeuvre_ay_changes_);
        }
        manoeuvre_ay_sign_ = (sign != 0) ? sign : manoeuvre_ay_sign_;
    }

    // Ego speed for i+1 (step 2).
    const double v = ego_vx_[i];
    double v_next;
    if (!intervening && !ego_reacted_) {
        // Follow the profile speed (constant u_e), limited to +-1 m/s^2.
        v_next = v + clampd(ego_vx_[i + 1] - v, -1.0 / rate, 1.0 / rate);
    } else if (!intervening) {
        v_next = v;  // reacted before: hold, no re-acceleration
    } else {
        v_next = std::max(v + static_cast<double>(cmd.ax_mps2) / rate, 0.0);
    }
    ego_reacted_ = ego_reacted_ || intervening;
    ego_vx_[i + 1] = v_next;

    // Lateral: commanded a_y, optionally rate-limited by the lateral jerk limit.
    const double ay_cmd = static_cast<double>(cmd.ay_mps2);
    const double ay = (config_.lat_actuation == LatActuation::limited)
                          ? ego_ay_[i] + clampd(ay_cmd - ego_ay_[i], -jerk_step_, jerk_step_)
                          : ay_cmd;
    ego_ay_[i + 1] = ay;
    ego_vy_[i + 1] = ego_vy_[i] + ay / rate;

    // Step 3: positions for i+1.
    ego_x_[i + 1] = ego_x_[i] + ego_vx_[i + 1] / rate;
    ego_y_[i + 1] = ego_y_[i] + ego_vy_[i + 1] / rate;

    // Step 4: collision on the positions at index i.
    const bool overlap = footprints_overlap(ego_x_[i] - cut_x_[i], ego_y_[i] - cut_y_[i], kVehicleLength_m,
                                            kVehicleWidth_m, kVehicleLength_m, kVehicleWidth_m);
    if (overlap && !r.crash) {
        r.crash = true;
        r.crash_step = idx;
        r.crash_type = (ego_x_[i] > cut_x_[i]) ? 1 : 2;
        r.impact_speed_ego = ego_vx_[i];
        r.impact_speed_rel = ego_vx_[i] - cut_vx_[i];
    }
    if (trace_ != nullptr) {
        TraceRow row{};
        row.index = idx;
        row.time_s = static_cast<double>(i) / rate;
        row.time_from_cutin_s = (static_cast<double>(i) - static_cast<double>(n_pre_)) / rate;
        row.ego_x_m = ego_x_[i];
        row.ego_y_m = ego_y_[i];
        row.ego_vx_mps = ego_vx_[i];
        row.ego_vy_mps = ego_vy_[i];
        row.ego_ax_mps2 = (ego_vx_[i + 1] - ego_vx_[i]) * rate;
        row.ego_ay_mps2 = ego_ay_[i + 1];
        row.cut_x_m = cut_x_[i];
        row.cut_y_m = cut_y_[i];
        row.cut_vx_mps = cut_vx_[i];
        row.cut_vy_mps = cut_vy_[i];
        row.perception = in_;
        row.command = cmd;
        row.overlap = overlap;
        trace_->push_back(row);
    }
    last_cmd_ = cmd;
    has_last_ = true;
    ++i_;
    if (!done()) {
        make_perception();
    }
}

bool CaseRunner::inert() const {
    if (!has_last_ || done()) {
        return false;
    }
    const fsmh::Command& c = last_cmd_;
    const bool zero = (c.phase == fsmh::Phase::nominal) && (c.faults == 0U) &&
                      !(c.ax_mps2 < fsmh::R(0.0)) && !(c.ax_mps2 > fsmh::R(0.0)) &&
                      !(c.ay_mps2 < fsmh::R(0.0)) && !(c.ay_mps2 > fsmh::R(0.0));
    const std::size_t i = i_;
    const bool still = (std::fpclassify(ego_vy_[i]) == FP_ZERO) && (std::fpclassify(ego_ay_[i]) == FP_ZERO);
    if (!zero || !still) {
        return false;
    }
    const double ahead_gap = (ego_x_[i] - cut_x_[i]) - kVehicleLength_m;  // > 0: ego fully ahead
    const double behind_gap = (cut_x_[i] - ego_x_[i]) - kVehicleLength_m;  // > 0: ego fully behind
    const double v = ego_vx_[i];
    const double u = cut_vx_[i];
    // (a) Ahead and not slower: the gate's "ego ahead" early-out holds for ever,
    // so every metric is 0 and every model nominal.
    if (ahead_gap > 0.0 && v >= u) {
        return true;
    }
    // (b) Behind, not faster: the gap never shrinks, CFS/CFS-LC are 0 (du <= 0),
    // and PFS/PFS-LC stay 0 if they are 0 now with a margin (S is constant: both
    // speeds are constant while nominal).
    if (behind_gap > 0.0 && v <= u) {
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
    while (!done()) {
        apply(nominal);
    }
}

CaseResult CaseRunner::finish() {
    CaseResult& r = r_;
    r.pfs_only = (r.react_step >= 0) && !r.steered && !r.crash;
    // --- min_ttc over all samples (docs/reference-simulation.md "Outputs per case"): np.nanmin.
    double min_ttc = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t k = 0; k < n_; ++k) {
        const double t = ttc_sample(cut_x_[k], ego_x_[k], cut_y_[k], ego_y_[k], ego_vx_[k], cut_vx_[k], cut_vy_[k],
                                    kVehicleLength_m, kVehicleWidth_m);
        if (!std::isnan(t) && (std::isnan(min_ttc) || t < min_ttc)) {
            min_ttc = t;
        }
    }
    r.min_ttc = min_ttc;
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
