// fsmh-sim — the simulated world of one case: the vehicles' per-sample tracks
// and the profile helpers of the public reference (docs/reference-simulation.md
// "Profiles"), reproduced operation for operation so that positions agree bit
// for bit. Host only; the buffers keep their capacity from case to case.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <tuple>
#include <vector>

namespace fsmh_sim {

/// One vehicle's per-sample state. The others' tracks are open loop
/// (precomputed); the ego's is precomputed too and overwritten sample by sample
/// by the closed loop (index i+1 after the control call at index i), exactly as
/// the reference overwrites its profile arrays.
struct Track {
    std::vector<double> x, y, vx, vy;
    double length_m = 4.3;
    double width_m = 1.9;
    void resize(std::size_t n);
};

constexpr std::size_t kMaxOtherVehicles = 3U;

/// Memo of the position offsets of preroll_positions() for a constant speed: position k is
/// offsets[k] + p0, bit for bit (the same operations, with the addition of p0 last, which is
/// commutative). Many cases share a speed and a pre-roll length; their running sums are computed
/// once per worker. Host only.
///
/// At a constant speed the offset of sample n_pre + j depends on j alone (the pre-roll's backward
/// sum adds -v / rate once per sample away from n_pre, the main part's running sum v once per
/// sample after it), so one table per (speed, rate) serves every pre-roll length: the offsets of
/// a case are a window into it. A grid's cases vary the cut-in's lateral speed (so the pre-roll
/// length) innermost and the speeds in outer loops; keyed by (speed, rate) alone, the two lookups
/// of a case almost always hit the last two tables.
class PositionMemo {
public:
    /// offsets[k] of preroll_positions(n copies of speed, n_pre, 0.0, rate) for k < n; valid
    /// while the memo lives (a table outgrown by a later case is kept, not freed).
    const double* constant_speed(double speed, std::size_t n_pre, std::size_t n, double rate);
    /// The cut-in's pre-roll lateral speeds k * (-step) for k < n_pre, summed backwards (offsets of p0);
    /// n_pre values, valid while the memo lives.
    const double* lateral_preroll(std::size_t n_pre, double step, double rate);

private:
    using Key = std::tuple<std::uint64_t, std::uint64_t>;  // bit patterns: (speed or step, rate)
    struct SpeedTable {
        std::size_t pre = 0U;       ///< samples before the one of offset 0 (the longest pre-roll so far)
        std::vector<double> value;  ///< value[pre + j]: the offset of sample n_pre + j
    };
    struct LateralTables {
        std::vector<std::vector<double>> by_pre;  ///< by_pre[n_pre]: the n_pre offsets (empty until made)
    };
    SpeedTable& speed_table(const Key& key);
    std::map<Key, SpeedTable> speed_;
    std::map<Key, LateralTables> lateral_;
    std::vector<std::vector<double>> outgrown_;  ///< tables replaced by longer ones (pointers into them live on)
    // The last two speed tables (a cut-in case asks for the car's speed and the ego's; map nodes never
    // move) and the last lateral one.
    std::array<Key, 2> recent_speed_key_{};
    std::array<SpeedTable*, 2> recent_speed_{};
    Key last_lateral_key_{};
    LateralTables* last_lateral_ = nullptr;
};

struct World;

/// A scenario whose tracks are written on demand (the cut-in: most cases end, or are settled, long
/// before the horizon, and writing every sample of every track was a fifth of a case's work):
/// `fill(w, from, to)` writes samples [from, to) of every track and of ego_ay, exactly the values
/// a full build would have written, in order (`from` is where the last call stopped: running sums
/// resume). The inputs it needs and the running sums live here.
struct DeferredFill {
    void (*fill)(World& w, std::size_t from, std::size_t to) = nullptr;  ///< nullptr: built in full
    double ego_speed_mps = 0.0;
    double car_speed_mps = 0.0;
    double car_lat_speed_mps = 0.0;
    double car_x0_m = 0.0;
    double car_y0_m = 0.0;
    double ramp_step_mps = 0.0;
    double rate_hz = 0.0;
    double lateral_samples = 0.0;  ///< m_lat: the car moves laterally for this many main samples
    double car_lat_running = 0.0;  ///< the running sum of the car's main-part lateral speed so far
    const double* car_x_offsets = nullptr;          ///< PositionMemo::constant_speed, n_samples values
    const double* car_y_preroll_offsets = nullptr;  ///< PositionMemo::lateral_preroll, n_preroll values
    const double* ego_x_offsets = nullptr;          ///< PositionMemo::constant_speed, n_samples values
};

struct World {
    std::size_t n_samples = 0U;  ///< length of every track
    std::size_t n_loop = 0U;     ///< loop indices 0 .. n_loop - 1 (the last sample is never a loop index)
    std::size_t n_preroll = 0U;  ///< cut-in: pre-roll samples before the cut-in's lateral motion
    Track ego;
    std::vector<double> ego_ay;  ///< lateral acceleration applied between samples (fsmh's lateral models)
    std::array<Track, kMaxOtherVehicles> others{};
    std::size_t n_others = 0U;
    std::array<bool, kMaxOtherVehicles> frozen{};  ///< cut-out: the vehicle crashed and stands still
    bool recorded_first_call = false;             ///< cut-out: the reference's PFS/CFS of the first call are kept
    PositionMemo memo;                            ///< kept across cases
    /// Samples [0, filled) of every track and of ego_ay hold their values, and so does the last
    /// sample (n_samples - 1); the others are written by ensure() before anything reads them.
    std::size_t filled = 0U;
    DeferredFill deferred;

    /// Make samples [0, end) valid (end is clamped to the last sample, which is always valid).
    void ensure(std::size_t end) {
        if (end > filled) {
            fill_to(end);
        }
    }
    void fill_to(std::size_t end);
};

/// Python's float floor division (a // b) for b > 0 (the reference's profile lengths).
double python_floor_div(double a, double b);

/// The reference's "constant / decelerating profile" from x0, y0 (docs/reference-simulation.md):
/// speed[k] = v0 - (k a)/rate, negatives replaced by 0; lateral speed 0; position = running sum
/// of speed / rate + x0 (sample 0 already holds x0 + v0/rate); lateral position y0.
void decelerating_profile(Track& t, std::size_t n, double rate, double x0, double y0, double v0, double decel);

/// The reference's "cut-in / cut-out profile": constant speed v0; lateral speed vy for the first
/// int(|rate y0| // |vy| + 1) samples, then 0 (vy = 0: all 0); positions as running sums / rate + x0, y0.
void lane_change_profile(Track& t, std::size_t n, double rate, double x0, double y0, double v0, double vy);

/// Positions of the cut-in with its pre-roll (docs/reference-simulation.md "The cut-in's trajectory"):
/// pre-roll samples summed backwards from p0 (sample k is p0 + sum_{j=k}^{n-1} (-v_j/rate)), then p0
/// itself, then the main profile as the running sum of speed / rate + p0.
void preroll_positions(const std::vector<double>& v, std::size_t n_pre, double p0, double rate,
                       std::vector<double>& pos);

}  // namespace fsmh_sim
