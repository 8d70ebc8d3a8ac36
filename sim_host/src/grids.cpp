// fsmh-sim — named grids and case lists (see grids.hpp).
#include "fsmh_sim/grids.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>

#include "fsmh_sim/large_pages.hpp"
#include "fsmh_sim/scenario.hpp"

namespace fsmh_sim {

std::vector<double> numpy_arange(double start, double stop, double step) {
    std::vector<double> out;
    const double count = std::ceil((stop - start) / step);
    if (!(count > 0.0)) {
        return out;
    }
    const auto n = static_cast<std::size_t>(count);
    out.reserve(n);
    // numpy's arange writes start and start + step, then fills the rest as start + k * delta with
    // delta = (start + step) - start.
    const double second = start + step;
    const double delta = second - start;
    for (std::size_t k = 0; k < n; ++k) {
        out.push_back((k == 0) ? start : ((k == 1) ? second : start + static_cast<double>(k) * delta));
    }
    return out;
}

namespace {

std::vector<CaseSpec> cut_in_grid(int ego_from, int ego_to, int ego_step, int cut_step, int d_from, int d_to,
                                  int d_step) {
    std::vector<CaseSpec> cases;
    const std::vector<double> lat = numpy_arange(0.0, 1.8, 0.1);
    for (int ego = ego_from; ego <= ego_to; ego += ego_step) {
        for (int cut = 10; cut < ego; cut += cut_step) {  // range(10, ego, step)
            for (int d = d_from; d <= d_to; d += d_step) {
                for (double w : lat) {
                    CaseSpec c;
                    c.ego_kmh = static_cast<double>(ego);
                    c.cutin_kmh = static_cast<double>(cut);
                    c.long_dist_m = static_cast<double>(d);
                    c.lat_vel_mps = w;
                    cases.push_back(c);
                }
            }
        }
    }
    return cases;
}

/// U[lo, hi) from the top 53 bits: portable, unlike std::uniform_real_distribution.
double uniform(std::mt19937_64& rng, double lo, double hi) {
    const double unit = static_cast<double>(rng() >> 11U) * (1.0 / 9007199254740992.0);
    return lo + (hi - lo) * unit;
}

std::vector<std::string> split(const std::string& line, char sep) {
    std::vector<std::string> out;
    std::string field;
    for (char ch : line) {
        if (ch == sep) {
            out.push_back(field);
            field.clear();
        } else if (ch != '\r') {
            field.push_back(ch);
        }
    }
    out.push_back(field);
    return out;
}

bool parse_number(const std::string& text, double& out) {
    if (text.empty()) {
        return false;
    }
    char* end = nullptr;
    out = std::strtod(text.c_str(), &end);
    return (end != nullptr) && (*end == '\0') && std::isfinite(out);
}

}  // namespace

std::vector<CaseSpec> grid_jrc_high() { return cut_in_grid(70, 130, 20, 30, 1, 119, 2); }

std::vector<CaseSpec> grid_jrc_low() { return cut_in_grid(10, 60, 10, 10, 1, 59, 1); }

std::vector<CaseSpec> grid_paper(std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::vector<CaseSpec> cases;
    reserve_large(cases, 75600U);  // 7.3 MB, touched once
    for (int ego = 70; ego <= 130; ego += 10) {
        for (int cut = 10; cut <= ego - 10; cut += 10) {
            for (int k = 0; k < 1200; ++k) {
                CaseSpec c;
                c.ego_kmh = static_cast<double>(ego);
                c.cutin_kmh = static_cast<double>(cut);
                c.long_dist_m = uniform(rng, 5.0, 120.0);
                c.lat_vel_mps = uniform(rng, 0.25, 2.5);
                cases.push_back(c);
            }
        }
    }
    return cases;
}

std::vector<CaseSpec> occupancy_settings() {
    std::vector<CaseSpec> settings;
    settings.emplace_back();  // free: occupied_lanes 0 (dx, dv unused, 0)
    const double dx_m[] = {-20.0, -8.0, 0.0, 8.0, 20.0};
    const double dv_kmh[] = {-10.0, 0.0, 10.0};
    for (double lanes : {1.0, 2.0}) {
        for (double dx : dx_m) {
            for (double dv : dv_kmh) {
                CaseSpec c;
                c.occupied_lanes = lanes;
                c.occupant_dx_m = dx;
                c.occupant_dv_kmh = dv;
                settings.push_back(c);
            }
        }
    }
    return settings;
}

std::vector<CaseSpec> grid_cut_in_occupied(std::uint64_t seed, std::size_t per_pair) {
    const std::vector<CaseSpec> paper = grid_paper(seed);
    constexpr std::size_t kPaperPerPair = 1200U;
    const std::size_t take = std::min(per_pair, kPaperPerPair);
    const std::vector<CaseSpec> settings = occupancy_settings();
    std::vector<CaseSpec> cases;
    cases.reserve((paper.size() / kPaperPerPair) * take * settings.size());
    // Setting-major: each setting's block holds the same cut-ins in the paper grid's order.
    for (const CaseSpec& setting : settings) {
        for (std::size_t k = 0; k < paper.size(); ++k) {
            if (k % kPaperPerPair >= take) {
                continue;
            }
            CaseSpec c = paper[k];
            c.occupied_lanes = setting.occupied_lanes;
            c.occupant_dx_m = setting.occupant_dx_m;
            c.occupant_dv_kmh = setting.occupant_dv_kmh;
            cases.push_back(c);
        }
    }
    return cases;
}

std::vector<CaseSpec> grid_cut_out_jrc() {
    std::vector<CaseSpec> cases;
    const std::vector<double> lat = numpy_arange(0.1, 3.1, 0.2);
    for (int v = 10; v <= 130; v += 10) {
        for (int d = 2; d <= 147; d += 5) {
            for (double w : lat) {
                CaseSpec c;
                c.velocity_kmh = static_cast<double>(v);
                c.front_distance_m = static_cast<double>(d);
                c.lateral_velocity_mps = -w;
                cases.push_back(c);
            }
        }
    }
    return cases;
}

std::vector<CaseSpec> grid_car_following_jrc() {
    std::vector<CaseSpec> cases;
    for (double a : numpy_arange(0.05, 1.0, 0.05)) {
        for (int v = 12; v <= 128; v += 2) {
            CaseSpec c;
            c.max_deceleration_g = a;
            c.velocity_kmh = static_cast<double>(v);
            cases.push_back(c);
        }
    }
    return cases;
}

std::string grid_names(ScenarioKind scenario) {
    switch (scenario) {
        case ScenarioKind::cut_in:
            return "paper, jrc-high or jrc-low";
        case ScenarioKind::cut_in_occupied:
            return "occupied";
        default:
            break;
    }
    return "jrc";
}

bool grid_by_name(ScenarioKind scenario, const std::string& name, std::uint64_t seed, std::vector<CaseSpec>& cases,
                  bool& seeded, std::string& error) {
    seeded = false;
    if (scenario == ScenarioKind::cut_in) {
        if (name == "paper") {
            cases = grid_paper(seed);
            seeded = true;
            return true;
        }
        if (name == "jrc-high") {
            cases = grid_jrc_high();
            return true;
        }
        if (name == "jrc-low") {
            cases = grid_jrc_low();
            return true;
        }
    } else if (scenario == ScenarioKind::cut_in_occupied) {
        if (name == "occupied") {
            cases = grid_cut_in_occupied(seed);
            seeded = true;
            return true;
        }
    } else if (name == "jrc") {
        cases = (scenario == ScenarioKind::cut_out) ? grid_cut_out_jrc() : grid_car_following_jrc();
        return true;
    } else {
        // unknown name for this scenario
    }
    error = "--grid for --scenario " + std::string(scenario_name(scenario)) + " must be " + grid_names(scenario) +
            ", not '" + name + "'";
    return false;
}

bool read_case_file(const std::string& path, ScenarioKind scenario, std::vector<CaseSpec>& cases,
                    std::string& error) {
    const ScenarioRules& rules = scenario_rules(scenario);
    const std::vector<CaseColumn>& wanted = rules.columns();
    std::ifstream f(path);
    if (!f) {
        error = "cannot read case file '" + path + "'";
        return false;
    }
    std::string line;
    if (!std::getline(f, line)) {
        error = "case file '" + path + "' is empty";
        return false;
    }
    const std::vector<std::string> header = split(line, ',');
    std::vector<std::size_t> col;
    std::string names;
    for (const CaseColumn& w : wanted) {
        const auto it = std::find(header.begin(), header.end(), w.name);
        if (it == header.end()) {
            error = "case file '" + path + "' has no column '" + w.name + "' (scenario " + scenario_name(scenario) + ")";
            return false;
        }
        col.push_back(static_cast<std::size_t>(it - header.begin()));
        names += (names.empty() ? "" : ", ") + std::string(w.name);
    }
    // Optional columns: read when the header has them (empty cell: absent).
    std::vector<std::pair<std::size_t, const CaseColumn*>> optional;
    for (const CaseColumn& o : rules.optional_columns()) {
        const auto it = std::find(header.begin(), header.end(), o.name);
        if (it != header.end()) {
            optional.emplace_back(static_cast<std::size_t>(it - header.begin()), &o);
            col.push_back(static_cast<std::size_t>(it - header.begin()));
        }
    }
    const std::size_t needed = *std::max_element(col.begin(), col.end()) + 1U;
    std::size_t line_no = 1;
    std::vector<CaseSpec> read;
    while (std::getline(f, line)) {
        ++line_no;
        if (line.empty() || line == "\r") {
            continue;
        }
        const std::vector<std::string> fields = split(line, ',');
        CaseSpec spec;
        bool ok = fields.size() >= needed;
        for (std::size_t k = 0; ok && k < wanted.size(); ++k) {
            double v = 0.0;
            ok = parse_number(fields[col[k]], v);
            spec.*(wanted[k].field) = v;
        }
        for (std::size_t k = 0; ok && k < optional.size(); ++k) {
            const std::string& cell = fields[optional[k].first];
            double v = 0.0;
            if (!cell.empty()) {
                ok = parse_number(cell, v);
                spec.*(optional[k].second->field) = v;
            }
        }
        if (!ok) {
            error = "case file '" + path + "' line " + std::to_string(line_no) + ": expected numbers in " + names;
            return false;
        }
        const std::string bad = rules.check_case(spec);
        if (!bad.empty()) {
            error = "case file '" + path + "' line " + std::to_string(line_no) + ": " + bad;
            return false;
        }
        read.push_back(spec);
    }
    if (read.empty()) {
        error = "case file '" + path + "' holds no cases";
        return false;
    }
    cases.insert(cases.end(), read.begin(), read.end());
    return true;
}

bool read_case_file(const std::string& path, std::vector<CaseSpec>& cases, std::string& error) {
    return read_case_file(path, ScenarioKind::cut_in, cases, error);
}

}  // namespace fsmh_sim
