// fsmh-sim — the imperfect sensor (see sensor.hpp).
#include "fsmh_sim/sensor.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "fnv.hpp"
#include "fsmh_sim/outputs.hpp"

namespace fsmh_sim {

namespace {

/// One key of a sensor setting: its name, unit, whether it takes whole numbers, its range, and the member.
struct SensorKey {
    const char* name;
    const char* json;
    const char* unit;
    bool whole;
    double lo;
    double hi;
};

// Ranges: latency within the history's capacity; sigmas finite and non-negative (100 m or m/s is far
// beyond any sensor worth studying); a probability; a dropout of 1..1000 calls; a seed that a double
// holds exactly (2^53) since --vary steps it as a number.
const SensorKey kKeys[] = {
    {"latency", "latency_ticks", "ticks", true, 0.0, static_cast<double>(kMaxLatencyTicks)},
    {"sigma_x", "sigma_x_m", "m", false, 0.0, kMaxSigma},
    {"sigma_y", "sigma_y_m", "m", false, 0.0, kMaxSigma},
    {"sigma_v", "sigma_v_mps", "m/s", false, 0.0, kMaxSigma},
    {"sigma_vy", "sigma_vy_mps", "m/s", false, 0.0, kMaxSigma},
    {"sigma_ego", "sigma_ego_mps", "m/s", false, 0.0, kMaxSigma},
    {"dropout", "dropout_prob", "1", false, 0.0, 1.0},
    {"dropout_ticks", "dropout_ticks", "ticks", true, 1.0, static_cast<double>(kMaxDropoutTicks)},
    {"delay_ego", "delay_ego", "1", true, 0.0, 1.0},
    {"seed", "seed", "1", true, 0.0, 9007199254740992.0},
};

const SensorKey* find_key(const std::string& name) {
    for (const SensorKey& k : kKeys) {
        if (name == k.name) {
            return &k;
        }
    }
    return nullptr;
}

std::uint64_t splitmix64(std::uint64_t& state) {
    state += 0x9E3779B97F4A7C15ULL;
    std::uint64_t z = state;
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31U);
}

double clampd(double v, double lo, double hi) { return std::max(lo, std::min(v, hi)); }

std::string number_text(double v, bool whole) {
    return whole ? std::to_string(static_cast<long long>(v)) : format_double(v);
}

}  // namespace

bool SensorSpec::active() const {
    return latency_ticks > 0 || sigma_x_m > 0.0 || sigma_y_m > 0.0 || sigma_v_mps > 0.0 || sigma_vy_mps > 0.0 ||
           sigma_ego_mps > 0.0 || dropout_prob > 0.0;
}

bool SensorSpec::operator==(const SensorSpec& o) const {
    for (const SensorKey& k : kKeys) {
        const double a = sensor_value(*this, k.name);
        const double b = sensor_value(o, k.name);
        if (std::memcmp(&a, &b, sizeof(double)) != 0) {
            return false;
        }
    }
    return true;
}

const std::vector<std::string>& sensor_keys() {
    static const std::vector<std::string> kNames = [] {
        std::vector<std::string> names;
        for (const SensorKey& k : kKeys) {
            names.emplace_back(k.name);
        }
        return names;
    }();
    return kNames;
}

bool is_sensor_key(const std::string& key) { return find_key(key) != nullptr; }

const char* sensor_unit(const std::string& key) {
    const SensorKey* k = find_key(key);
    return (k != nullptr) ? k->unit : "?";
}

bool set_sensor_value(SensorSpec& spec, const std::string& key, double value, std::string& error) {
    const SensorKey* k = find_key(key);
    if (k == nullptr) {
        error = "unknown sensor setting '" + key + "' (latency, sigma_x, sigma_y, sigma_v, sigma_vy, sigma_ego, " +
                "dropout, dropout_ticks, delay_ego, seed)";
        return false;
    }
    if (!std::isfinite(value) || value < k->lo || value > k->hi || (k->whole && std::floor(value) < value)) {
        error = "sensor " + key + " = " + format_double(value) + " is not " +
                (k->whole ? "a whole number" : "a number") + " in [" + number_text(k->lo, k->whole) + ", " +
                number_text(k->hi, k->whole) + "]" + (std::string(k->unit) == "1" ? "" : std::string(" ") + k->unit);
        return false;
    }
    if (key == "latency") {
        spec.latency_ticks = static_cast<std::int32_t>(value);
    } else if (key == "sigma_x") {
        spec.sigma_x_m = value;
    } else if (key == "sigma_y") {
        spec.sigma_y_m = value;
    } else if (key == "sigma_v") {
        spec.sigma_v_mps = value;
    } else if (key == "sigma_vy") {
        spec.sigma_vy_mps = value;
    } else if (key == "sigma_ego") {
        spec.sigma_ego_mps = value;
    } else if (key == "dropout") {
        spec.dropout_prob = value;
    } else if (key == "dropout_ticks") {
        spec.dropout_ticks = static_cast<std::int32_t>(value);
    } else if (key == "delay_ego") {
        spec.delay_ego = static_cast<std::int32_t>(value);
    } else {
        spec.seed = static_cast<std::uint64_t>(value);
    }
    return true;
}

double sensor_value(const SensorSpec& spec, const std::string& key) {
    if (key == "latency") {
        return static_cast<double>(spec.latency_ticks);
    }
    if (key == "sigma_x") {
        return spec.sigma_x_m;
    }
    if (key == "sigma_y") {
        return spec.sigma_y_m;
    }
    if (key == "sigma_v") {
        return spec.sigma_v_mps;
    }
    if (key == "sigma_vy") {
        return spec.sigma_vy_mps;
    }
    if (key == "sigma_ego") {
        return spec.sigma_ego_mps;
    }
    if (key == "dropout") {
        return spec.dropout_prob;
    }
    if (key == "dropout_ticks") {
        return static_cast<double>(spec.dropout_ticks);
    }
    if (key == "delay_ego") {
        return static_cast<double>(spec.delay_ego);
    }
    return static_cast<double>(spec.seed);
}

bool parse_sensor(const std::string& text, SensorSpec& spec, std::string& error) {
    if (text.empty()) {
        error = "--sensor needs KEY=VALUE[,KEY=VALUE...], e.g. latency=2,sigma_x=0.2,sigma_v=0.1,dropout=0.05";
        return false;
    }
    std::vector<std::string> seen;
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t comma = text.find(',', start);
        const std::string item = text.substr(start, (comma == std::string::npos) ? std::string::npos : comma - start);
        const std::size_t eq = item.find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 >= item.size()) {
            error = "--sensor item '" + item + "' is not KEY=VALUE";
            return false;
        }
        const std::string key = item.substr(0, eq);
        const std::string value_text = item.substr(eq + 1);
        if (std::find(seen.begin(), seen.end(), key) != seen.end()) {
            error = "--sensor names '" + key + "' twice";
            return false;
        }
        seen.push_back(key);
        char* end = nullptr;
        const double value = std::strtod(value_text.c_str(), &end);
        if (end == nullptr || *end != '\0') {
            error = "--sensor " + key + " needs a number, not '" + value_text + "'";
            return false;
        }
        if (!set_sensor_value(spec, key, value, error)) {
            return false;
        }
        if (comma == std::string::npos) {
            break;
        }
        start = comma + 1;
    }
    return true;
}

std::string sensor_text(const SensorSpec& spec) {
    std::string out;
    for (const SensorKey& k : kKeys) {
        const std::string unit = k.unit;
        out += (out.empty() ? "" : ", ") + std::string(k.name) + " " + number_text(sensor_value(spec, k.name), k.whole) +
               ((unit == "1") ? "" : " " + unit);
    }
    return out;
}

std::string sensor_json(const SensorSpec& spec) {
    std::string out = "{";
    bool first = true;
    for (const SensorKey& k : kKeys) {
        out += (first ? "\"" : ", \"") + std::string(k.json) + "\": " + number_text(sensor_value(spec, k.name), k.whole);
        first = false;
    }
    return out + "}";
}

std::uint64_t case_key(ScenarioKind scenario, const CaseSpec& spec) {
    // FNV-1a over the scenario and the bit pattern of every CaseSpec value, in declaration order.
    Fnv64 h;
    h.integer(static_cast<std::uint64_t>(scenario));
    const double values[] = {spec.ego_kmh,          spec.cutin_kmh,          spec.long_dist_m,
                             spec.lat_vel_mps,      spec.velocity_kmh,       spec.front_distance_m,
                             spec.lateral_velocity_mps, spec.max_deceleration_g, spec.initial_distance_m};
    for (const double v : values) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, &v, sizeof(bits));
        h.integer(bits);
    }
    return h.value();
}

void SensorNoise::seed(std::uint64_t seed, std::uint64_t key) {
    // The case's stream: the spec's seed and the case key, mixed so that neighbouring seeds or keys
    // give unrelated streams.
    std::uint64_t state = seed;
    stream_ = splitmix64(state) ^ key;
}

std::uint64_t SensorNoise::bits(std::uint64_t call, std::uint32_t slot, std::uint32_t what, std::uint32_t part) const {
    // call < 2^40 (far beyond any case), slot < 2^8, what < 2^8, part < 2^8: one counter, hashed twice.
    std::uint64_t counter = (call << 24U) | (static_cast<std::uint64_t>(slot & 0xFFU) << 16U) |
                            (static_cast<std::uint64_t>(what & 0xFFU) << 8U) | static_cast<std::uint64_t>(part & 0xFFU);
    std::uint64_t inner = splitmix64(counter);
    std::uint64_t outer = stream_ ^ inner;
    return splitmix64(outer);
}

double SensorNoise::uniform(std::uint64_t call, std::uint32_t slot, std::uint32_t what) const {
    return static_cast<double>(bits(call, slot, what, 0U) >> 11U) * 0x1.0p-53;
}

double SensorNoise::gaussian(std::uint64_t call, std::uint32_t slot, std::uint32_t what) const {
    const double u1 = 1.0 - static_cast<double>(bits(call, slot, what, 0U) >> 11U) * 0x1.0p-53;  // (0, 1]
    const double u2 = static_cast<double>(bits(call, slot, what, 1U) >> 11U) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

void Sensor::start(const SensorSpec& spec, std::uint64_t key) {
    spec_ = spec;
    noise_.seed(spec.seed, key);
    dropout_left_.fill(0);
    calls_ = 0;
}

void Sensor::measure(const fsmh::Perception& truth, fsmh::Perception& out) {
    using fsmh::InputRanges;
    using Q = SensorNoise::Quantity;
    const auto call = static_cast<std::uint64_t>(calls_);
    // A noise term is drawn only where its sigma is not 0: the others' numbers do not depend on it.
    auto noisy = [this, call](double value, double sigma, std::uint32_t slot, std::uint32_t what, double lo, double hi) {
        return (sigma > 0.0) ? clampd(value + sigma * noise_.gaussian(call, slot, what), lo, hi) : value;
    };
    out = truth;
    out.ego_speed_mps = static_cast<fsmh::real_t>(noisy(static_cast<double>(truth.ego_speed_mps), spec_.sigma_ego_mps,
                                                        0U, Q::ego_speed, 0.0,
                                                        static_cast<double>(InputRanges::ego_speed_max_mps)));
    const double x_max = static_cast<double>(InputRanges::rel_x_abs_max_m);
    const double y_max = static_cast<double>(InputRanges::rel_y_abs_max_m);
    const double v_max = static_cast<double>(InputRanges::target_speed_max_mps);
    const double vy_max = static_cast<double>(InputRanges::lat_speed_abs_max_mps);
    for (std::size_t k = 0; k < fsmh::kMaxObjects; ++k) {
        const auto slot = static_cast<std::uint32_t>(k);
        // Every slot's dropout state advances at every call, whether the slot holds an object or not.
        bool missing = false;
        if (dropout_left_[k] > 0) {
            --dropout_left_[k];
            missing = true;
        } else if (spec_.dropout_prob > 0.0 && noise_.uniform(call, slot, Q::dropout) < spec_.dropout_prob) {
            dropout_left_[k] = spec_.dropout_ticks - 1;
            missing = true;
        } else {
            // reported
        }
        fsmh::Object& o = out.objects[k];
        if (o.valid == 0U) {
            continue;
        }
        if (missing) {
            o.valid = 0U;
            continue;
        }
        o.rel_x_m = static_cast<fsmh::real_t>(noisy(static_cast<double>(o.rel_x_m), spec_.sigma_x_m, slot, Q::rel_x,
                                                    -x_max, x_max));
        o.rel_y_m = static_cast<fsmh::real_t>(noisy(static_cast<double>(o.rel_y_m), spec_.sigma_y_m, slot, Q::rel_y,
                                                    -y_max, y_max));
        o.speed_mps = static_cast<fsmh::real_t>(noisy(static_cast<double>(o.speed_mps), spec_.sigma_v_mps, slot,
                                                      Q::speed, 0.0, v_max));
        o.lat_speed_mps = static_cast<fsmh::real_t>(noisy(static_cast<double>(o.lat_speed_mps), spec_.sigma_vy_mps,
                                                          slot, Q::lat_speed, -vy_max, vy_max));
    }
}

const fsmh::Perception& Sensor::see(const fsmh::Perception& truth) {
    const auto ring = static_cast<std::int64_t>(spec_.latency_ticks) + 1;
    const fsmh::Perception& now = history_[static_cast<std::size_t>(calls_ % ring)];
    measure(truth, history_[static_cast<std::size_t>(calls_ % ring)]);
    const std::int64_t used = std::max<std::int64_t>(calls_ - spec_.latency_ticks, 0);
    ++calls_;
    const fsmh::Perception& old = history_[static_cast<std::size_t>(used % ring)];
    if (spec_.delay_ego != 0 || &old == &now) {
        return old;
    }
    // Only the object list is old: the ego's own states (and the lanes' flags) are this call's.
    seen_ = old;
    seen_.ego_speed_mps = now.ego_speed_mps;
    seen_.ego_accel_mps2 = now.ego_accel_mps2;
    seen_.ego_lat_pos_m = now.ego_lat_pos_m;
    seen_.ego_lat_speed_mps = now.ego_lat_speed_mps;
    seen_.left_lane_free = now.left_lane_free;
    seen_.right_lane_free = now.right_lane_free;
    return seen_;
}

CaseResult run_case_sensed(const CaseSpec& spec, const SimConfig& config, const SensorSpec& sensor_spec,
                           Transport& transport, std::vector<TraceRow>* trace) {
    CaseRunner runner(spec, config, trace);
    Sensor sensor;
    sensor.start(sensor_spec, case_key(config.scenario, spec));
    transport.begin_case(0, config.model);
    const std::uint8_t active = 1U;
    while (!runner.done()) {
        const fsmh::Perception& seen = sensor.see(runner.perception());
        fsmh::Command cmd{};
        const std::int32_t tick = runner.tick();
        if (!transport.exchange(1, &active, &tick, &seen, &cmd)) {
            CaseResult failed;
            failed.ok = false;
            return failed;
        }
        // apply() records the called index first (CaseRunner::record), then the indices without a call.
        const std::size_t row = (trace != nullptr) ? trace->size() : 0U;
        runner.apply(cmd);
        if (trace != nullptr && row < trace->size()) {
            (*trace)[row].perception = seen;
        }
    }
    return runner.finish();
}

}  // namespace fsmh_sim
