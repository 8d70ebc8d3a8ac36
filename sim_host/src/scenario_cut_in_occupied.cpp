// fsmh-sim — the occupied cut-in (docs/reference-simulation.md "The occupied cut-in"):
// the reference's cut-in exactly (ego and cut-in vehicle, bit for bit), with one or two
// more vehicles driving at constant speed in the adjacent lanes. The escape lane of the
// lateral models is the right lane (the cut-in comes from the left and the models escape
// away from it); "both" also fills the left lane, the one the cut-in comes from.
#include <cmath>

#include "fsmh_sim/scenario.hpp"
#include "scenario_cut_in_world.hpp"

namespace fsmh_sim {

namespace {

constexpr double kVehicleLength_m = 4.3;  // as the cut-in's vehicles
constexpr double kVehicleWidth_m = 1.9;
constexpr double kLaneWidth_m = 3.5;       // the cut-in's lateral offset: one lane
constexpr double kMaxOccupantDx_m = 200.0;

constexpr std::int32_t kCutIn = 0;
constexpr std::int32_t kRightLane = 1;
constexpr std::int32_t kLeftLane = 2;

class CutInOccupiedRules final : public ScenarioRules {
public:
    ScenarioKind kind() const override { return ScenarioKind::cut_in_occupied; }

    const std::vector<CaseColumn>& columns() const override {
        static const std::vector<CaseColumn> kColumns = {
            {"ego_kmh", "--ego", "km/h", &CaseSpec::ego_kmh},
            {"cutin_kmh", "--cutin", "km/h", &CaseSpec::cutin_kmh},
            {"long_dist", "--dist", "m", &CaseSpec::long_dist_m},
            {"lat_vel", "--lat", "m/s", &CaseSpec::lat_vel_mps},
            {"occupied_lanes", "--occupied-lanes", "0 none, 1 escape lane, 2 both", &CaseSpec::occupied_lanes},
            {"occupant_dx", "--occupant-dx", "m", &CaseSpec::occupant_dx_m},
            {"occupant_dv", "--occupant-dv", "km/h", &CaseSpec::occupant_dv_kmh}};
        return kColumns;
    }

    std::string check_case(const CaseSpec& s) const override {
        const std::string cut_in = check_cut_in_case(s);
        if (!cut_in.empty()) {
            return cut_in;
        }
        const double lanes = s.occupied_lanes;
        if (!(lanes >= 0.0 && lanes <= 2.0) || std::fpclassify(lanes - std::round(lanes)) != FP_ZERO) {
            return "occupied_lanes must be 0 (none), 1 (the escape lane) or 2 (both adjacent lanes)";
        }
        if (!(std::fabs(s.occupant_dx_m) <= kMaxOccupantDx_m)) {
            return "occupant_dx out of range [-200, 200] m";
        }
        const double occupant_kmh = s.ego_kmh + s.occupant_dv_kmh;
        if (!(occupant_kmh >= 0.0 && occupant_kmh <= 360.0)) {
            return "occupant_dv out of range (the occupant's speed ego_kmh + occupant_dv must be in [0, 360] km/h)";
        }
        return "";
    }

    const char* vehicle_name(std::int32_t k) const override {
        switch (k) {
            case kCutIn:
                return "cut_in";
            case kRightLane:
                return "right_lane";
            case kLeftLane:
                return "left_lane";
            default:
                break;
        }
        return "?";
    }

    void build(const CaseSpec& spec, const SimConfig& config, World& w, CaseResult& /*result*/) const override {
        build_cut_in_world(spec, config, w);
        w.ensure(w.n_samples);  // the occupants' tracks are written in full: so are the cut-in's
        const auto n_occupants = static_cast<std::size_t>(spec.occupied_lanes);
        const double rate = static_cast<double>(config.rate_hz);
        const double speed = (spec.ego_kmh + spec.occupant_dv_kmh) / 3.6;
        const std::size_t n = w.n_samples;
        for (std::size_t k = 0; k < n_occupants; ++k) {
            // Right lane first (vehicle 1), then left (vehicle 2): constant speed in the lane's
            // centre, at ego x + dx when the cut-in starts (index n_preroll; the ego is at x = 0
            // there), with the same pre-roll running sums as the ego's.
            Track& t = w.others[1U + k];
            t.length_m = kVehicleLength_m;
            t.width_m = kVehicleWidth_m;
            t.vx.assign(n, speed);
            t.vy.assign(n, 0.0);
            t.y.assign(n, (k == 0U) ? -kLaneWidth_m : kLaneWidth_m);
            t.x.resize(n);
            const double* const offsets = w.memo.constant_speed(speed, w.n_preroll, n, rate);
            for (std::size_t s = 0; s < n; ++s) {
                t.x[s] = offsets[s] + spec.occupant_dx_m;
            }
        }
        w.n_others = 1U + n_occupants;
    }

    std::int32_t before_tick(std::size_t /*i*/, World& /*w*/, CaseResult& /*r*/) const override {
        return kCutIn;  // every index, as the cut-in: the reference vehicle is the cut-in
    }

    bool after_tick(std::size_t i, std::int32_t target, World& /*w*/, const fsmh::Command& cmd,
                    CaseResult& r) const override {
        return cut_in_after_tick(i, target, cmd, r);  // the CC driver's large-TTC rule, as the cut-in
    }

    bool has_min_ttc() const override { return true; }  // with the cut-in vehicle, as the cut-in
    bool traffic() const override { return true; }
};

}  // namespace

const ScenarioRules& cut_in_occupied_rules() {
    static const CutInOccupiedRules kRules;
    return kRules;
}

}  // namespace fsmh_sim
