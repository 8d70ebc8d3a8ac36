// fsmh-sim — the simulated world of one case: the vehicles' per-sample tracks
// and the profile helpers of the public reference (docs/reference-simulation.md
// "Profiles"), reproduced operation for operation so that positions agree bit
// for bit. Host only; the buffers keep their capacity from case to case.
#pragma once

#include <array>
#include <cstddef>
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
