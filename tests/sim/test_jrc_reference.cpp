// The braking FSM in the `jrc` scenario against the public JRC-FSM reference's
// own results (tests/data/jrc_reference_sample.csv, a copy of the
// reference's results carried in the repository). Expected values are the
// reference's, not ours.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fsmh_sim/scenario.hpp"

namespace {

struct RefRow {
    std::string grid, model;
    double ego_kmh, cutin_kmh, long_dist, lat_vel;
    bool crash;
    int crash_type, crash_step, react_step;
    std::string impact_speed_ego, impact_speed_rel;  // blank when no crash
    double max_pfs, max_cfs, min_ttc;
};

std::vector<std::string> split_csv(const std::string& line) {
    std::vector<std::string> out;
    std::string field;
    std::stringstream ss(line);
    while (std::getline(ss, field, ',')) {
        out.push_back(field);
    }
    if (!line.empty() && line.back() == ',') {
        out.emplace_back();
    }
    return out;
}

std::vector<RefRow> load_reference() {
    const std::string path = std::string(FSMH_TEST_DATA_DIR) + "/jrc_reference_sample.csv";
    std::ifstream f(path);
    REQUIRE(f.good());
    std::string line;
    std::getline(f, line);
    REQUIRE(line ==
            "grid,model,ego_kmh,cutin_kmh,long_dist,lat_vel,crash,crash_type,crash_step,impact_speed_ego,"
            "impact_speed_rel,react_step,max_pfs,max_cfs,min_ttc");
    std::vector<RefRow> rows;
    while (std::getline(f, line)) {
        if (line.empty()) {
            continue;
        }
        const auto c = split_csv(line);
        REQUIRE(c.size() == 15U);
        RefRow r;
        r.grid = c[0];
        r.model = c[1];
        r.ego_kmh = std::strtod(c[2].c_str(), nullptr);
        r.cutin_kmh = std::strtod(c[3].c_str(), nullptr);
        r.long_dist = std::strtod(c[4].c_str(), nullptr);
        r.lat_vel = std::strtod(c[5].c_str(), nullptr);
        r.crash = (c[6] == "True");
        r.crash_type = std::atoi(c[7].c_str());
        r.crash_step = std::atoi(c[8].c_str());
        r.impact_speed_ego = c[9];
        r.impact_speed_rel = c[10];
        r.react_step = std::atoi(c[11].c_str());
        r.max_pfs = std::strtod(c[12].c_str(), nullptr);
        r.max_cfs = std::strtod(c[13].c_str(), nullptr);
        r.min_ttc = std::strtod(c[14].c_str(), nullptr);
        rows.push_back(r);
    }
    return rows;
}

}  // namespace

TEST_CASE("jrc scenario: FSM reproduces every FSM row of the public reference sample", "[jrc][reference]") {
    const std::vector<RefRow> rows = load_reference();
    REQUIRE(rows.size() == 1100U);

    fsmh_sim::SimConfig config;
    config.model = fsmh::Model::fsm;
    config.param_set = fsmh_sim::ParamSet::jrc;
    config.rate_hz = 10;

#if defined(FSMH_SCALAR_FLOAT)
    // float32: the controller computes in float; outcomes may differ at the
    // knife edge, values by float rounding. Counted and bounded, not exact.
    const double value_tol = 2e-3;
    const int allowed_discrete_mismatches = 5;
#else
    const double value_tol = 1e-9;
    const int allowed_discrete_mismatches = 0;
#endif

    std::map<std::string, int> skipped_by_model;
    int checked = 0;
    int discrete_mismatches = 0;
    int value_mismatches = 0;
    int crashes = 0;
    for (const RefRow& ref : rows) {
        if (ref.model != "FSM") {
            // CC_human_driver, RSS and Reg157 rows belong to other models (a later issue).
            ++skipped_by_model[ref.model];
            continue;
        }
        const fsmh_sim::CaseSpec spec{ref.ego_kmh, ref.cutin_kmh, ref.long_dist, ref.lat_vel};
        const fsmh_sim::CaseResult got = fsmh_sim::run_case_ideal(spec, config);
        ++checked;
        crashes += ref.crash ? 1 : 0;
        const bool discrete_ok = (got.crash == ref.crash) && (got.crash_type == ref.crash_type) &&
                                 (got.crash_step == ref.crash_step) && (got.react_step == ref.react_step);
        bool values_ok = (std::fabs(got.max_pfs - ref.max_pfs) <= value_tol) &&
                         (std::fabs(got.max_cfs - ref.max_cfs) <= value_tol) &&
                         (std::fabs(got.min_ttc - ref.min_ttc) <= value_tol);
        if (ref.crash && got.crash) {
            values_ok = values_ok &&
                        (std::fabs(got.impact_speed_ego - std::strtod(ref.impact_speed_ego.c_str(), nullptr)) <= value_tol) &&
                        (std::fabs(got.impact_speed_rel - std::strtod(ref.impact_speed_rel.c_str(), nullptr)) <= value_tol);
        } else if (!ref.crash) {
            values_ok = values_ok && ref.impact_speed_ego.empty() && ref.impact_speed_rel.empty();
        }
        if (!discrete_ok || !values_ok) {
            std::cerr << ref.grid << " ego " << ref.ego_kmh << " cut " << ref.cutin_kmh << " D " << ref.long_dist
                                   << " w " << ref.lat_vel << ": crash " << got.crash << "/" << ref.crash << " type "
                                   << got.crash_type << "/" << ref.crash_type << " step " << got.crash_step << "/"
                                   << ref.crash_step << " react " << got.react_step << "/" << ref.react_step
                                   << " pfs " << got.max_pfs << "/" << ref.max_pfs << " cfs " << got.max_cfs << "/"
                                   << ref.max_cfs << " ttc " << got.min_ttc << "/" << ref.min_ttc << " v_imp "
                                   << got.impact_speed_ego << "/" << ref.impact_speed_ego << "\n";
        }
        discrete_mismatches += discrete_ok ? 0 : 1;
        value_mismatches += values_ok ? 0 : 1;
    }
    CHECK(checked == 500);
    CHECK(crashes == 250);
    CHECK(skipped_by_model.size() == 3U);
    WARN("skipped rows of other models: CC_human_driver " << skipped_by_model["CC_human_driver"] << ", RSS "
                                                         << skipped_by_model["RSS"] << ", Reg157 "
                                                         << skipped_by_model["Reg157"]);
    CHECK(discrete_mismatches <= allowed_discrete_mismatches);
    CHECK(value_mismatches <= allowed_discrete_mismatches);
}
