// fsmh tests — a deterministic, allocation-free source of varied Perceptions.
//
// Used by tests/alloc (counting allocations across 100k steps), the
// determinism test in tests/lib and the step benchmark in tests/bench.
//
// Nothing here allocates: the generator is a xorshift64* PRNG plus a small
// "episode" world (a target ahead, in the ego lane, behind, or cutting in from
// an adjacent lane, or no target at all) integrated open or closed loop. On a
// configurable share of ticks the emitted Perception is corrupted (NaN, +-inf,
// out-of-range values, flags other than 0/1) so the fault paths run too; the
// corruption is applied to the emitted copy only, never to the episode state.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "fsmh/controllers.hpp"
#include "fsmh/types.hpp"

namespace fsmh_test {

using fsmh::real_t;

/// xorshift64* (Vigna). Deterministic on every platform; state must be non-zero.
class XorShift64 {
public:
    explicit XorShift64(std::uint64_t seed) noexcept : s_((seed != 0U) ? seed : 0x9E3779B97F4A7C15ULL) {}

    std::uint64_t next() noexcept {
        s_ ^= s_ >> 12U;
        s_ ^= s_ << 25U;
        s_ ^= s_ >> 27U;
        return s_ * 0x2545F4914F6CDD1DULL;
    }
    /// Uniform in [0, 1), 53 random bits.
    double unit() noexcept { return static_cast<double>(next() >> 11U) * (1.0 / 9007199254740992.0); }
    double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * unit(); }
    /// Uniform integer in [0, n).
    std::uint32_t below(std::uint32_t n) noexcept {
        return static_cast<std::uint32_t>((next() >> 32U) % static_cast<std::uint64_t>(n));
    }
    /// True with probability num/den.
    bool chance(std::uint32_t num, std::uint32_t den) noexcept { return below(den) < num; }

private:
    std::uint64_t s_;
};

inline real_t r(double v) noexcept { return static_cast<real_t>(v); }

/// A cut-in from the left lane, in range and threatening: used as a base by tests and the benchmark.
inline fsmh::Perception cut_in_perception(double ego_speed, double lead_speed, double rel_x, double rel_y,
                                          double lead_lat_speed) noexcept {
    fsmh::Perception in{};
    in.ego_speed_mps = r(ego_speed);
    in.ego_accel_mps2 = r(0.0);
    in.ego_lat_pos_m = r(0.0);
    in.ego_lat_speed_mps = r(0.0);
    in.objects[0].valid = 1U;
    in.objects[0].rel_x_m = r(rel_x);
    in.objects[0].rel_y_m = r(rel_y);
    in.objects[0].speed_mps = r(lead_speed);
    in.objects[0].lat_speed_mps = r(lead_lat_speed);
    in.objects[0].length_m = r(4.3);
    in.objects[0].width_m = r(1.9);
    in.left_lane_free = 1U;
    in.right_lane_free = 1U;
    return in;
}

/// Varied input stream. Call next() for the Perception of this tick; in closed
/// loop, call feedback() with the controller's Command afterwards so the ego
/// follows the commanded ax/ay (otherwise the ego keeps its episode motion).
class InputStream {
public:
    struct Config {
        std::uint32_t fault_permille = 30U;        ///< share of ticks with a corrupted field
        std::uint32_t dropout_permille = 20U;      ///< share of ticks with target_present = 0
        std::uint32_t min_episode_ticks = 10U;
        std::uint32_t max_episode_ticks = 160U;
    };

    explicit InputStream(std::uint64_t seed) noexcept : InputStream(seed, Config{}) {}
    InputStream(std::uint64_t seed, const Config& cfg) noexcept : rng_(seed), cfg_(cfg) { new_episode(); }

    fsmh::Perception next() noexcept {
        if (ticks_left_ == 0U) {
            new_episode();
        }
        --ticks_left_;
        fsmh::Perception in{};
        in.ego_speed_mps = r(ego_speed_);
        in.ego_accel_mps2 = r(ego_accel_);
        in.ego_lat_pos_m = r(ego_y_);
        in.ego_lat_speed_mps = r(ego_vy_);
        in.objects[0].valid = has_target_ ? 1U : 0U;
        if (has_target_) {
            in.objects[0].rel_x_m = r(tgt_x_ - ego_x_);
            in.objects[0].rel_y_m = r(tgt_y_ - ego_y_);
            in.objects[0].speed_mps = r(tgt_speed_);
            in.objects[0].lat_speed_mps = r(tgt_vy_);
            in.objects[0].length_m = r(tgt_len_);
            in.objects[0].width_m = r(tgt_wid_);
        } else if (rng_.chance(1U, 2U)) {
            // Absent target with garbage in its fields: must be ignored, not a fault.
            in.objects[0].rel_x_m = std::numeric_limits<real_t>::quiet_NaN();
            in.objects[0].width_m = r(-1.0);
        } else {
            // absent target, zeroed fields
        }
        in.left_lane_free = left_free_ ? 1U : 0U;
        in.right_lane_free = right_free_ ? 1U : 0U;
        if (rng_.chance(cfg_.dropout_permille, 1000U)) {
            in.objects[0].valid = 0U;
        }
        if (rng_.chance(cfg_.fault_permille, 1000U)) {
            corrupt(in);
        }
        advance_world();
        return in;
    }

    /// Closed loop: the ego follows the command (fault commands included: they brake).
    void feedback(const fsmh::Command& c) noexcept {
        const double ax = static_cast<double>(c.ax_mps2);
        const double ay = static_cast<double>(c.ay_mps2);
        if (std::isfinite(ax) && std::isfinite(ay)) {
            ego_accel_ = clampd(ax, -50.0, 50.0);
            ego_ay_ = clampd(ay, -10.0, 10.0);
        }
    }

    std::uint64_t episodes() const noexcept { return episodes_; }

private:
    static double clampd(double v, double lo, double hi) noexcept { return (v < lo) ? lo : ((v > hi) ? hi : v); }

    void new_episode() noexcept {
        ++episodes_;
        ticks_left_ = cfg_.min_episode_ticks + rng_.below(cfg_.max_episode_ticks - cfg_.min_episode_ticks + 1U);
        ego_x_ = 0.0;
        ego_speed_ = rng_.uniform(0.0, 40.0);
        ego_accel_ = 0.0;
        ego_ay_ = 0.0;
        ego_y_ = rng_.chance(1U, 4U) ? rng_.uniform(-1.5, 1.5) : 0.0;
        ego_vy_ = rng_.chance(1U, 5U) ? rng_.uniform(-1.0, 1.0) : 0.0;
        tgt_len_ = rng_.uniform(3.0, 12.0);
        tgt_wid_ = rng_.uniform(1.6, 2.6);
        tgt_vy_ = 0.0;
        left_free_ = !rng_.chance(1U, 4U);
        right_free_ = !rng_.chance(1U, 3U);
        has_target_ = true;
        switch (rng_.below(6U)) {
            case 0U:  // free road
                has_target_ = false;
                break;
            case 1U:  // lead far ahead in the ego lane
                tgt_x_ = rng_.uniform(60.0, 300.0);
                tgt_y_ = rng_.uniform(-0.3, 0.3);
                tgt_speed_ = rng_.uniform(0.0, 40.0);
                break;
            case 2U:  // close, slower lead in the ego lane (braking)
                tgt_x_ = rng_.uniform(5.0, 60.0);
                tgt_y_ = rng_.uniform(-0.5, 0.5);
                tgt_speed_ = ego_speed_ * rng_.uniform(0.0, 0.9);
                break;
            case 3U:  // target behind the ego
                tgt_x_ = rng_.uniform(-80.0, -3.0);
                tgt_y_ = rng_.uniform(-4.0, 4.0);
                tgt_speed_ = rng_.uniform(0.0, 50.0);
                break;
            default: {  // cut-in from an adjacent lane (cases 4, 5: the most interesting)
                const double side = rng_.chance(1U, 2U) ? 1.0 : -1.0;
                tgt_x_ = rng_.uniform(2.0, 50.0);
                tgt_y_ = side * rng_.uniform(2.5, 4.0);
                tgt_speed_ = ego_speed_ * rng_.uniform(0.3, 1.05);
                tgt_vy_ = -side * rng_.uniform(0.2, 2.5);
                break;
            }
        }
    }

    void advance_world() noexcept {
        const double dt = 0.1;
        ego_speed_ = clampd(ego_speed_ + ego_accel_ * dt, 0.0, 100.0);
        ego_vy_ = clampd(ego_vy_ + ego_ay_ * dt, -20.0, 20.0);
        ego_x_ += ego_speed_ * dt;
        ego_y_ = clampd(ego_y_ + ego_vy_ * dt, -20.0, 20.0);
        if (has_target_) {
            tgt_x_ += tgt_speed_ * dt;
            // The cut-in stops at its new lane centre (y = 0).
            const double y_next = tgt_y_ + tgt_vy_ * dt;
            if ((tgt_y_ > 0.0) != (y_next > 0.0)) {
                tgt_y_ = 0.0;
                tgt_vy_ = 0.0;
            } else {
                tgt_y_ = y_next;
            }
            if ((tgt_x_ - ego_x_ > 990.0) || (tgt_x_ - ego_x_ < -990.0)) {
                ticks_left_ = 0U;  // left the range: next episode
            }
        }
    }

    real_t bad_value() noexcept {
        switch (rng_.below(6U)) {
            case 0U:
                return std::numeric_limits<real_t>::quiet_NaN();
            case 1U:
                return std::numeric_limits<real_t>::infinity();
            case 2U:
                return -std::numeric_limits<real_t>::infinity();
            case 3U:
                return r(-1.0e3);
            case 4U:
                return r(5.0e3);
            default:
                return std::numeric_limits<real_t>::denorm_min() * r(-1.0);  // tiny negative
        }
    }

    void corrupt(fsmh::Perception& in) noexcept {
        const real_t bad = bad_value();
        switch (rng_.below(14U)) {
            case 0U: in.ego_speed_mps = bad; break;
            case 1U: in.ego_accel_mps2 = bad; break;
            case 2U: in.ego_lat_pos_m = bad; break;
            case 3U: in.ego_lat_speed_mps = bad; break;
            case 4U: in.objects[0].rel_x_m = bad; in.objects[0].valid = 1U; break;
            case 5U: in.objects[0].rel_y_m = bad; in.objects[0].valid = 1U; break;
            case 6U: in.objects[0].speed_mps = bad; in.objects[0].valid = 1U; break;
            case 7U: in.objects[0].lat_speed_mps = bad; in.objects[0].valid = 1U; break;
            case 8U: in.objects[0].length_m = bad; in.objects[0].valid = 1U; break;
            case 9U: in.objects[0].width_m = r(0.0); in.objects[0].valid = 1U; break;
            case 10U: in.objects[0].valid = static_cast<std::uint8_t>(2U + rng_.below(254U)); break;
            case 11U: in.left_lane_free = static_cast<std::uint8_t>(2U + rng_.below(254U)); break;
            case 12U: in.right_lane_free = static_cast<std::uint8_t>(2U + rng_.below(254U)); break;
            default: in.ego_speed_mps = r(-0.5); break;  // negative speed
        }
    }

    XorShift64 rng_;
    Config cfg_;
    std::uint32_t ticks_left_ = 0U;
    std::uint64_t episodes_ = 0U;
    double ego_x_ = 0.0, ego_speed_ = 0.0, ego_accel_ = 0.0, ego_ay_ = 0.0, ego_y_ = 0.0, ego_vy_ = 0.0;
    double tgt_x_ = 0.0, tgt_y_ = 0.0, tgt_speed_ = 0.0, tgt_vy_ = 0.0, tgt_len_ = 4.3, tgt_wid_ = 1.9;
    bool has_target_ = false, left_free_ = true, right_free_ = true;
};

/// FNV-1a over an object's bytes (padding-free types only: Command, Perception).
template <typename T>
std::uint64_t fnv1a(const T& v, std::uint64_t h = 0xCBF29CE484222325ULL) noexcept {
    const unsigned char* p = reinterpret_cast<const unsigned char*>(&v);
    for (std::size_t i = 0; i < sizeof(T); ++i) {
        h ^= static_cast<std::uint64_t>(p[i]);
        h *= 0x100000001B3ULL;
    }
    return h;
}

/// Which controller a test drives. `any_*` goes through the AnyState dispatcher. The values
/// are stable (tests derive seeds and table indices from them): new drivers go at the end.
enum class Driver : std::uint8_t {
    fsm, fsm_lc, fsm_h, any_fsm, any_fsm_lc, any_fsm_h,
    cc_driver, rss, reg157, any_cc_driver, any_rss, any_reg157
};

inline const char* driver_name(Driver d) noexcept {
    switch (d) {
        case Driver::fsm: return "fsm";
        case Driver::fsm_lc: return "fsm_lc";
        case Driver::fsm_h: return "fsm_h";
        case Driver::any_fsm: return "AnyState(fsm)";
        case Driver::any_fsm_lc: return "AnyState(fsm_lc)";
        case Driver::any_fsm_h: return "AnyState(fsm_h)";
        case Driver::cc_driver: return "cc_driver";
        case Driver::rss: return "rss";
        case Driver::reg157: return "reg157";
        case Driver::any_cc_driver: return "AnyState(cc_driver)";
        case Driver::any_rss: return "AnyState(rss)";
        case Driver::any_reg157: return "AnyState(reg157)";
        default: break;
    }
    return "?";
}

/// The model a driver runs (typed or through AnyState).
inline fsmh::Model driver_model(Driver d) noexcept {
    switch (d) {
        case Driver::fsm_lc: case Driver::any_fsm_lc: return fsmh::Model::fsm_lc;
        case Driver::fsm_h: case Driver::any_fsm_h: return fsmh::Model::fsm_h;
        case Driver::cc_driver: case Driver::any_cc_driver: return fsmh::Model::cc_driver;
        case Driver::rss: case Driver::any_rss: return fsmh::Model::rss;
        case Driver::reg157: case Driver::any_reg157: return fsmh::Model::reg157;
        default: break;
    }
    return fsmh::Model::fsm;
}

inline bool is_any(Driver d) noexcept {
    return (d == Driver::any_fsm) || (d == Driver::any_fsm_lc) || (d == Driver::any_fsm_h) ||
           (d == Driver::any_cc_driver) || (d == Driver::any_rss) || (d == Driver::any_reg157);
}

/// The regulation's reference models (cc_driver, rss, reg157): they brake, never steer.
inline bool is_reference_model(Driver d) noexcept {
    const fsmh::Model m = driver_model(d);
    return (m == fsmh::Model::cc_driver) || (m == fsmh::Model::rss) || (m == fsmh::Model::reg157);
}

/// Models with a braking phase and no lateral one: FSM and the reference models.
inline bool brakes_only(Driver d) noexcept { return (driver_model(d) == fsmh::Model::fsm) || is_reference_model(d); }

/// One controller instance of any kind, stepped through one interface (plain data, no heap).
struct Instance {
    Driver driver;
    fsmh::fsm::State fsm;
    fsmh::fsm_lc::State fsm_lc;
    fsmh::fsm_h::State fsm_h;
    fsmh::cc_driver::State cc_driver;
    fsmh::rss::State rss;
    fsmh::reg157::State reg157;
    fsmh::AnyState any;

    explicit Instance(Driver d) noexcept
        : driver(d), fsm{}, fsm_lc{}, fsm_h{}, cc_driver{}, rss{}, reg157{}, any{} {
        reset();
    }

    void reset() noexcept {
        fsmh::fsm::reset(fsm);
        fsmh::fsm_lc::reset(fsm_lc);
        fsmh::fsm_h::reset(fsm_h);
        fsmh::cc_driver::reset(cc_driver);
        fsmh::rss::reset(rss);
        fsmh::reg157::reset(reg157);
        fsmh::reset(any, is_any(driver) ? driver_model(driver) : fsmh::Model::fsm);
    }

    fsmh::Command step(const fsmh::Setup& s, const fsmh::Perception& in) noexcept {
        switch (driver) {
            case Driver::fsm: return fsmh::fsm::step(s, in, fsm);
            case Driver::fsm_lc: return fsmh::fsm_lc::step(s, in, fsm_lc);
            case Driver::fsm_h: return fsmh::fsm_h::step(s, in, fsm_h);
            case Driver::cc_driver: return fsmh::cc_driver::step(s, in, cc_driver);
            case Driver::rss: return fsmh::rss::step(s, in, rss);
            case Driver::reg157: return fsmh::reg157::step(s, in, reg157);
            default: break;
        }
        return fsmh::step(s, in, any);
    }
};

/// Every driver, in the enum's order (index = value).
constexpr Driver kAllDrivers[] = {Driver::fsm,       Driver::fsm_lc,        Driver::fsm_h,   Driver::any_fsm,
                                  Driver::any_fsm_lc, Driver::any_fsm_h,    Driver::cc_driver, Driver::rss,
                                  Driver::reg157,    Driver::any_cc_driver, Driver::any_rss, Driver::any_reg157};

}  // namespace fsmh_test
