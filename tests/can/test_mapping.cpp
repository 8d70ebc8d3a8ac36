// Mapping fsmh::Perception / fsmh::Command <-> messages, and quantize().
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "can_fields.hpp"
#include "fsmh/controllers.hpp"
#include "fsmh/params.hpp"
#include "fsmh_can/mapping.hpp"

using fsmh::real_t;
using fsmh_can::EncodeStatus;
namespace msg = fsmh_can::msg;

namespace {

double d(real_t v) { return static_cast<double>(v); }

template <class M>
double tol(const char* signal, real_t v) {
    const fsmh_can::SignalInfo* s = fsmh_can_test::signal_info<M>(signal);
    REQUIRE(s != nullptr);
    return fsmh_can_test::tolerance(*s, d(v));
}

#define CHECK_WITHIN(M, SIGNAL, got, want)                                              \
    do {                                                                                \
        INFO(#SIGNAL << ": got " << d(got) << " want " << d(want));                    \
        CHECK(std::fabs(d(got) - d(want)) <= tol<M>(#SIGNAL, want));                    \
    } while (false)

real_t uni(std::mt19937_64& rng, double lo, double hi) {
    return static_cast<real_t>(std::uniform_real_distribution<double>(lo, hi)(rng));
}

std::uint8_t bit(std::mt19937_64& rng) { return static_cast<std::uint8_t>(rng() & 1U); }

fsmh::Perception random_perception(std::mt19937_64& rng, double rel_x_max) {
    fsmh::Perception p{};
    p.ego_speed_mps = uni(rng, 0.0, 100.0);
    p.ego_accel_mps2 = uni(rng, -50.0, 50.0);
    p.ego_lat_pos_m = uni(rng, -20.0, 20.0);
    p.ego_lat_speed_mps = uni(rng, -20.0, 20.0);
    // Every slot gets values; each is valid with probability 1/2, so the count (last valid + 1)
    // takes every value 0..8 and empty slots below it travel too.
    for (fsmh::Object& o : p.objects) {
        o.rel_x_m = uni(rng, -rel_x_max, rel_x_max);
        o.rel_y_m = uni(rng, -100.0, 100.0);
        o.speed_mps = uni(rng, 0.0, 100.0);
        o.lat_speed_mps = uni(rng, -20.0, 20.0);
        o.length_m = uni(rng, 0.1, 30.0);
        o.width_m = uni(rng, 0.1, 5.0);
        o.valid = bit(rng);
    }
    p.left_lane_free = bit(rng);
    p.right_lane_free = bit(rng);
    return p;
}

fsmh::Metric random_metric(std::mt19937_64& rng, double value_lo) {
    fsmh::Metric m{};
    m.value = uni(rng, value_lo, 1.0);
    m.dist_m = uni(rng, -100.0, 100.0);
    m.safe_dist_m = uni(rng, -600.0, 600.0);
    m.unsafe_dist_m = uni(rng, -600.0, 600.0);
    m.branch = static_cast<fsmh::Branch>(rng() % 10U);
    return m;
}

fsmh::Command random_command(std::mt19937_64& rng) {
    fsmh::Command c{};
    c.ax_mps2 = uni(rng, -30.0, 30.0);
    c.ay_mps2 = uni(rng, -30.0, 30.0);
    c.why.pfs = random_metric(rng, 0.0);
    c.why.cfs = random_metric(rng, 0.0);
    c.why.pfs_lc = random_metric(rng, 0.0);
    c.why.cfs_lc = random_metric(rng, -1.0);
    c.why.lat_remaining_m = uni(rng, 0.0, 60.0);
    c.why.lat_stop_comf_m = uni(rng, 0.0, 10.0);
    c.why.lat_stop_evasive_m = uni(rng, 0.0, 10.0);
    c.why.brake_demand_mps2 = uni(rng, 0.0, 30.0);
    c.why.ticks_left = static_cast<std::int32_t>(rng() % 131072U);
    c.why.escape_sign = static_cast<std::int8_t>(static_cast<int>(rng() % 3U) - 1);
    c.why.escape_blocked = bit(rng);
    c.why.overlap = bit(rng);
    c.why.reacted = bit(rng);
    c.why.rule.value = uni(rng, -5000.0, 5000.0);
    c.why.rule.threshold = uni(rng, -5000.0, 5000.0);
    c.why.rule.quantity = static_cast<fsmh::RuleQuantity>(rng() % 4U);
    c.why.rule.branch = static_cast<fsmh::Branch>(rng() % 10U);
    c.why.rule.large_ttc = bit(rng);
    c.why.rule_object = static_cast<std::uint8_t>(rng() % 9U);  // 8: none (kNoObject below)
    if (c.why.rule_object == 8U) {
        c.why.rule_object = fsmh::kNoObject;
    }
    c.why.pfs_object = static_cast<std::uint8_t>(rng() % 8U);
    c.why.lat_object = static_cast<std::uint8_t>(rng() % 8U);
    c.faults = static_cast<std::uint16_t>(rng() & 0xFFFFU);
    c.phase = static_cast<fsmh::Phase>(rng() % 6U);
    return c;
}

template <class M>
void check_metric(const fsmh::Metric& got, const fsmh::Metric& want) {
    CHECK_WITHIN(M, Value, got.value, want.value);
    CHECK_WITHIN(M, SafeDist, got.safe_dist_m, want.safe_dist_m);
    CHECK_WITHIN(M, UnsafeDist, got.unsafe_dist_m, want.unsafe_dist_m);
    CHECK(got.branch == want.branch);
    CHECK(fsmh_can_test::exactly(d(got.dist_m), 0.0));  // not on the wire
}

void check_perception(const fsmh::Perception& q, const fsmh::Perception& p) {
    CHECK_WITHIN(msg::EgoLong, EgoSpeed, q.ego_speed_mps, p.ego_speed_mps);
    CHECK_WITHIN(msg::EgoLong, EgoAccel, q.ego_accel_mps2, p.ego_accel_mps2);
    CHECK_WITHIN(msg::EgoLat, EgoLatPos, q.ego_lat_pos_m, p.ego_lat_pos_m);
    CHECK_WITHIN(msg::EgoLat, EgoLatSpeed, q.ego_lat_speed_mps, p.ego_lat_speed_mps);
    const std::uint8_t count = fsmh_can::object_count(p);
    for (std::size_t k = 0U; k < fsmh::kMaxObjects; ++k) {
        const fsmh::Object& qo = q.objects[k];
        const fsmh::Object& po = p.objects[k];
        if (k >= count) {
            // Beyond the last valid object nothing travels: an empty slot, all zero.
            const fsmh::Object zero{};
            CHECK(std::memcmp(&qo, &zero, sizeof(zero)) == 0);
            continue;
        }
        CHECK_WITHIN(msg::ObjectPos, ObjRelX, qo.rel_x_m, po.rel_x_m);
        CHECK_WITHIN(msg::ObjectPos, ObjRelY, qo.rel_y_m, po.rel_y_m);
        CHECK_WITHIN(msg::ObjectMotion, ObjSpeed, qo.speed_mps, po.speed_mps);
        CHECK_WITHIN(msg::ObjectMotion, ObjLatSpeed, qo.lat_speed_mps, po.lat_speed_mps);
        CHECK_WITHIN(msg::ObjectSize, ObjLength, qo.length_m, po.length_m);
        CHECK_WITHIN(msg::ObjectSize, ObjWidth, qo.width_m, po.width_m);
        CHECK(qo.valid == po.valid);
    }
    CHECK(q.left_lane_free == p.left_lane_free);
    CHECK(q.right_lane_free == p.right_lane_free);
    CHECK(q.reserved[0] == 0U);
    CHECK(q.reserved[5] == 0U);
}

}  // namespace

TEST_CASE("mapping: perception to messages and back is exact (no encoding)", "[mapping]") {
    std::mt19937_64 rng(11U);
    for (int n = 0; n < 500; ++n) {
        const fsmh::Perception p = random_perception(rng, 1000.0);
        fsmh_can::PerceptionMessages pm{};
        fsmh_can::perception_to_messages(p, pm);
        CHECK(pm.object_count == fsmh_can::object_count(p));
        for (std::size_t k = 0U; k < fsmh::kMaxObjects; ++k) {
            CHECK(pm.pos[k].ObjIndex == k);  // the multiplexor is the object's index
            CHECK(pm.motion[k].ObjIndex == k);
            CHECK(pm.size[k].ObjIndex == k);
        }
        fsmh::Perception want = p;  // objects from the count on do not travel
        for (std::size_t k = pm.object_count; k < fsmh::kMaxObjects; ++k) {
            want.objects[k] = fsmh::Object{};
        }
        const fsmh::Perception back = fsmh_can::perception_from_messages(pm);
        CHECK(std::memcmp(&back, &want, sizeof(want)) == 0);
    }
}

TEST_CASE("mapping: quantize(perception) is within half a step of every field", "[mapping]") {
    std::mt19937_64 rng(12U);
    for (int n = 0; n < 2000; ++n) {
        fsmh::Perception p = random_perception(rng, 1000.0);
        p.reserved[0] = 7U;  // reserved fields do not travel
        p.reserved[5] = 99U;
        EncodeStatus status = EncodeStatus::bad_slot;
        const fsmh::Perception q = fsmh_can::quantize(p, status);
        CHECK(status == EncodeStatus::ok);
        check_perception(q, p);
        const fsmh::Perception q2 = fsmh_can::quantize(p);
        CHECK(std::memcmp(&q, &q2, sizeof(q)) == 0);
    }
}

TEST_CASE("mapping: quantize(perception) is idempotent (a second pass changes no bit)", "[mapping]") {
    std::mt19937_64 rng(13U);
#if defined(FSMH_SCALAR_FLOAT)
    const double rel_x_max = 400.0;  // float: exact re-encoding below 2^22 raw steps (419 m)
#else
    const double rel_x_max = 1000.0;
#endif
    for (int n = 0; n < 2000; ++n) {
        const fsmh::Perception q = fsmh_can::quantize(random_perception(rng, rel_x_max));
        const fsmh::Perception q2 = fsmh_can::quantize(q);
        CHECK(std::memcmp(&q, &q2, sizeof(q)) == 0);
    }
}

TEST_CASE("mapping: quantize(perception) of NaN, inf and out-of-range inputs", "[mapping]") {
    fsmh::Perception p{};
    p.objects[0].valid = 1U;  // object 0 travels (the count is 1)
    p.objects[0].length_m = fsmh::R(4.3);
    p.objects[0].width_m = fsmh::R(1.9);
    EncodeStatus status = EncodeStatus::ok;
    SECTION("NaN is sent as 0, status invalid") {
        p.ego_speed_mps = std::numeric_limits<real_t>::quiet_NaN();
        const fsmh::Perception q = fsmh_can::quantize(p, status);
        CHECK(status == EncodeStatus::invalid);
        CHECK(fsmh_can_test::exactly(d(q.ego_speed_mps), 0.0));
        CHECK(d(q.objects[0].length_m) == Approx(d(fsmh::R(4.3))).epsilon(0).margin(0));
    }
    SECTION("inf and too-large values saturate, a negative speed reads 0") {
        p.objects[0].rel_x_m = std::numeric_limits<real_t>::infinity();
        p.ego_speed_mps = fsmh::R(-3.0);
        const fsmh::Perception q = fsmh_can::quantize(p, status);
        CHECK(status == EncodeStatus::saturated);
        CHECK(fsmh_can_test::exactly(d(q.ego_speed_mps), 0.0));
        CHECK(d(q.objects[0].rel_x_m) == Approx(1677.7215).margin(2e-4));
    }
    SECTION("a flag of 2 saturates to 1") {
        p.objects[0].valid = 2U;
        const fsmh::Perception q = fsmh_can::quantize(p, status);
        CHECK(status == EncodeStatus::saturated);
        CHECK(q.objects[0].valid == 1U);
    }
    SECTION("the documented input ranges fit the wire (a range fault stays detectable)") {
        p.ego_speed_mps = fsmh::R(120.0);  // > 100: still a range fault after the wire
        p.objects[0].length_m = fsmh::R(0.0);
        const fsmh::Perception q = fsmh_can::quantize(p, status);
        CHECK(status == EncodeStatus::ok);
        CHECK(d(q.ego_speed_mps) == Approx(120.0).epsilon(0).margin(0));
        CHECK(fsmh_can_test::exactly(d(q.objects[0].length_m), 0.0));
    }
}

TEST_CASE("mapping: command to messages and back: what travels, what is 0", "[mapping]") {
    std::mt19937_64 rng(21U);
    for (int n = 0; n < 2000; ++n) {
        const fsmh::Command c = random_command(rng);
        const auto tick = static_cast<std::uint32_t>(rng());
        fsmh_can::CommandMessages m{};
        fsmh_can::command_to_messages(c, tick, m);
        const msg::Command& mc = m.command;
        CHECK(mc.TickEcho == (tick % 32U));
        CHECK(mc.Faults == (c.faults & 0x0FFFU));

        EncodeStatus status = EncodeStatus::bad_slot;
        const fsmh::Command q = fsmh_can::quantize(c, tick, status);
        CHECK(status == EncodeStatus::ok);
        CHECK_WITHIN(msg::Command, Ax, q.ax_mps2, c.ax_mps2);
        CHECK_WITHIN(msg::Command, Ay, q.ay_mps2, c.ay_mps2);
        CHECK(q.phase == c.phase);
        CHECK(q.faults == (c.faults & 0x0FFFU));
        check_metric<msg::ExplainPfs>(q.why.pfs, c.why.pfs);
        check_metric<msg::ExplainCfs>(q.why.cfs, c.why.cfs);
        check_metric<msg::ExplainPfsLc>(q.why.pfs_lc, c.why.pfs_lc);
        check_metric<msg::ExplainCfsLc>(q.why.cfs_lc, c.why.cfs_lc);
        CHECK_WITHIN(msg::ExplainLat, LatRemaining, q.why.lat_remaining_m, c.why.lat_remaining_m);
        CHECK_WITHIN(msg::ExplainLat, BrakeDemand, q.why.brake_demand_mps2, c.why.brake_demand_mps2);
        CHECK(q.why.ticks_left == c.why.ticks_left);
        CHECK(q.why.escape_sign == c.why.escape_sign);
        CHECK(q.why.escape_blocked == c.why.escape_blocked);
        CHECK(q.why.reacted == c.why.reacted);
        CHECK_WITHIN(msg::ExplainRule, Value, q.why.rule.value, c.why.rule.value);
        CHECK_WITHIN(msg::ExplainRule, Threshold, q.why.rule.threshold, c.why.rule.threshold);
        CHECK(q.why.rule.quantity == c.why.rule.quantity);
        CHECK(q.why.rule.branch == c.why.rule.branch);
        CHECK(q.why.rule.large_ttc == c.why.rule.large_ttc);
        CHECK(q.why.rule_object == c.why.rule_object);
        CHECK(m.rule.RuleObject == ((c.why.rule_object == fsmh::kNoObject) ? 15U : c.why.rule_object));
        // Not on the wire.
        CHECK(fsmh_can_test::exactly(d(q.why.lat_stop_comf_m), 0.0));
        CHECK(fsmh_can_test::exactly(d(q.why.lat_stop_evasive_m), 0.0));
        CHECK(q.why.overlap == 0U);
        CHECK(q.why.pfs_object == fsmh::kNoObject);
        CHECK(q.why.lat_object == fsmh::kNoObject);
        CHECK(q.why.rule.reserved0 == 0U);
        CHECK(q.reserved0 == 0U);
        CHECK(q.reserved1 == 0U);
        // Idempotent.
        const fsmh::Command q2 = fsmh_can::quantize(q, tick);
        CHECK(std::memcmp(&q, &q2, sizeof(q)) == 0);
    }
}

TEST_CASE("mapping: command edge cases", "[mapping]") {
    fsmh::Command c{};
    SECTION("negative ticks_left is sent as 0") {
        c.why.ticks_left = -5;
        CHECK(fsmh_can::quantize(c, 0U).why.ticks_left == 0);
    }
    SECTION("phase and branch beyond their enums") {
        c.phase = static_cast<fsmh::Phase>(7);
        c.why.pfs.branch = static_cast<fsmh::Branch>(12);
        EncodeStatus status = EncodeStatus::ok;
        const fsmh::Command q = fsmh_can::quantize(c, 0U, status);
        CHECK(status == EncodeStatus::saturated);
        CHECK(q.phase == fsmh::Phase::fault);
        CHECK(q.why.pfs.branch == fsmh::Branch::completion);
        // A receiver given raw values the encoder never sends.
        fsmh_can::CommandMessages m{};
        m.command.Phase = 7U;
        m.pfs.Branch = 15U;
        m.rule.Branch = 12U;
        m.rule.RuleObject = 9U;  // no object 9: none
        const fsmh::Command r = fsmh_can::command_from_messages(m);
        CHECK(r.phase == fsmh::Phase::fault);
        CHECK(r.why.pfs.branch == fsmh::Branch::not_evaluated);
        CHECK(r.why.rule.branch == fsmh::Branch::not_evaluated);
        CHECK(r.why.rule_object == fsmh::kNoObject);
    }
    SECTION("a TTC of inf (not closing) saturates to the maximum, NaN is sent as 0") {
        c.why.rule.value = std::numeric_limits<real_t>::infinity();
        EncodeStatus status = EncodeStatus::ok;
        fsmh::Command q = fsmh_can::quantize(c, 0U, status);
        CHECK(status == EncodeStatus::saturated);
        CHECK(d(q.why.rule.value) == Approx(5242.87).margin(1e-9));
        c.why.rule.value = std::numeric_limits<real_t>::quiet_NaN();
        q = fsmh_can::quantize(c, 0U, status);
        CHECK(status == EncodeStatus::invalid);
        CHECK(fsmh_can_test::exactly(d(q.why.rule.value), 0.0));
    }
    SECTION("wire fault bits travel, bits 12..15 do not") {
        c.faults = static_cast<std::uint16_t>(fsmh::fault::kEgoRange | fsmh_can::wire_fault::kCrc |
                                              fsmh_can::wire_fault::kTimeout | 0x8000U);
        CHECK(fsmh_can::quantize(c, 0U).faults == (fsmh::fault::kEgoRange | 0x0300U));
    }
}

TEST_CASE("mapping: commands of the real controllers travel without NaN", "[mapping]") {
    fsmh::Setup setup{};
    REQUIRE(fsmh::prepare(fsmh::Params{}, setup).status == fsmh::Status::ok);
    std::mt19937_64 rng(31U);
    for (const fsmh::Model model : {fsmh::Model::fsm, fsmh::Model::fsm_lc, fsmh::Model::fsm_h, fsmh::Model::cc_driver,
                                    fsmh::Model::rss, fsmh::Model::reg157}) {
        fsmh::AnyState state{};
        fsmh::reset(state, model);
        for (int n = 0; n < 500; ++n) {
            fsmh::Perception p = random_perception(rng, 200.0);
            p.objects[0].rel_y_m = uni(rng, -4.0, 4.0);
            p.ego_lat_pos_m = uni(rng, -1.0, 1.0);
            p.objects[0].valid = 1U;
            const fsmh::Perception q = fsmh_can::quantize(p);
            const fsmh::Command c = fsmh::step(setup, q, state);
            EncodeStatus status = EncodeStatus::ok;
            const fsmh::Command r = fsmh_can::quantize(c, static_cast<std::uint32_t>(n), status);
            CHECK(status != EncodeStatus::invalid);
            CHECK(status != EncodeStatus::bad_slot);
            CHECK_WITHIN(msg::Command, Ax, r.ax_mps2, c.ax_mps2);
            CHECK_WITHIN(msg::Command, Ay, r.ay_mps2, c.ay_mps2);
            CHECK(r.phase == c.phase);
            CHECK(r.faults == c.faults);
            CHECK(r.why.rule.branch == c.why.rule.branch);
            CHECK(r.why.rule.large_ttc == c.why.rule.large_ttc);
            CHECK(r.why.rule_object == c.why.rule_object);
        }
    }
}
