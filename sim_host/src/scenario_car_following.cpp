// fsmh-sim — the car-following scenario (docs/reference-simulation.md
// "Car-following"): the lead brakes with a constant deceleration to a stop.
#include <cmath>

#include "fsmh_sim/scenario.hpp"
#include "scenario_jrc_distance.hpp"

namespace fsmh_sim {

namespace {

constexpr double kLength_m = 4.3;
constexpr double kWidth_m = 1.9;
constexpr double kHorizon_s = 35.0;

class CarFollowingRules final : public ScenarioRules {
public:
    ScenarioKind kind() const override { return ScenarioKind::car_following; }

    const std::vector<CaseColumn>& columns() const override {
        static const std::vector<CaseColumn> kColumns = {{"max_deceleration", "--max-deceleration", "g", &CaseSpec::max_deceleration_g},
                                                         {"velocity", "--velocity", "km/h", &CaseSpec::velocity_kmh}};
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
        if (!(s.velocity_kmh > 0.0) || s.velocity_kmh > 360.0 || !(s.max_deceleration_g >= 0.0) ||
            s.max_deceleration_g > 2.0) {
            return "values out of range (max_deceleration in [0, 2] g, velocity in (0, 360])";
        }
        return "";
    }

    const char* vehicle_name(std::int32_t k) const override { return (k == 0) ? "lead" : "?"; }

    void build(const CaseSpec& spec, const SimConfig& config, World& w, CaseResult& r) const override {
        const double rate = static_cast<double>(config.rate_hz);
        const auto n = static_cast<std::size_t>(std::lround(kHorizon_s * rate));
        const double v = spec.velocity_kmh / 3.6;
        const double g0 = std::isnan(spec.initial_distance_m) ? jrc_initial_distance_m(config.model, v)
                                                              : spec.initial_distance_m;
        r.initial_distance_m = g0;
        w.n_samples = n;
        w.n_loop = n - 1;
        w.n_others = 1;
        decelerating_profile(w.ego, n, rate, 0.0, 0.0, v, 0.0);
        w.ego.length_m = kLength_m;
        w.ego.width_m = kWidth_m;
        // The lead: a pure step of deceleration 9.81 * max_deceleration between samples 0 and 1.
        Track& lead = w.others[0];
        decelerating_profile(lead, n, rate, g0 + kLength_m, 0.0, v, 9.81 * spec.max_deceleration_g);
        lead.length_m = kLength_m;
        lead.width_m = kWidth_m;
    }

    std::int32_t before_tick(std::size_t /*i*/, World& /*w*/, CaseResult& /*r*/) const override { return 0; }

    bool after_tick(std::size_t i, std::int32_t /*target*/, World& w, const fsmh::Command& /*cmd*/,
                    CaseResult& r) const override {
        Track& e = w.ego;
        // The speed-zero stop first, then the crash stop (the reference's order).
        if (std::fpclassify(e.vx[i]) == FP_ZERO) {
            for (std::size_t k = i; k < w.n_samples; ++k) {
                e.x[k] = e.x[i];
                e.vx[k] = 0.0;
            }
            return false;
        }
        if (r.crash) {
            r.speed_difference = e.vx[i] - w.others[0].vx[i];
            return false;
        }
        return true;
    }

    bool has_min_ttc() const override { return false; }
};

}  // namespace

const ScenarioRules& car_following_rules() {
    static const CarFollowingRules kRules;
    return kRules;
}

}  // namespace fsmh_sim
