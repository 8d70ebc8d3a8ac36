// PositionMemo: the memoised position offsets equal preroll_positions() (the reference's profile
// helper, docs/reference-simulation.md "Profiles") bit for bit, whatever order the cases ask for
// speeds and pre-roll lengths in, and offsets handed out earlier stay valid and unchanged when a
// later case outgrows a table.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <vector>

#include "fsmh_sim/world.hpp"

using fsmh_sim::PositionMemo;
using fsmh_sim::preroll_positions;

namespace {

std::uint64_t bits(double v) {
    std::uint64_t b = 0;
    std::memcpy(&b, &v, sizeof b);
    return b;
}

/// The reference's offsets: preroll_positions() of n copies of `speed` from p0 = 0.
std::vector<double> reference_offsets(double speed, std::size_t n_pre, std::size_t n, double rate) {
    std::vector<double> pos;
    preroll_positions(std::vector<double>(n, speed), n_pre, 0.0, rate, pos);
    return pos;
}

/// Index of the first sample whose bits differ, or n when all agree.
std::size_t first_difference(const double* got, const std::vector<double>& want) {
    for (std::size_t k = 0; k < want.size(); ++k) {
        if (bits(got[k]) != bits(want[k])) {
            return k;
        }
    }
    return want.size();
}

struct Ask {
    double speed;
    std::size_t n_pre;
    std::size_t longer = 0U;  ///< samples past the horizon's (the table's main part must grow)
};

}  // namespace

TEST_CASE("position memo: constant-speed offsets equal preroll_positions bit for bit in any order", "[world]") {
    // Pre-roll lengths growing (each outgrows the table), shrinking and repeated; two speeds
    // interleaved as a cut-in case asks for them (the car's, then the ego's), a zero speed, a speed
    // with no short binary form; 10 Hz (350 main samples) and 100 Hz (3,500).
    const std::vector<Ask> asks = {{25.0, 0U},      {100.0 / 3.6, 0U}, {25.0, 6U},   {100.0 / 3.6, 6U},
                                   {25.0, 3U},      {100.0 / 3.6, 3U}, {25.0, 40U},  {100.0 / 3.6, 40U},
                                   {25.0, 134U},    {100.0 / 3.6, 1U}, {0.0, 7U},    {0.0, 0U},
                                   {1.0 / 3.0, 9U}, {25.0, 7U},        {25.0, 135U}, {100.0 / 3.6, 300U},
                                   {25.0, 3U, 40U}, {25.0, 135U, 2U},  {25.0, 5U}};
    for (const double rate : {10.0, 100.0}) {
        const std::size_t n_main = (rate < 50.0) ? 350U : 3500U;
        PositionMemo memo;
        struct Kept {
            const double* offsets;
            std::vector<double> want;
        };
        std::vector<Kept> kept;
        for (const Ask& a : asks) {
            const std::size_t n = a.n_pre + 1U + n_main + a.longer;
            const double* got = memo.constant_speed(a.speed, a.n_pre, n, rate);
            const std::vector<double> want = reference_offsets(a.speed, a.n_pre, n, rate);
            INFO("rate " << rate << " Hz, speed " << a.speed << " m/s, pre-roll " << a.n_pre);
            CHECK(first_difference(got, want) == want.size());
            kept.push_back({got, want});
        }
        // Every window handed out still reads the same values after the tables grew.
        for (std::size_t i = 0; i < kept.size(); ++i) {
            INFO("rate " << rate << " Hz, ask " << i);
            CHECK(first_difference(kept[i].offsets, kept[i].want) == kept[i].want.size());
        }
    }
}

TEST_CASE("position memo: the lateral pre-roll's offsets equal preroll_positions of the ramp", "[world]") {
    // The cut-in's pre-roll lateral speeds are k * (-step) for k < n_pre (the 1.5 m/s^2 ramp).
    for (const double rate : {10.0, 100.0}) {
        const double step = 1.5 / rate;
        PositionMemo memo;
        std::vector<std::pair<const double*, std::vector<double>>> kept;
        for (const std::size_t n_pre : {6U, 0U, 14U, 1U, 6U, 134U, 27U}) {
            std::vector<double> ramp(n_pre + 1U, 0.0);
            for (std::size_t k = 0; k < n_pre; ++k) {
                ramp[k] = static_cast<double>(k) * (-step);
            }
            std::vector<double> pos;
            preroll_positions(ramp, n_pre, 0.0, rate, pos);
            pos.resize(n_pre);  // the pre-roll samples only
            const double* got = memo.lateral_preroll(n_pre, step, rate);
            INFO("rate " << rate << " Hz, pre-roll " << n_pre);
            CHECK(first_difference(got, pos) == pos.size());
            kept.emplace_back(got, pos);
        }
        for (const auto& k : kept) {
            CHECK(first_difference(k.first, k.second) == k.second.size());
        }
    }
}
