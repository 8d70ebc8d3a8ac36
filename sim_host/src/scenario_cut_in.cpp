// fsmh-sim — the cut-in scenario (docs/reference-simulation.md "Constants",
// "Initial state", "The cut-in's trajectory", "The closed loop"): the high- and
// the low-speed grids run the same case body.
#include <algorithm>
#include <cmath>
#include <cstddef>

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

namespace {

/// Samples [from, to) of the cut-in world (build_cut_in_world), in order, with the reference's
/// profile values: the car at constant speed with its pre-roll lateral ramp, then -lat_w for
/// m_lat samples as a running sum, then at rest in the ego's lane (adding 0 to the running sum
/// leaves it); the ego at constant speed on its lane centre. Positions are p0 + memoised offsets
/// (PositionMemo), added in the reference's order.
void fill_cut_in_samples(World& w, std::size_t from, std::size_t to) {
    // One loop per array and piece of the profile (constants, positions, then the car's lateral
    // motion piece by piece), so that the compiler can vectorise them.
    DeferredFill& f = w.deferred;
    Track& c = w.others[0];
    Track& e = w.ego;
    const auto first = static_cast<std::ptrdiff_t>(from);
    const auto last = static_cast<std::ptrdiff_t>(to);
    std::fill(c.vx.begin() + first, c.vx.begin() + last, f.car_speed_mps);
    std::fill(e.vx.begin() + first, e.vx.begin() + last, f.ego_speed_mps);
    std::fill(e.vy.begin() + first, e.vy.begin() + last, 0.0);
    std::fill(e.y.begin() + first, e.y.begin() + last, 0.0);
    std::fill(w.ego_ay.begin() + first, w.ego_ay.begin() + last, 0.0);
    const double* off_cx = f.car_x_offsets;
    const double* off_ex = f.ego_x_offsets;
    for (std::size_t k = from; k < to; ++k) {
        c.x[k] = off_cx[k] + f.car_x0_m;
        e.x[k] = off_ex[k] + 0.0;
    }
    const std::size_t n_pre = w.n_preroll;
    const double* off_cy_pre = f.car_y_preroll_offsets;
    std::size_t k = from;
    for (; k < to && k < n_pre; ++k) {
        c.vy[k] = static_cast<double>(k) * (-f.ramp_step_mps);
        c.y[k] = f.car_y0_m + off_cy_pre[k];
    }
    if (k < to && k == n_pre) {
        c.vy[k] = -f.car_lat_speed_mps;
        c.y[k] = f.car_y0_m;
        ++k;
    }
    double running = f.car_lat_running;
    for (; k < to && static_cast<double>(k - n_pre - 1U) < f.lateral_samples; ++k) {
        c.vy[k] = -f.car_lat_speed_mps;
        running += -f.car_lat_speed_mps;
        c.y[k] = running / f.rate_hz + f.car_y0_m;
    }
    const double y_rest = running / f.rate_hz + f.car_y0_m;
    for (; k < to; ++k) {
        c.vy[k] = 0.0;
        c.y[k] = y_rest;
    }
    f.car_lat_running = running;
}

void resize_track(Track& t, std::size_t n) {
    t.x.resize(n);
    t.y.resize(n);
    t.vx.resize(n);
    t.vy.resize(n);
}

}  // namespace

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

    // The cut-in's open-loop trajectory, pre-roll first, and the ego's. Positions are p0 + offsets
    // whose running sums are shared by every case with the same speed and pre-roll (PositionMemo).
    // Only the last sample is written now; the others are written as the loop reaches them
    // (World::ensure), with the same values.
    Track& c = w.others[0];
    c.length_m = kVehicleLength_m;
    c.width_m = kVehicleWidth_m;
    Track& e = w.ego;
    e.length_m = kVehicleLength_m;
    e.width_m = kVehicleWidth_m;
    resize_track(c, n);
    resize_track(e, n);
    w.ego_ay.resize(n);
    DeferredFill& f = w.deferred;
    f.fill = &fill_cut_in_samples;
    f.ego_speed_mps = u_e;
    f.car_speed_mps = u_c;
    f.car_lat_speed_mps = lat_w;
    f.car_x0_m = spec.long_dist_m + kVehicleLength_m;
    f.car_y0_m = 1.6 + 1.9;
    f.ramp_step_mps = ramp_step;
    f.lateral_samples = m_lat;
    f.rate_hz = rate;
    f.car_lat_running = 0.0;
    f.car_x_offsets = w.memo.constant_speed(u_c, n_pre, n, rate);
    f.car_y_preroll_offsets = w.memo.lateral_preroll(n_pre, ramp_step, rate);
    f.ego_x_offsets = w.memo.constant_speed(u_e, n_pre, n, rate);
    w.filled = 0U;
    // The last sample now (the loop reads the ego's speed there at index 0, Python's v[-1], and the
    // braking tail the car's final lateral position), by the same fill: from the running sum of the
    // main samples before it (n_main >= 35, so the last sample is a main-part one), which the fill
    // continues by the last one's term; the loop's fill then starts from 0 again.
    const std::size_t last = n - 1U;
    for (std::size_t j = 0; j + 1U < n_main && static_cast<double>(j) < m_lat; ++j) {
        f.car_lat_running += -lat_w;
    }
    fill_cut_in_samples(w, last, n);
    f.car_lat_running = 0.0;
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
