// Collision geometry and TTC with hand-computed cases (docs/reference-simulation.md step 4 and
// "Outputs per case"). Vehicles 4.3 m x 1.9 m: half sizes 2.15 and 0.95.
#include <catch2/catch.hpp>

#include <cmath>

#include "fsmh_sim/geometry.hpp"

using fsmh_sim::footprints_overlap;
using fsmh_sim::ttc_sample;

namespace {
constexpr double L = 4.3;
constexpr double W = 1.9;
}  // namespace

TEST_CASE("footprints: touching is not overlapping", "[geometry]") {
    // Bumper to bumper: |dx| = 4.3 -> (4.3 - 2.15) - 2.15 = 0, not < 0.
    CHECK_FALSE(footprints_overlap(4.3, 0.0, L, W, L, W));
    CHECK_FALSE(footprints_overlap(-4.3, 0.0, L, W, L, W));
    // Side by side, edges touching: |dy| = 1.9 -> (1.9 - 0.95) - 0.95 = 0.
    CHECK_FALSE(footprints_overlap(0.0, 1.9, L, W, L, W));
    // Corner to corner.
    CHECK_FALSE(footprints_overlap(4.3, 1.9, L, W, L, W));
}

TEST_CASE("footprints: overlapping", "[geometry]") {
    // dx = 3, dy = 1: (3 - 4.3) = -1.3 < 0 and (1 - 1.9) = -0.9 < 0.
    CHECK(footprints_overlap(3.0, 1.0, L, W, L, W));
    // Nearly touching corners: dx = 4.29, dy = 1.89.
    CHECK(footprints_overlap(4.29, -1.89, L, W, L, W));
    // Same position.
    CHECK(footprints_overlap(0.0, 0.0, L, W, L, W));
    // Different sizes: a 10 m truck 2.5 m wide: dx = 7 < 2.15 + 5 = 7.15 and dy = 2.1 < 0.95 + 1.25 = 2.2;
    // dx = 7.2 > 7.15 is clear.
    CHECK(footprints_overlap(7.0, 2.1, L, W, 10.0, 2.5));
    CHECK_FALSE(footprints_overlap(7.2, 2.1, L, W, 10.0, 2.5));
}

TEST_CASE("footprints: passing side by side or behind", "[geometry]") {
    // Alongside in the next lane: dy = 3.5 -> 3.5 - 1.9 = 1.6 > 0.
    CHECK_FALSE(footprints_overlap(0.0, 3.5, L, W, L, W));
    // Overlapping lanes but far apart: dx = 20.
    CHECK_FALSE(footprints_overlap(20.0, 0.5, L, W, L, W));
    CHECK_FALSE(footprints_overlap(-20.0, 0.5, L, W, L, W));
}

TEST_CASE("TTC: closing target ahead, lateral approach", "[ttc]") {
    // h = (24.3 - 0) - 4.3 = 20, du = 30 - 20 = 10 -> ttc_lon = 2.
    // g_y = (3.5 - 0.95) - 0.95 = 1.6, s = -(-1) = 1 -> ttc_lat = 1.6.
    // max(2, 1.6) = 2.
    CHECK(ttc_sample(24.3, 0.0, 3.5, 0.0, 30.0, 20.0, -1.0, L, W) == Approx(2.0).margin(1e-12));
    // Lateral slower: s = 0.25 -> 1.6/0.25 = 6.4 -> capped at 4; max(2, 4) = 4.
    CHECK(ttc_sample(24.3, 0.0, 3.5, 0.0, 30.0, 20.0, -0.25, L, W) == Approx(4.0).margin(1e-12));
    // Far: h = 100 -> 100/10 = 10 -> capped 4; in lane (g_y < 0) -> ttc_lat 0; max = 4.
    CHECK(ttc_sample(104.3, 0.0, 0.0, 0.0, 30.0, 20.0, 0.0, L, W) == Approx(4.0).margin(1e-12));
    // In lane, h = 5, du = 10 -> 0.5.
    CHECK(ttc_sample(9.3, 0.0, 0.2, 0.0, 30.0, 20.0, 0.0, L, W) == Approx(0.5).margin(1e-12));
}

TEST_CASE("TTC: opening, touching, overlapping and passed", "[ttc]") {
    // Opening (du = -5 < 0): ttc_lon = 4 whatever h; in lane -> max(4, 0) = 4.
    CHECK(ttc_sample(20.0, 0.0, 0.0, 0.0, 20.0, 25.0, 0.0, L, W) == Approx(4.0).margin(1e-12));
    // Bumpers touching: h = 0 -> in (-8.6, 0] -> 0; in lane -> 0.
    CHECK(ttc_sample(4.3, 0.0, 0.0, 0.0, 30.0, 20.0, 0.0, L, W) == Approx(0.0).margin(1e-12));
    // Overlapping: h = -2.3 -> 0.
    CHECK(ttc_sample(2.0, 0.0, 0.5, 0.0, 30.0, 20.0, 0.0, L, W) == Approx(0.0).margin(1e-12));
    // Passed: h = -10 - 4.3 = -14.3 < -8.6 -> 10.
    CHECK(ttc_sample(-10.0, 0.0, 0.0, 0.0, 30.0, 20.0, 0.0, L, W) == Approx(10.0).margin(1e-12));
    // Equal speeds, target ahead: h/0 = inf -> min(inf, 4) = 4.
    CHECK(ttc_sample(20.0, 0.0, 0.0, 0.0, 20.0, 20.0, 0.0, L, W) == Approx(4.0).margin(1e-12));
    // Equal speeds, bumpers touching: 0/0 = NaN, then h in (-8.6, 0] -> 0.
    CHECK(ttc_sample(4.3, 0.0, 0.0, 0.0, 20.0, 20.0, 0.0, L, W) == Approx(0.0).margin(1e-12));
    // Beside, still laterally: s = 0 -> 0.001: 1.6/0.001 = 1600 -> 4; h = -4.3 -> 0; max = 4.
    CHECK(ttc_sample(0.0, 0.0, 3.5, 0.0, 30.0, 20.0, 0.0, L, W) == Approx(4.0).margin(1e-12));
}
