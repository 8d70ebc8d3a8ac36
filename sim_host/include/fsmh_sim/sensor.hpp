// fsmh-sim — an imperfect sensor between the world and the controller (host only; the library is
// unchanged): latency, Gaussian noise and dropouts, per case, seeded from the case itself so that any
// case re-runs alone with the same noise (docs/reference-simulation.md "Imperfect perception").
//
// The sensor sits between CaseRunner::perception() (what an ideal sensor reports) and the
// controller's step, in the sweep's workers and in `fsmh-sim case`; the world, the collision test
// and every output keep the truth. At every control call it measures the ideal perception:
//   - noise: each valid object's rel_x_m += N(0, sigma_x), rel_y_m += N(0, sigma_y), speed_mps +=
//     N(0, sigma_v) (with sigma_ego = 0 this is the noise of the relative speed the models compute),
//     lat_speed_mps += N(0, sigma_vy); ego_speed_mps += N(0, sigma_ego); the ego's acceleration,
//     lateral position and lateral speed are the vehicle's own and stay exact. Each noisy value is
//     clamped to the Perception's documented range (types.hpp: no negative speed), so noise alone
//     never makes an input fault;
//   - dropouts: an object slot that is not in a dropout starts one with probability `dropout`; the
//     object is then reported absent (valid = 0) for `dropout_ticks` control calls, this one included;
// and the controller sees the measurement of `latency` control calls earlier (the first measurement
// until `latency` calls have passed): all of it, or with delay_ego=0 only its object list (the ego's
// own states then from the current call). The random numbers are counter-based (SensorNoise): the noise of
// a quantity at call t of a case is the same for every model, so the models are compared on common
// random numbers, and it does not change when another sigma does.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "fsmh/types.hpp"
#include "fsmh_sim/scenario.hpp"

namespace fsmh_sim {

constexpr std::int32_t kMaxLatencyTicks = 50;
constexpr std::int32_t kMaxDropoutTicks = 1000;
constexpr double kMaxSigma = 100.0;

/// The sensor's settings (`--sensor latency=2,sigma_x=0.2,...`); the defaults are the ideal sensor.
struct SensorSpec {
    std::int32_t latency_ticks = 0;  ///< latency: control calls between measurement and use, 0..50
    double sigma_x_m = 0.0;          ///< sigma_x: objects' rel_x_m
    double sigma_y_m = 0.0;          ///< sigma_y: objects' rel_y_m
    double sigma_v_mps = 0.0;        ///< sigma_v: objects' speed_mps (the relative speed)
    double sigma_vy_mps = 0.0;       ///< sigma_vy: objects' lat_speed_mps
    double sigma_ego_mps = 0.0;      ///< sigma_ego: ego_speed_mps
    double dropout_prob = 0.0;       ///< dropout: probability per call that a dropout starts, [0, 1]
    std::int32_t dropout_ticks = 3;  ///< dropout_ticks: control calls a dropout lasts, 1..1000
    /// delay_ego: 1 (default) the whole perception is `latency` calls old, the ego's own speed,
    /// acceleration, lateral position and lateral speed included; 0 only the object list is (the ego's
    /// states are the current call's, with the current call's ego-speed noise).
    std::int32_t delay_ego = 1;
    std::uint64_t seed = 0U;         ///< seed: with the case, the seed of every case's noise
    /// False for the ideal sensor (no latency, every sigma and the dropout probability 0).
    bool active() const;
    bool operator==(const SensorSpec& other) const;
};

/// The keys of a sensor setting, as --sensor and --vary name them: latency, sigma_x, sigma_y, sigma_v,
/// sigma_vy, sigma_ego, dropout, dropout_ticks, delay_ego, seed.
const std::vector<std::string>& sensor_keys();
bool is_sensor_key(const std::string& key);
/// Sets one key (checked: integers where the key needs one, ranges above); false with one line.
bool set_sensor_value(SensorSpec& spec, const std::string& key, double value, std::string& error);
/// The value of one key (for outputs).
double sensor_value(const SensorSpec& spec, const std::string& key);
/// The unit of a key: "ticks", "m", "m/s", "1" (probability, seed).
const char* sensor_unit(const std::string& key);
/// "latency=2,sigma_x=0.2" -> spec (every key at most once); false with one line.
bool parse_sensor(const std::string& text, SensorSpec& spec, std::string& error);
/// "latency 2 ticks, sigma_x 0.2 m, ..., seed 0" (every key).
std::string sensor_text(const SensorSpec& spec);
/// {"latency_ticks": 2, "sigma_x_m": 0.2, ...} (every key).
std::string sensor_json(const SensorSpec& spec);

/// The case's own key: a 64-bit hash of its scenario and every CaseSpec value (bit patterns), not of
/// its position in a list, so a case gets the same noise in any grid, case file, --every or alone.
std::uint64_t case_key(ScenarioKind scenario, const CaseSpec& spec);

/// The sensor's random numbers, counter-based: each is a hash (the splitmix64 finaliser, Steele, Lea,
/// Flood) of the case's stream, the control call, the object slot and the quantity, so that no number
/// depends on which others were drawn: a quantity's noise at call t is the same for every model, every
/// other sigma and every validity of the other slots. Defined here (not std::normal_distribution,
/// whose output the C++ standard leaves to the library) so that every build draws the same numbers.
class SensorNoise {
public:
    /// Quantities (the `what` of the draws).
    enum Quantity : std::uint32_t { ego_speed = 0, rel_x = 1, rel_y = 2, speed = 3, lat_speed = 4, dropout = 5 };
    void seed(std::uint64_t seed, std::uint64_t case_key);
    /// 64 random bits for (call, slot, what, part).
    std::uint64_t bits(std::uint64_t call, std::uint32_t slot, std::uint32_t what, std::uint32_t part) const;
    /// Uniform in [0, 1), 53 bits.
    double uniform(std::uint64_t call, std::uint32_t slot, std::uint32_t what) const;
    /// N(0, 1): Box-Muller on two uniforms of (call, slot, what).
    double gaussian(std::uint64_t call, std::uint32_t slot, std::uint32_t what) const;

private:
    std::uint64_t stream_ = 0U;
};

/// One case's sensor: its PRNG, the dropout state of each object slot, and a fixed-capacity history of
/// measurements for the latency (no allocation per case).
class Sensor {
public:
    /// Start a case: seeds the PRNG from spec.seed and the case key, clears the history.
    void start(const SensorSpec& spec, std::uint64_t case_key);
    /// Once per control call, in call order: the perception the controller sees.
    const fsmh::Perception& see(const fsmh::Perception& truth);
    const SensorSpec& spec() const { return spec_; }

private:
    void measure(const fsmh::Perception& truth, fsmh::Perception& out);
    SensorSpec spec_{};
    SensorNoise noise_{};
    std::array<std::int32_t, fsmh::kMaxObjects> dropout_left_{};
    std::array<fsmh::Perception, static_cast<std::size_t>(kMaxLatencyTicks) + 1U> history_{};
    fsmh::Perception seen_{};  ///< delay_ego = 0: the old object list with this call's ego states
    std::int64_t calls_ = 0;
};

/// `fsmh-sim case --sensor`: run_case() with the sensor between the runner and the transport. The
/// trace's perception columns then hold what the controller saw (its world columns the truth).
CaseResult run_case_sensed(const CaseSpec& spec, const SimConfig& config, const SensorSpec& sensor,
                           Transport& transport, std::vector<TraceRow>* trace);

}  // namespace fsmh_sim
