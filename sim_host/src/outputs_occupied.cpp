// fsmh-sim — the occupied cut-in's tables (see outputs.hpp): crashes per
// occupancy setting of the adjacent lanes, per ego speed, and with whom.
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <tuple>

#include "fsmh_sim/outputs.hpp"
#include "fsmh_sim/scenario.hpp"

namespace fsmh_sim {

namespace {

/// An occupancy setting, ordered as the occupied grid lists them: free, escape lane, both;
/// then by dx and dv.
using Setting = std::tuple<double, double, double>;

Setting setting_of(const CaseSpec& c) {
    if (!(c.occupied_lanes > 0.0)) {
        return Setting{0.0, 0.0, 0.0};  // dx and dv do not matter on a free road
    }
    return Setting{c.occupied_lanes, c.occupant_dx_m, c.occupant_dv_kmh};
}

const char* group_name(double lanes) {
    if (!(lanes > 0.0)) {
        return "free";
    }
    return (lanes < 1.5) ? "escape lane" : "both lanes";
}

struct Counts {
    int cases = 0;
    int crashes = 0;
    int with_occupant = 0;  ///< crashes with a vehicle in an adjacent lane (not the cut-in)
};

struct Tables {
    std::vector<Setting> order;                                       ///< settings in first-appearance order
    std::vector<std::map<Setting, Counts>> by_setting;                ///< per model
    std::vector<std::map<std::pair<double, double>, Counts>> by_ego;  ///< per model: (group lanes, ego km/h)
};

Tables tables_for(const SweepRequest& request, const SweepResult& result) {
    Tables t;
    const std::size_t n_models = request.models.size();
    t.by_setting.resize(n_models);
    t.by_ego.resize(n_models);
    std::map<Setting, bool> seen;
    for (std::size_t c = 0; c < request.cases.size(); ++c) {
        const CaseSpec& spec = request.cases[c];
        const Setting s = setting_of(spec);
        if (!seen[s]) {
            seen[s] = true;
            t.order.push_back(s);
        }
        for (std::size_t m = 0; m < n_models; ++m) {
            const CaseResult& r = result.results[m][c];
            for (Counts* k : {&t.by_setting[m][s], &t.by_ego[m][{std::get<0>(s), spec.ego_kmh}]}) {
                ++k->cases;
                k->crashes += r.crash ? 1 : 0;
                k->with_occupant += (r.crash && r.crash_with > 0) ? 1 : 0;
            }
        }
    }
    return t;
}

std::string signed_number(double v) { return ((v > 0.0) ? "+" : "") + format_double(v); }

}  // namespace

std::string occupancy_label(const CaseSpec& spec) {
    const Setting s = setting_of(spec);
    if (!(std::get<0>(s) > 0.0)) {
        return "free";
    }
    return std::string(group_name(std::get<0>(s))) + " dx " + signed_number(std::get<1>(s)) + " m dv " +
           signed_number(std::get<2>(s)) + " km/h";
}

std::string occupancy_report(const SweepRequest& request, const SweepResult& result) {
    const Tables t = tables_for(request, result);
    std::ostringstream o;
    char line[512];
    o << "\nCrashes by occupancy of the adjacent lanes (all ego speeds; in brackets: with an occupant)\n";
    std::snprintf(line, sizeof(line), "%-36s %6s", "occupancy", "cases");
    o << line;
    for (fsmh::Model model : request.models) {
        std::snprintf(line, sizeof(line), " | %14s", model_label(model));
        o << line;
    }
    o << "\n";
    for (const Setting& s : t.order) {
        CaseSpec c;
        c.occupied_lanes = std::get<0>(s);
        c.occupant_dx_m = std::get<1>(s);
        c.occupant_dv_kmh = std::get<2>(s);
        const int cases = t.by_setting.empty() ? 0 : t.by_setting[0].at(s).cases;
        std::snprintf(line, sizeof(line), "%-36s %6d", occupancy_label(c).c_str(), cases);
        o << line;
        for (std::size_t m = 0; m < request.models.size(); ++m) {
            const Counts& k = t.by_setting[m].at(s);
            std::snprintf(line, sizeof(line), " | %6d (%5d)", k.crashes, k.with_occupant);
            o << line;
        }
        o << "\n";
    }
    o << "\nCrashes by ego speed and occupancy group (free | escape lane | both lanes; every position and speed "
         "of the occupants pooled)\n";
    std::snprintf(line, sizeof(line), "%-8s", "ego km/h");
    o << line;
    for (fsmh::Model model : request.models) {
        std::snprintf(line, sizeof(line), " | %-22s", model_label(model));
        o << line;
    }
    o << "\n";
    std::map<double, bool> speeds;
    for (const CaseSpec& c : request.cases) {
        speeds[c.ego_kmh] = true;
    }
    for (const auto& kv : speeds) {
        std::snprintf(line, sizeof(line), "%-8s", format_double(kv.first).c_str());
        o << line;
        for (std::size_t m = 0; m < request.models.size(); ++m) {
            std::string cell;
            for (double lanes : {0.0, 1.0, 2.0}) {
                const auto it = t.by_ego[m].find({lanes, kv.first});
                cell += (cell.empty() ? "" : " ") + ((it == t.by_ego[m].end()) ? std::string("-")
                                                                                 : std::to_string(it->second.crashes) +
                                                                                       "/" + std::to_string(it->second.cases));
            }
            std::snprintf(line, sizeof(line), " | %-22s", cell.c_str());
            o << line;
        }
        o << "\n";
    }
    return o.str();
}

std::string occupancy_json(const SweepRequest& request, const SweepResult& result) {
    const Tables t = tables_for(request, result);
    std::ostringstream j;
    j << "[";
    for (std::size_t k = 0; k < t.order.size(); ++k) {
        const Setting& s = t.order[k];
        j << (k ? ",\n    " : "\n    ") << "{\"occupied_lanes\": " << format_double(std::get<0>(s))
          << ", \"occupant_dx\": " << format_double(std::get<1>(s)) << ", \"occupant_dv\": "
          << format_double(std::get<2>(s)) << ", \"cases\": " << (t.by_setting.empty() ? 0 : t.by_setting[0].at(s).cases)
          << ", \"crashes\": {";
        for (std::size_t m = 0; m < request.models.size(); ++m) {
            j << (m ? ", " : "") << "\"" << fsmh::model_name(request.models[m]) << "\": " << t.by_setting[m].at(s).crashes;
        }
        j << "}, \"crashes_with_occupant\": {";
        for (std::size_t m = 0; m < request.models.size(); ++m) {
            j << (m ? ", " : "") << "\"" << fsmh::model_name(request.models[m])
              << "\": " << t.by_setting[m].at(s).with_occupant;
        }
        j << "}}";
    }
    j << "\n  ]";
    return j.str();
}

}  // namespace fsmh_sim
