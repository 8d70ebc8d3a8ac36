// fsmh-sim — the named case grids of every scenario and case-list files.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fsmh_sim/case.hpp"

namespace fsmh_sim {

/// numpy.arange(start, stop, step) for doubles, value for value: numpy computes
/// delta = (start + step) - start and then start + k * delta (so
/// -arange(0.1, 3.1, 0.2)[2] is -0.5000000000000001), ceil((stop - start)/step) values.
std::vector<double> numpy_arange(double start, double stop, double step);

/// cut-in jrc-high (docs/reference-simulation.md "Grids"): D = 1..119 step 2, ego 70/90/110/130,
/// cut-in range(10, ego, 30), w = 0.1*k for k = 0..17. 14,040 cases.
std::vector<CaseSpec> grid_jrc_high();

/// cut-in jrc-low: ego 10..60 step 10, cut-in range(10, ego, 10), D = 1..59, w = 0.1*k, k = 0..17.
/// 15,930 cases.
std::vector<CaseSpec> grid_jrc_low();

/// cut-in paper: ego 70..130 step 10, cut-in 10..ego-10 step 10, 1200 cases per pair
/// with D ~ U[5, 120] and w ~ U[0.25, 2.5] from mt19937_64(seed). 75,600 cases.
std::vector<CaseSpec> grid_paper(std::uint64_t seed);

/// cut-out jrc: velocity 10..130 step 10 km/h, front_distance 2..147 step 5 m,
/// lateral_velocities -arange(0.1, 3.1, 0.2). 13 x 30 x 15 = 5,850 cases.
std::vector<CaseSpec> grid_cut_out_jrc();

/// car-following jrc: max_deceleration arange(0.05, 1, 0.05) g, velocity 12..128 step 2 km/h.
/// 19 x 59 = 1,121 cases.
std::vector<CaseSpec> grid_car_following_jrc();

/// cut-in-occupied occupied (docs/reference-simulation.md "The occupied cut-in"): the first
/// `per_pair` cases of every (ego, cut-in) speed pair of grid_paper(seed) (a subset of the paper
/// grid, case for case), each under the occupancy settings of occupancy_settings(). With
/// per_pair 50: 3,150 cut-ins x 31 settings = 97,650 cases.
std::vector<CaseSpec> grid_cut_in_occupied(std::uint64_t seed, std::size_t per_pair = 50U);

/// The occupancy settings of the occupied grid, as (occupied_lanes, occupant_dx, occupant_dv):
/// the free road first, then the escape lane, then both adjacent lanes, each with dx in
/// {-20, -8, 0, 8, 20} m and dv in {-10, 0, 10} km/h.
std::vector<CaseSpec> occupancy_settings();

constexpr std::uint64_t kDefaultPaperSeed = 157U;

/// The named grid of a scenario (cut-in: paper, jrc-high, jrc-low; cut-out and car-following:
/// jrc). False with a one-line `error` for an unknown name. `seeded` tells whether `seed` was used.
bool grid_by_name(ScenarioKind scenario, const std::string& name, std::uint64_t seed, std::vector<CaseSpec>& cases,
                  bool& seeded, std::string& error);
/// "paper, jrc-high, jrc-low" etc.: the names grid_by_name() takes for a scenario.
std::string grid_names(ScenarioKind scenario);

/// Read a case list: a CSV with a header naming at least the scenario's case
/// columns (any order, extra columns ignored); numbers parsed with strtod exactly
/// as written, each case checked by the scenario. On error returns false and sets
/// `error` to one line.
bool read_case_file(const std::string& path, ScenarioKind scenario, std::vector<CaseSpec>& cases,
                    std::string& error);
/// The cut-in case list (compatibility form).
bool read_case_file(const std::string& path, std::vector<CaseSpec>& cases, std::string& error);

}  // namespace fsmh_sim
