// fsmh-sim — the cut-out scenario (docs/reference-simulation.md "The cut-out"): the
// lead changes lanes away from the ego and reveals a stopped vehicle.
#include <cmath>

#include "fsmh_sim/geometry.hpp"
#include "fsmh_sim/scenario.hpp"
#include "scenario_jrc_distance.hpp"

namespace fsmh_sim {

double jrc_initial_distance_m(fsmh::Model model, double v) {
    switch (model) {
        case fsmh::Model::cc_driver:
        case fsmh::Model::reg157:
            return 2.0 * v;
        case fsmh::Model::rss: {
            const double rho = 0.75;
            const double a_acc = 3.0;
            const double b = 6.0;
            const double after = v + rho * a_acc;
            const double lead_after = std::fmax(v - rho * b, 0.0);
            return (((v * rho + a_acc * (rho * rho) / 2.0) + after * after / (2.0 * b)) +
                    -(lead_after * lead_after) / (2.0 * b)) +
                   1.0 / 2.0 * b * (rho * rho);
        }
        default:
            break;
    }
    // FSM (and FSM-LC, FSM-H): u tau + u^2/(2 b_comf) - u^2/(2 b_lead) + margin_safe + margin.
    const double sq = v * v;
    return (((v * 0.75 + sq / (2.0 * 4.0)) - sq / (2.0 * 7.0)) + 2.0) + 2.0;
}

namespace {

constexpr double kLength_m = 4.3;
constexpr double kWidth_m = 1.9;
constexpr double kStoppedLength_m = 5.0;  // the reference never overwrites the stopped car's default length
constexpr double kHorizon_s = 35.0;
constexpr double kLaneOffset_m = 4.0;      // the cut-out profile is built at y = 4 and shifted back by 4
constexpr double kWanderingZone_m = -0.375;

constexpr std::int32_t kCutOut = 0;
constexpr std::int32_t kStopped = 1;

class CutOutRules final : public ScenarioRules {
public:
    ScenarioKind kind() const override { return ScenarioKind::cut_out; }

    const std::vector<CaseColumn>& columns() const override {
        static const std::vector<CaseColumn> kColumns = {{"velocity", "--velocity", "km/h", &CaseSpec::velocity_kmh},
                                                         {"front_distance", "--front-distance", "m", &CaseSpec::front_distance_m},
                                                         {"lateral_velocities", "--lateral-velocity", "m/s", &CaseSpec::lateral_velocity_mps}};
        return kColumns;
    }

    const std::vector<CaseColumn>& optional_columns() const override {
        static const std::vector<CaseColumn> kOptional = {
            {"initial_distance", "--initial-distance", "m", &CaseSpec::initial_distance_m}};
        return kOptional;
    }

    std::string check_case(const CaseSpec& s) const override {
        if (!std::isnan(s.initial_distance_m) && !(s.initial_distance_m >= 0.0 && s.initial_distance_m <= 900.0)) {
            return "initial_distance out of range [0, 900] m";
        }
        if (!(s.velocity_kmh > 0.0) || s.velocity_kmh > 360.0 || !(s.front_distance_m >= 0.0) ||
            s.front_distance_m > 900.0 || !(s.lateral_velocity_mps < 0.0) || s.lateral_velocity_mps < -20.0) {
            return "values out of range (velocity in (0, 360], front_distance in [0, 900], lateral_velocities in "
                   "[-20, 0))";
        }
        return "";
    }

    const char* vehicle_name(std::int32_t k) const override {
        return (k == kCutOut) ? "cut_out" : ((k == kStopped) ? "stopped" : "?");
    }

    void build(const CaseSpec& spec, const SimConfig& config, World& w, CaseResult& r) const override {
        const double rate = static_cast<double>(config.rate_hz);
        const auto n = static_cast<std::size_t>(std::lround(kHorizon_s * rate));
        const double v = spec.velocity_kmh / 3.6;
        const double g0 = std::isnan(spec.initial_distance_m) ? jrc_initial_distance_m(config.model, v)
                                                              : spec.initial_distance_m;
        r.initial_distance_m = g0;
        w.n_samples = n;
        w.n_loop = n - 1;
        w.n_others = 2;
        decelerating_profile(w.ego, n, rate, 0.0, 0.0, v, 0.0);
        w.ego.length_m = kLength_m;
        w.ego.width_m = kWidth_m;
        Track& c = w.others[kCutOut];
        lane_change_profile(c, n, rate, g0 + kLength_m, kLaneOffset_m, v, spec.lateral_velocity_mps);
        for (double& y : c.y) {
            y = y - kLaneOffset_m;
        }
        c.length_m = kLength_m;
        c.width_m = kWidth_m;
        Track& s = w.others[kStopped];
        decelerating_profile(s, n, rate, ((g0 + kLength_m) + spec.front_distance_m) + kLength_m, 0.0, 0.0, 0.0);
        s.length_m = kStoppedLength_m;
        s.width_m = kWidth_m;
    }

    std::int32_t before_tick(std::size_t i, World& w, CaseResult& r) const override {
        Track& c = w.others[kCutOut];
        const Track& s = w.others[kStopped];
        // 1. The cut-out vehicle against the stopped one (stopped half first): on overlap it is
        //    frozen from index i on.
        if (!w.frozen[kCutOut] &&
            footprints_overlap(s.x[i] - c.x[i], s.y[i] - c.y[i], s.length_m, s.width_m, c.length_m, c.width_m)) {
            w.frozen[kCutOut] = true;
            r.other_crash = true;
            r.other_crash_step = static_cast<std::int32_t>(i);
            for (std::size_t k = i; k < w.n_samples; ++k) {
                c.vx[k] = 0.0;
                c.vy[k] = 0.0;
                c.x[k] = c.x[i];
                c.y[k] = c.y[i];
            }
        }
        // 2. Whom the ego reacts to: the crashed cut-out vehicle; else the stopped one once the
        //    cut-out has left the wandering zone; else nobody (no call, no collision test).
        if (w.frozen[kCutOut]) {
            return kCutOut;
        }
        if (c.y[i] < kWanderingZone_m) {
            return kStopped;
        }
        return -1;
    }

    bool after_tick(std::size_t i, std::int32_t target, World& w, const fsmh::Command& cmd,
                    CaseResult& r) const override {
        if (target == kCutOut) {
            r.jrc_pfs = 0.0;  // the reference writes 0/0 at every call against the crashed cut-out vehicle
            r.jrc_cfs = 0.0;
        } else if (target == kStopped && !w.recorded_first_call) {
            w.recorded_first_call = true;
            r.jrc_pfs = static_cast<double>(cmd.why.pfs.value);
            r.jrc_cfs = static_cast<double>(cmd.why.cfs.value);
        } else {
            // later calls against the stopped vehicle, or no call: nothing recorded
        }
        // 3. The ego at standstill at index i: frozen, and the run ends.
        Track& e = w.ego;
        if (std::fpclassify(e.vx[i]) == FP_ZERO) {
            for (std::size_t k = i; k < w.n_samples; ++k) {
                e.x[k] = e.x[i];
                e.vx[k] = 0.0;
            }
            return false;
        }
        return true;
    }

    bool has_min_ttc() const override { return false; }
};

}  // namespace

const ScenarioRules& cut_out_rules() {
    static const CutOutRules kRules;
    return kRules;
}

}  // namespace fsmh_sim
