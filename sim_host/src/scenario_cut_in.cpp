// fsmh-sim — the cut-in scenario (docs/reference-simulation.md "Constants",
// "Initial state", "The cut-in's trajectory", "The closed loop"): the high- and
// the low-speed grids run the same case body.
#include <cmath>

#include "fsmh_sim/scenario.hpp"
#include "scenario_cut_in_world.hpp"

namespace fsmh_sim {

namespace {

// "Constants": both vehicles 4.3 m x 1.9 m. Main horizon 35 s (350 samples at
// 10 Hz); cut-in lane offset 1.6 + 1.9 = 3.5 m, which is also its lateral travel
// (35.0 // w at 10 Hz); pre-roll lateral ramp 1.5 m/s^2 (0.15 per 0.1 s).
constexpr double kVehicleLength_m = 4.3;
constexpr double kVehicleWidth_m = 1.9;
constexpr double kHorizon_s = 35.0;
constexpr double kLateralTravel_m = 3.5;
constexpr double kPrerollRamp_mps2 = 1.5;

}  // namespace

bool cut_in_after_tick(std::size_t i, std::int32_t target, const fsmh::Command& cmd, CaseResult& r) {
    if ((target >= 0) && (cmd.why.rule.large_ttc != 0U)) {
        r.large_ttc_step = static_cast<std::int32_t>(i);
        return false;
    }
    return true;
}

std::string check_cut_in_case(const CaseSpec& s) {
    if (!(s.ego_kmh > 0.0) || !(s.cutin_kmh >= 0.0) || !(s.long_dist_m >= 0.0) || !(s.lat_vel_mps >= 0.0) ||
        s.ego_kmh > 360.0 || s.cutin_kmh > 360.0 || s.long_dist_m > 900.0 || s.lat_vel_mps > 20.0) {
        return "values out of range (ego_kmh in (0, 360], cutin_kmh in [0, 360], long_dist in [0, 900], "
               "lat_vel in [0, 20])";
    }
    return "";
}

void build_cut_in_world(const CaseSpec& spec, const SimConfig& config, World& w) {
    const double rate = static_cast<double>(config.rate_hz);
    const double u_e = spec.ego_kmh / 3.6;
    const double u_c = spec.cutin_kmh / 3.6;
    const double lat_w = spec.lat_vel_mps;
    const auto n_main = static_cast<std::size_t>(std::lround(kHorizon_s * rate));
    const double ramp_step = kPrerollRamp_mps2 / rate;
    // numpy.arange(0, -w, -0.15) has ceil((stop - start)/step) elements: with
    // the division rounded first (0.9/0.15 is exactly 6.0 in double: 6 samples).
    const std::size_t n_pre = (lat_w > 0.0) ? static_cast<std::size_t>(std::ceil((-lat_w - 0.0) / (-ramp_step))) : 0U;
    const double m_lat = (lat_w > 0.0) ? (python_floor_div(kLateralTravel_m * rate, lat_w) + 1.0) : 0.0;
    const std::size_t n = n_pre + 1 + n_main;
    w.n_samples = n;
    w.n_loop = n - 1;  // the last sample is never a loop index
    w.n_preroll = n_pre;
    w.n_others = 1;

    // The cut-in's open-loop trajectory, pre-roll first. Positions are p0 + offsets whose
    // running sums are shared by every case with the same speed and pre-roll (PositionMemo).
    Track& c = w.others[0];
    c.length_m = kVehicleLength_m;
    c.width_m = kVehicleWidth_m;
    c.vx.assign(n, u_c);
    c.vy.resize(n);
    c.x.resize(n);
    c.y.resize(n);
    const double p0_x = spec.long_dist_m + kVehicleLength_m;
    const std::vector<double>& off_cx = w.memo.constant_speed(u_c, n_pre, n, rate);
    for (std::size_t k = 0; k < n; ++k) {
        c.x[k] = off_cx[k] + p0_x;
    }
    const double p0_y = 1.6 + 1.9;
    const std::vector<double>& off_cy = w.memo.lateral_preroll(n_pre, ramp_step, rate);
    for (std::size_t k = 0; k < n_pre; ++k) {
        c.vy[k] = static_cast<double>(k) * (-ramp_step);
        c.y[k] = p0_y + off_cy[k];
    }
    c.vy[n_pre] = -lat_w;
    c.y[n_pre] = p0_y;
    // Main part: the running sum of -w over the first m samples, then constant (adding 0 to
    // the running sum leaves it, so the position stays that of the last moving sample).
    double running = 0.0;
    std::size_t j = 0;
    for (; j < n_main && static_cast<double>(j) < m_lat; ++j) {
        const std::size_t k = n_pre + 1 + j;
        c.vy[k] = -lat_w;
        running += -lat_w;
        c.y[k] = running / rate + p0_y;
    }
    const double y_rest = running / rate + p0_y;
    for (; j < n_main; ++j) {
        const std::size_t k = n_pre + 1 + j;
        c.vy[k] = 0.0;
        c.y[k] = y_rest;
    }

    // The ego: the same pre-roll at constant u_e, ending at x = 0 at index n_pre.
    Track& e = w.ego;
    e.length_m = kVehicleLength_m;
    e.width_m = kVehicleWidth_m;
    e.vx.assign(n, u_e);
    e.vy.assign(n, 0.0);
    e.x.resize(n);
    const std::vector<double>& off_ex = w.memo.constant_speed(u_e, n_pre, n, rate);
    for (std::size_t k = 0; k < n; ++k) {
        e.x[k] = off_ex[k] + 0.0;
    }
    e.y.assign(n, 0.0);
}

namespace {

class CutInRules final : public ScenarioRules {
public:
    ScenarioKind kind() const override { return ScenarioKind::cut_in; }

    const std::vector<CaseColumn>& columns() const override {
        static const std::vector<CaseColumn> kColumns = {{"ego_kmh", "--ego", "km/h", &CaseSpec::ego_kmh},
                                                         {"cutin_kmh", "--cutin", "km/h", &CaseSpec::cutin_kmh},
                                                         {"long_dist", "--dist", "m", &CaseSpec::long_dist_m},
                                                         {"lat_vel", "--lat", "m/s", &CaseSpec::lat_vel_mps}};
        return kColumns;
    }

    std::string check_case(const CaseSpec& s) const override { return check_cut_in_case(s); }

    const char* vehicle_name(std::int32_t k) const override { return (k == 0) ? "cut_in" : "?"; }

    void build(const CaseSpec& spec, const SimConfig& config, World& w, CaseResult& /*result*/) const override {
        build_cut_in_world(spec, config, w);
    }

    std::int32_t before_tick(std::size_t /*i*/, World& /*w*/, CaseResult& /*r*/) const override {
        return 0;  // every index: the ego's check against the cut-in
    }

    bool after_tick(std::size_t i, std::int32_t target, World& /*w*/, const fsmh::Command& cmd,
                    CaseResult& r) const override {
        return cut_in_after_tick(i, target, cmd, r);
    }

    bool has_min_ttc() const override { return true; }
};

}  // namespace

const ScenarioRules& cut_in_rules() {
    static const CutInRules kRules;
    return kRules;
}

}  // namespace fsmh_sim
