// Every model and scenario of the public JRC-FSM reference against its own
// results: the CC driver, RSS and Reg157 rows of the high cut-in sample, and the
// low cut-in, cut-out and car-following samples (tests/data, copies of the
// reference's results; tests/data/README.md says which cases). Expected values
// are the reference's, not ours: every discrete column exact, every float
// column within 1e-9 (docs/reference-simulation.md).
//
// One documented tolerance class, and only one: in car-following the FSM's
// initial gap equals PFS's safe distance exactly, and the reference computes it
// with numpy's power, which differs from x*x in the last bit for some speeds
// (docs/reference-simulation.md "The knife edge at index 0"). Run with the
// reference's own initial gap (the sample's initial_distance), every row is
// exact; run with fsmh's own distance function, exactly the rows whose gap
// differs in the last bit may react one index apart.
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

using Row = std::map<std::string, std::string>;

std::vector<Row> load(const std::string& file) {
    std::ifstream f(std::string(FSMH_TEST_DATA_DIR) + "/" + file);
    REQUIRE(f.good());
    std::string line;
    std::getline(f, line);
    std::vector<std::string> header;
    {
        std::stringstream ss(line);
        std::string h;
        while (std::getline(ss, h, ',')) {
            header.push_back(h);
        }
    }
    std::vector<Row> rows;
    while (std::getline(f, line)) {
        if (line.empty()) {
            continue;
        }
        std::vector<std::string> cells;
        std::string cell;
        std::stringstream ss(line);
        while (std::getline(ss, cell, ',')) {
            cells.push_back(cell);
        }
        if (line.back() == ',') {
            cells.emplace_back();
        }
        REQUIRE(cells.size() == header.size());
        Row r;
        for (std::size_t k = 0; k < header.size(); ++k) {
            r[header[k]] = cells[k];
        }
        rows.push_back(r);
    }
    return rows;
}

double num(const Row& r, const std::string& k) { return std::strtod(r.at(k).c_str(), nullptr); }
int integer(const Row& r, const std::string& k) { return std::atoi(r.at(k).c_str()); }

#if defined(FSMH_SCALAR_FLOAT)
// float32: the controller computes in float. A perception at a knife edge of the
// reference's double arithmetic (a lateral gap of 2e-16 m, a PFS of 1e-16) can
// round to the other side of it in float, and the reaction then starts one tick
// apart (a slow lateral approach: a few ticks), with what follows from that. Such a
// row counts as a float edge (reported, not a mismatch) when its crash outcome agrees
// and its reaction step is within three ticks; at most 1% of a sample's rows (at least
// one) may go further (two high cut-in CC rows: one loses its grazing crash, one reacts
// where the reference never does). Values get float's resolution.
constexpr double kValueTol = 2e-3;
int allowed_mismatches(int rows) { return (rows / 100 > 1) ? rows / 100 : 1; }
constexpr bool kFloatEdges = true;
#else
constexpr bool kFloatEdges = false;
constexpr double kValueTol = 1e-9;
int allowed_mismatches(int /*rows*/) { return 0; }
#endif

struct Check {
    std::string what;
    bool ok;
};

/// A row's name for the diagnostics: scenario, model and case where the sample has them; the
/// high cut-in sample has neither a scenario nor a case column and is named by its grid values.
std::string row_name(const Row& ref) {
    const auto cell = [&ref](const char* key) {
        const auto it = ref.find(key);
        return (it != ref.end()) ? it->second : std::string("?");
    };
    if (ref.count("scenario") != 0U) {
        return cell("scenario") + " " + cell("model") + " case " + cell("case");
    }
    return cell("grid") + " " + cell("model") + " ego " + cell("ego_kmh") + " km/h, cut-in " + cell("cutin_kmh") +
           " km/h, " + cell("long_dist") + " m, " + cell("lat_vel") + " m/s";
}

int g_float_edges = 0;  ///< rows of the current sample that are float edges (float32 builds)

/// Compares one row; prints the disagreements. Returns true when all agree (or, in the float32
/// build, when the row is a float edge: see kFloatEdges).
bool agree(const Row& ref, const std::vector<Check>& checks, const fsmh_sim::CaseResult& got) {
    std::string bad;
    for (const Check& c : checks) {
        if (!c.ok) {
            bad += " " + c.what;
        }
    }
    if (!bad.empty() && kFloatEdges && (got.crash == (ref.at("crash") == "True")) &&
        (std::abs(got.react_step - std::atoi(ref.at("react_step").c_str())) <= 3)) {
        ++g_float_edges;
        std::cerr << row_name(ref) << ": float edge, differs in" << bad << "\n";
        return true;
    }
    if (!bad.empty()) {
        std::cerr << row_name(ref) << ": differs in" << bad << "\n";
    }
    return bad.empty();
}

bool close(double a, double b) { return std::fabs(a - b) <= kValueTol; }

/// The columns every sample has: crash, crash type and step, impact speeds, react step, PFS/CFS maxima.
std::vector<Check> common_checks(const Row& ref, const fsmh_sim::CaseResult& got) {
    std::vector<Check> c;
    const bool crash = ref.at("crash") == "True";
    c.push_back({"crash", got.crash == crash});
    c.push_back({"crash_type", got.crash_type == integer(ref, "crash_type")});
    c.push_back({"crash_step", got.crash_step == integer(ref, "crash_step")});
    c.push_back({"react_step", got.react_step == integer(ref, "react_step")});
    c.push_back({"max_pfs", close(got.max_pfs, num(ref, "max_pfs"))});
    c.push_back({"max_cfs", close(got.max_cfs, num(ref, "max_cfs"))});
    if (crash) {
        c.push_back({"impact_speed_ego", got.crash && close(got.impact_speed_ego, num(ref, "impact_speed_ego"))});
        c.push_back({"impact_speed_rel", got.crash && close(got.impact_speed_rel, num(ref, "impact_speed_rel"))});
    } else {
        c.push_back({"impact speeds blank", ref.at("impact_speed_ego").empty() && ref.at("impact_speed_rel").empty()});
    }
    return c;
}

fsmh::Model model_of(const std::string& jrc_name) {
    if (jrc_name == "CC_human_driver") {
        return fsmh::Model::cc_driver;
    }
    if (jrc_name == "RSS") {
        return fsmh::Model::rss;
    }
    if (jrc_name == "Reg157") {
        return fsmh::Model::reg157;
    }
    REQUIRE(jrc_name == "FSM");
    return fsmh::Model::fsm;
}

fsmh_sim::SimConfig jrc_config(fsmh_sim::ScenarioKind scenario, fsmh::Model model) {
    fsmh_sim::SimConfig config;
    config.scenario = scenario;
    config.model = model;
    config.param_set = fsmh_sim::ParamSet::jrc;
    config.rate_hz = 10;
    return config;
}

/// Runs every row of `file` for `model`; returns the number of rows that disagree.
int cut_in_sample(const std::string& file, const std::string& model, bool low, int& rows_checked) {
    const std::vector<Row> rows = load(file);
    int mismatches = 0;
    rows_checked = 0;
    const fsmh_sim::SimConfig config = jrc_config(fsmh_sim::ScenarioKind::cut_in, model_of(model));
    for (const Row& ref : rows) {
        if (ref.at("model") != model) {
            continue;
        }
        fsmh_sim::CaseSpec spec;
        spec.ego_kmh = num(ref, low ? "ego_speed" : "ego_kmh");
        spec.cutin_kmh = num(ref, low ? "cut_in_speed" : "cutin_kmh");
        spec.long_dist_m = num(ref, "long_dist");
        spec.lat_vel_mps = num(ref, "lat_vel");
        const fsmh_sim::CaseResult got = fsmh_sim::run_case_ideal(spec, config);
        std::vector<Check> c = common_checks(ref, got);
        c.push_back({"min_ttc", close(got.min_ttc, num(ref, "min_ttc"))});
        if (low) {
            c.push_back({"n_preroll", got.n_preroll == integer(ref, "n_preroll")});
            c.push_back({"large_ttc_step", got.large_ttc_step == integer(ref, "large_ttc_step")});
        }
        mismatches += agree(ref, c, got) ? 0 : 1;
        ++rows_checked;
    }
    return mismatches;
}

int cut_out_sample(const std::string& model, int& rows_checked, int& front_crashes) {
    const std::vector<Row> rows = load("jrc_cut_out_sample.csv");
    const fsmh_sim::ScenarioRules& rules = fsmh_sim::scenario_rules(fsmh_sim::ScenarioKind::cut_out);
    const fsmh_sim::SimConfig config = jrc_config(fsmh_sim::ScenarioKind::cut_out, model_of(model));
    int mismatches = 0;
    rows_checked = 0;
    front_crashes = 0;
    for (const Row& ref : rows) {
        if (ref.at("model") != model) {
            continue;
        }
        fsmh_sim::CaseSpec spec;
        spec.velocity_kmh = num(ref, "velocity");
        spec.front_distance_m = num(ref, "front_distance");
        spec.lateral_velocity_mps = num(ref, "lateral_velocities");
        const fsmh_sim::CaseResult got = fsmh_sim::run_case_ideal(spec, config);
        std::vector<Check> c = common_checks(ref, got);
        const std::string with = (got.crash_with >= 0) ? rules.vehicle_name(got.crash_with) : "";
        c.push_back({"crash_with", with == ref.at("crash_with")});
        c.push_back({"Crash_front", got.other_crash == (ref.at("Crash_front") == "True")});
        c.push_back({"crash_front_step", got.other_crash_step == integer(ref, "crash_front_step")});
        c.push_back({"first_control_step", got.first_control_step == integer(ref, "first_control_step")});
        c.push_back({"end_step", got.end_step == integer(ref, "end_step")});
        c.push_back({"initial_distance", close(got.initial_distance_m, num(ref, "initial_distance"))});
        c.push_back({"jrc_PFS", close(got.jrc_pfs, num(ref, "jrc_PFS"))});
        c.push_back({"jrc_CFS", close(got.jrc_cfs, num(ref, "jrc_CFS"))});
        c.push_back({"no min_ttc", !got.has_min_ttc && ref.at("min_ttc").empty()});
        front_crashes += got.other_crash ? 1 : 0;
        mismatches += agree(ref, c, got) ? 0 : 1;
        ++rows_checked;
    }
    return mismatches;
}

struct CarFollowingCounts {
    int rows = 0;
    int mismatches = 0;          ///< rows outside the tolerance class that disagree
    int knife_edge_rows = 0;     ///< rows whose own initial gap differs from the reference's in the last bit
    int knife_edge_react_differs = 0;
    int knife_edge_outcome_differs = 0;  ///< crash, crash type or crash step differing inside the class
};

/// own_gap: fsmh's distance function (true) or the sample's initial_distance (false).
CarFollowingCounts car_following_sample(const std::string& model, bool own_gap) {
    const std::vector<Row> rows = load("jrc_car_following_sample.csv");
    const fsmh_sim::SimConfig config = jrc_config(fsmh_sim::ScenarioKind::car_following, model_of(model));
    CarFollowingCounts n;
    for (const Row& ref : rows) {
        if (ref.at("model") != model) {
            continue;
        }
        fsmh_sim::CaseSpec spec;
        spec.max_deceleration_g = num(ref, "max_deceleration");
        spec.velocity_kmh = num(ref, "velocity");
        if (!own_gap) {
            spec.initial_distance_m = num(ref, "initial_distance");
        }
        const fsmh_sim::CaseResult got = fsmh_sim::run_case_ideal(spec, config);
        ++n.rows;
        // Bit for bit: the reference's gap as written (shortest round trip) against ours.
        const bool same_gap = !(got.initial_distance_m < num(ref, "initial_distance")) &&
                              !(got.initial_distance_m > num(ref, "initial_distance"));
        std::vector<Check> c = common_checks(ref, got);
        c.push_back({"end_step", got.end_step == integer(ref, "end_step")});
        c.push_back({"speed_difference", close(got.speed_difference, num(ref, "speed_difference"))});
        c.push_back({"initial_distance", close(got.initial_distance_m, num(ref, "initial_distance"))});
        c.push_back({"no min_ttc", !got.has_min_ttc && ref.at("min_ttc").empty()});
        if (same_gap) {
            n.mismatches += agree(ref, c, got) ? 0 : 1;
        } else {
            ++n.knife_edge_rows;
            n.knife_edge_react_differs += (got.react_step != integer(ref, "react_step")) ? 1 : 0;
            const bool outcome = (got.crash == (ref.at("crash") == "True")) &&
                                 (got.crash_type == integer(ref, "crash_type")) &&
                                 (got.crash_step == integer(ref, "crash_step"));
            n.knife_edge_outcome_differs += outcome ? 0 : 1;
            // Inside the class the reaction may start one index apart, nothing more.
            CHECK(std::abs(got.react_step - integer(ref, "react_step")) <= 1);
        }
    }
    return n;
}

}  // namespace

TEST_CASE("jrc parity: high cut-in, CC driver, RSS and Reg157 rows of the reference sample", "[jrc][parity]") {
    for (const char* model : {"CC_human_driver", "RSS", "Reg157"}) {
        INFO(model);
        int rows = 0;
        g_float_edges = 0;
        const int bad = cut_in_sample("jrc_reference_sample.csv", model, false, rows);
        CHECK(rows == 200);
        CHECK(bad <= allowed_mismatches(rows));
        WARN("high cut-in " << model << ": " << rows << " rows, " << bad << " disagree, " << g_float_edges
                            << " float edges");
    }
}

TEST_CASE("jrc parity: low cut-in, every model of the reference sample", "[jrc][parity]") {
    for (const char* model : {"FSM", "CC_human_driver", "RSS", "Reg157"}) {
        INFO(model);
        int rows = 0;
        g_float_edges = 0;
        const int bad = cut_in_sample("jrc_cut_in_low_sample.csv", model, true, rows);
        CHECK(rows == 149);
        CHECK(bad <= allowed_mismatches(rows));
        WARN("low cut-in " << model << ": " << rows << " rows, " << bad << " disagree, " << g_float_edges
                           << " float edges");
    }
}

TEST_CASE("jrc parity: cut-out, every model of the reference sample", "[jrc][parity]") {
    for (const char* model : {"FSM", "CC_human_driver", "RSS"}) {
        INFO(model);
        int rows = 0;
        int front = 0;
        g_float_edges = 0;
        const int bad = cut_out_sample(model, rows, front);
        CHECK(rows == 159);
        CHECK(front > 0);  // the sample exercises the cut-out vehicle hitting the stopped one
        CHECK(bad <= allowed_mismatches(rows));
        WARN("cut-out " << model << ": " << rows << " rows, " << bad << " disagree, " << g_float_edges
                        << " float edges");
    }
}

TEST_CASE("jrc parity: car-following with the reference's initial gap, every model, every row exact",
          "[jrc][parity]") {
    for (const char* model : {"FSM", "CC_human_driver", "RSS"}) {
        INFO(model);
        g_float_edges = 0;
        const CarFollowingCounts n = car_following_sample(model, false);
        CHECK(n.rows == 161);
        CHECK(n.knife_edge_rows == 0);
        CHECK(n.mismatches <= allowed_mismatches(n.rows));
        WARN("car-following " << model << " (reference gap): " << n.rows << " rows, " << n.mismatches
                              << " disagree, " << g_float_edges << " float edges");
    }
}

TEST_CASE("jrc parity: car-following with fsmh's own initial gap: only the numpy-power knife edge differs",
          "[jrc][parity]") {
    for (const char* model : {"FSM", "CC_human_driver", "RSS"}) {
        INFO(model);
        g_float_edges = 0;
        const CarFollowingCounts n = car_following_sample(model, true);
        CHECK(n.rows == 161);
        CHECK(n.mismatches <= allowed_mismatches(n.rows));
        CHECK(n.knife_edge_outcome_differs == 0);
        if (std::string(model) == "FSM") {
            // The FSM starts at PFS's safe distance: the class is real for it (about one row in six
            // of the sample), and inside it the reaction does start one index apart.
            CHECK(n.knife_edge_rows > 0);
            CHECK(n.knife_edge_react_differs > 0);
        } else {
            // CC starts at 2 v and RSS at its own distance: the last bit of the gap decides nothing.
            CHECK(n.knife_edge_react_differs == 0);
        }
        WARN("car-following " << model << " (own gap): " << n.rows << " rows, " << n.mismatches
                              << " disagree outside the tolerance class; " << n.knife_edge_rows
                              << " rows in the class, " << n.knife_edge_react_differs << " react one index apart");
    }
}
