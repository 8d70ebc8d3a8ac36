// The generated codec, message by message: layout (bit-by-bit extraction
// written here), round trips within half a step, saturation of every signal at
// both ends, NaN, signed values, exact-reciprocal decoding, rejection of wrong
// ids, DLCs and every single flipped bit, bench slots.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "can_fields.hpp"
#include "codec_support.hpp"
#include "fsmh_can/e2e.hpp"
#include "fsmh_can/fsmh_codec.hpp"

using fsmh_can::DecodeStatus;
using fsmh_can::EncodeStatus;
using fsmh_can::Frame;
using fsmh_can::SignalInfo;
using fsmh_can::SignalKind;
using fsmh_can_test::Field;
using fsmh_can_test::real_t;
namespace msg = fsmh_can::msg;

#define FSMH_ALL_MESSAGES                                                                                     \
    msg::Sync, msg::EgoLong, msg::EgoLat, msg::ObjectPos, msg::ObjectMotion, msg::ObjectSize, msg::Command, msg::ExplainPfs, \
        msg::ExplainCfs, msg::ExplainPfsLc, msg::ExplainCfsLc, msg::ExplainLat, msg::ExplainRule, msg::EcuStatus

namespace {

template <class M>
const SignalInfo& info(const Field<M>& f) {
    const SignalInfo* s = fsmh_can_test::signal_info<M>(f.name);
    REQUIRE(s != nullptr);
    return *s;
}

/// A value inside the signal's range, away from the ends by 1 %.
template <class M>
double typical(const Field<M>& f, std::mt19937_64& rng) {
    const SignalInfo& s = info(f);
    if (f.is_real) {
        const double span = s.max - s.min;
        std::uniform_real_distribution<double> d(s.min + 0.01 * span, s.max - 0.01 * span);
        return static_cast<double>(static_cast<real_t>(d(rng)));
    }
    std::uniform_int_distribution<std::int64_t> d(s.raw_min, s.raw_max);
    return static_cast<double>(d(rng));
}

template <class M>
M random_message(std::mt19937_64& rng) {
    M m{};
    for (const auto& f : fsmh_can_test::fields<M>()) {
        f.set(m, typical(f, rng));
    }
    return m;
}

template <class M>
void check_close(const M& sent, const M& got) {
    for (const auto& f : fsmh_can_test::fields<M>()) {
        const SignalInfo& s = info(f);
        INFO(M::kName << "." << f.name << " sent " << f.get(sent) << " got " << f.get(got));
        if (f.is_real) {
            CHECK(std::fabs(f.get(got) - f.get(sent)) <= fsmh_can_test::tolerance(s, f.get(sent)));
        } else {
            CHECK(fsmh_can_test::exactly(f.get(got), f.get(sent)));
        }
    }
}

template <class M>
bool same_bytes(const M& a, const M& b) {
    return std::memcmp(&a, &b, sizeof(M)) == 0;
}

/// A message whose every byte is 0xA5 (sentinel for "untouched" checks).
template <class M>
M sentinel() {
    M m;
    std::memset(&m, 0xA5, sizeof(M));
    return m;
}

/// Re-stamp the CRC of a hand-modified frame.
void restamp(Frame& f) { f.data[0] = fsmh_can::e2e_crc(f.id, &f.data[1]); }

}  // namespace

TEMPLATE_TEST_CASE("codec: the test's field list matches the generated metadata", "[codec]", FSMH_ALL_MESSAGES) {
    using M = TestType;
    const fsmh_can::MessageInfo& mi = fsmh_can::kMessages[M::kIndex];
    CHECK(std::string(mi.name) == M::kName);
    CHECK(mi.base_id == M::kBaseId);
    CHECK(mi.slots == M::kSlots);
    CHECK(mi.cycle_ms == M::kCycleMs);
    CHECK((mi.on_change != 0U) == M::kOnChange);
    CHECK(fsmh_can::message_info(M::kKind).base_id == M::kBaseId);
    CHECK(std::string(fsmh_can::message_name(M::kKind)) == M::kName);
    const auto fs = fsmh_can_test::fields<M>();
    REQUIRE(fs.size() + 2U == mi.signal_count);
    CHECK(fsmh_can::kSignals[mi.first_signal].kind == SignalKind::crc);
    CHECK(fsmh_can::kSignals[mi.first_signal + 1U].kind == SignalKind::counter);
    for (std::size_t i = 0; i < fs.size(); ++i) {
        const SignalInfo& s = fsmh_can::kSignals[mi.first_signal + 2U + i];
        CHECK(std::string(s.name) == fs[i].name);
        CHECK(fs[i].is_real == (s.kind == SignalKind::scaled));
        if (!fs[i].is_real) {  // the integer field type holds the whole raw range
            CHECK(fs[i].type_min <= static_cast<double>(s.raw_min));
            CHECK(fs[i].type_max >= static_cast<double>(s.raw_max));
        }
    }
}

TEMPLATE_TEST_CASE("codec: layout, round trip within half a step, counter and slot", "[codec]", FSMH_ALL_MESSAGES) {
    using M = TestType;
    std::mt19937_64 rng(0xF5E1U + M::kBaseId);
    for (int n = 0; n < 300; ++n) {
        const M sent = random_message<M>(rng);
        const auto counter = static_cast<std::uint8_t>(n % 16);
        const auto slot = static_cast<std::uint8_t>(n % M::kSlots);
        Frame f{};
        REQUIRE(fsmh_can::encode(sent, counter, slot, f) == EncodeStatus::ok);
        CHECK(f.id == M::kBaseId + slot);
        CHECK(f.dlc == 8U);
        CHECK((f.reserved[0] | f.reserved[1] | f.reserved[2]) == 0U);
        CHECK(fsmh_can_test::extract_raw(f, 8U, 4U, false) == counter);
        CHECK(f.data[0] == fsmh_can::e2e_crc(f.id, &f.data[1]));
        // Layout: each field's bits hold round((v - offset) / factor), read bit by bit.
        for (const auto& fd : fsmh_can_test::fields<M>()) {
            const SignalInfo& s = info(fd);
            const std::int64_t raw = fsmh_can_test::extract_raw(f, s.start_bit, s.length, s.is_signed != 0U);
            const double ideal = (fd.get(sent) - s.offset) / s.factor;
            INFO(M::kName << "." << fd.name << " v=" << fd.get(sent) << " raw=" << raw);
            CHECK(std::fabs(static_cast<double>(raw) - ideal) <= 0.5 + fsmh_can_test::tolerance(s, fd.get(sent)) / s.factor);
        }
        M got = sentinel<M>();
        std::uint8_t c = 99U;
        std::uint8_t k = 99U;
        REQUIRE(fsmh_can::decode(f, got, c, k) == DecodeStatus::ok);
        CHECK(c == counter);
        CHECK(k == slot);
        check_close(sent, got);
        // Unused bits stay 0.
        std::uint64_t used = 0xFFFU;
        for (const auto& fd : fsmh_can_test::fields<M>()) {
            const SignalInfo& s = info(fd);
            for (std::uint32_t b = s.start_bit; b < static_cast<std::uint32_t>(s.start_bit + s.length); ++b) {
                used |= std::uint64_t{1} << b;
            }
        }
        for (std::uint32_t b = 0U; b < 64U; ++b) {
            if (((used >> b) & 1U) == 0U) {
                CHECK(fsmh_can_test::extract_raw(f, b, 1U, false) == 0);
            }
        }
    }
}

TEMPLATE_TEST_CASE("codec: decode(encode(decode(frame))) is the same frame (quantisation is idempotent)", "[codec]",
                   FSMH_ALL_MESSAGES) {
    using M = TestType;
    std::mt19937_64 rng(0x1DE4U + M::kBaseId);
    for (int n = 0; n < 300; ++n) {
        M m = random_message<M>(rng);
#if defined(FSMH_SCALAR_FLOAT)
        // float: raw * (1/N) * N is exact back to raw only below 2^22 raw steps.
        for (const auto& fd : fsmh_can_test::fields<M>()) {
            const SignalInfo& s = info(fd);
            if (fd.is_real && std::fabs(fd.get(m) / s.factor) >= 4194304.0) {
                fd.set(m, fd.get(m) / 4.0);
            }
        }
#endif
        Frame f1{};
        REQUIRE(fsmh_can::encode(m, 3U, 0U, f1) == EncodeStatus::ok);
        M q{};
        std::uint8_t c = 0U;
        std::uint8_t k = 0U;
        REQUIRE(fsmh_can::decode(f1, q, c, k) == DecodeStatus::ok);
        Frame f2{};
        REQUIRE(fsmh_can::encode(q, 3U, 0U, f2) == EncodeStatus::ok);
        CHECK(std::memcmp(&f1, &f2, sizeof(Frame)) == 0);
    }
}

TEMPLATE_TEST_CASE("codec: every signal saturates at its min and max raw, NaN is invalid", "[codec]",
                   FSMH_ALL_MESSAGES) {
    using M = TestType;
    std::mt19937_64 rng(0x5A7U + M::kBaseId);
    const auto fs = fsmh_can_test::fields<M>();
    for (std::size_t i = 0; i < fs.size(); ++i) {
        const auto& fd = fs[i];
        const SignalInfo& s = info(fd);
        const M base = random_message<M>(rng);
        INFO(M::kName << "." << fd.name);
        struct Probe {
            double value;
            std::int64_t raw;
            EncodeStatus status;
        };
        std::vector<Probe> probes;
        if (fd.is_real) {
            const double lo = static_cast<double>(s.raw_min) * s.factor + s.offset;
            const double hi = static_cast<double>(s.raw_max) * s.factor + s.offset;
            probes.push_back({hi + 10.0 * s.factor, s.raw_max, EncodeStatus::saturated});
            probes.push_back({hi + 1e6, s.raw_max, EncodeStatus::saturated});
            probes.push_back({std::numeric_limits<double>::infinity(), s.raw_max, EncodeStatus::saturated});
            probes.push_back({lo - 10.0 * s.factor, s.raw_min, EncodeStatus::saturated});
            probes.push_back({-std::numeric_limits<double>::infinity(), s.raw_min, EncodeStatus::saturated});
            probes.push_back({std::numeric_limits<double>::quiet_NaN(), 0, EncodeStatus::invalid});
            // On the edge (raw max / min exactly, decoded form): not saturated.
            probes.push_back({static_cast<double>(fsmh_can_test::exact_phys(s, s.raw_min)), s.raw_min,
                              EncodeStatus::ok});
#if !defined(FSMH_SCALAR_FLOAT)
            probes.push_back({static_cast<double>(fsmh_can_test::exact_phys(s, s.raw_max)), s.raw_max,
                              EncodeStatus::ok});
#endif
        } else {
            if (fd.type_max >= static_cast<double>(s.raw_max) + 1.0) {
                probes.push_back({static_cast<double>(s.raw_max) + 1.0, s.raw_max, EncodeStatus::saturated});
                probes.push_back({fd.type_max, s.raw_max, EncodeStatus::saturated});
            }
            if (fd.type_min <= static_cast<double>(s.raw_min) - 1.0) {
                probes.push_back({static_cast<double>(s.raw_min) - 1.0, s.raw_min, EncodeStatus::saturated});
                probes.push_back({fd.type_min, s.raw_min, EncodeStatus::saturated});
            }
            probes.push_back({static_cast<double>(s.raw_max), s.raw_max, EncodeStatus::ok});
            probes.push_back({static_cast<double>(s.raw_min), s.raw_min, EncodeStatus::ok});
        }
        for (const Probe& p : probes) {
            INFO("value " << p.value);
            M m = base;
            fd.set(m, p.value);
            Frame f{};
            CHECK(fsmh_can::encode(m, 1U, 0U, f) == p.status);
            CHECK(fsmh_can_test::extract_raw(f, s.start_bit, s.length, s.is_signed != 0U) == p.raw);
            M got{};
            std::uint8_t c = 0U;
            std::uint8_t k = 0U;
            REQUIRE(fsmh_can::decode(f, got, c, k) == DecodeStatus::ok);
            if (fd.is_real) {
                const real_t expect = fsmh_can_test::exact_phys(s, p.raw);
                CHECK(fd.get(got) == Approx(static_cast<double>(expect)).epsilon(0).margin(0));
            } else {
                CHECK(static_cast<std::int64_t>(fd.get(got)) == p.raw);
            }
            // The other signals are unaffected.
            for (std::size_t j = 0; j < fs.size(); ++j) {
                if (j != i) {
                    const SignalInfo& o = info(fs[j]);
                    const double tol = fs[j].is_real ? fsmh_can_test::tolerance(o, fs[j].get(base)) : 0.0;
                    CHECK(std::fabs(fs[j].get(got) - fs[j].get(base)) <= tol);
                }
            }
        }
    }
}

TEST_CASE("codec: NaN wins over saturation, statuses have names", "[codec]") {
    msg::Command m{};
    m.Ax = std::numeric_limits<real_t>::quiet_NaN();
    m.Ay = fsmh::R(100.0);
    Frame f{};
    CHECK(fsmh_can::encode(m, 0U, 0U, f) == EncodeStatus::invalid);
    CHECK(fsmh_can::worst(EncodeStatus::saturated, EncodeStatus::ok) == EncodeStatus::saturated);
    CHECK(fsmh_can::worst(EncodeStatus::saturated, EncodeStatus::invalid) == EncodeStatus::invalid);
    CHECK(std::string(fsmh_can::encode_status_name(EncodeStatus::bad_slot)) == "bad_slot");
    CHECK(std::string(fsmh_can::decode_status_name(DecodeStatus::bad_crc)) == "bad_crc");
    CHECK(std::string(fsmh_can::message_name(fsmh_can::MessageKind::unknown)) == "unknown");
}

TEMPLATE_TEST_CASE("codec: signed signals carry negative values in two's complement", "[codec]", FSMH_ALL_MESSAGES) {
    using M = TestType;
    for (const auto& fd : fsmh_can_test::fields<M>()) {
        const SignalInfo& s = info(fd);
        if (s.is_signed == 0U) {
            continue;
        }
        INFO(M::kName << "." << fd.name);
        for (const std::int64_t raw : {std::int64_t{-1}, std::int64_t{-2}, s.raw_min, s.raw_min + 1, std::int64_t{-1234}}) {
            if (raw < s.raw_min || raw >= 0) {
                continue;
            }
#if defined(FSMH_SCALAR_FLOAT)
            if (fd.is_real && raw <= -4194304) {
                continue;  // float: phys -> raw is exact only below 2^22 raw steps (README)
            }
#endif
            M m{};
            fd.set(m, static_cast<double>(fsmh_can_test::exact_phys(s, raw)));
            Frame f{};
            REQUIRE(fsmh_can::encode(m, 0U, 0U, f) == EncodeStatus::ok);
            // All-ones for -1, bit by bit.
            const std::int64_t unsigned_bits = fsmh_can_test::extract_raw(f, s.start_bit, s.length, false);
            CHECK(unsigned_bits == raw + (std::int64_t{1} << s.length));
            M got{};
            std::uint8_t c = 0U;
            std::uint8_t k = 0U;
            REQUIRE(fsmh_can::decode(f, got, c, k) == DecodeStatus::ok);
            CHECK(fd.get(got) < 0.0);
            CHECK(fd.get(got) == Approx(static_cast<double>(fsmh_can_test::exact_phys(s, raw))).epsilon(0).margin(0));
        }
    }
}

TEMPLATE_TEST_CASE("codec: decoding with an integer 1/factor gives the real_t nearest the decimal", "[codec]",
                   FSMH_ALL_MESSAGES) {
    using M = TestType;
    std::mt19937_64 rng(0xDEC1U + M::kBaseId);
    for (const auto& fd : fsmh_can_test::fields<M>()) {
        const SignalInfo& s = info(fd);
        if (!fd.is_real) {
            continue;
        }
        INFO(M::kName << "." << fd.name);
        REQUIRE(s.divisor > 1);  // every scaled fsmh signal has an integer 1/factor
        std::vector<std::int64_t> raws;
        const std::int64_t span = s.raw_max - s.raw_min;
        if (span <= 20000) {
            for (std::int64_t r = s.raw_min; r <= s.raw_max; ++r) {
                raws.push_back(r);
            }
        } else {
            std::uniform_int_distribution<std::int64_t> d(s.raw_min, s.raw_max);
            for (int n = 0; n < 20000; ++n) {
                raws.push_back(d(rng));
            }
            raws.push_back(s.raw_min);
            raws.push_back(s.raw_max);
        }
        for (const std::int64_t raw : raws) {
            // Build the frame by hand (test-side bit insertion), not with encode().
            Frame f{};
            f.id = M::kBaseId;
            f.dlc = 8U;
            fsmh_can_test::insert_raw(f, s.start_bit, s.length, raw);
            restamp(f);
            M got{};
            std::uint8_t c = 0U;
            std::uint8_t k = 0U;
            REQUIRE(fsmh_can::decode(f, got, c, k) == DecodeStatus::ok);
            const real_t expect = fsmh_can_test::exact_phys(s, raw);
            real_t value = fsmh::R(0.0);
            const double dv = fd.get(got);
            value = static_cast<real_t>(dv);  // exact: the field is real_t
            if (std::memcmp(&value, &expect, sizeof(real_t)) != 0) {
                FAIL_CHECK("raw " << raw << " decoded " << dv << " expected " << static_cast<double>(expect));
            }
        }
    }
}

TEST_CASE("codec: raw 43 of ObjLength (factor 0.1) reads back as exactly 4.3", "[codec]") {
    const SignalInfo* s = fsmh_can_test::signal_info<msg::ObjectSize>("ObjLength");
    REQUIRE(s != nullptr);
    Frame f{};
    f.id = msg::ObjectSize::kBaseId;
    f.dlc = 8U;
    fsmh_can_test::insert_raw(f, s->start_bit, s->length, 43);
    restamp(f);
    msg::ObjectSize m{};
    std::uint8_t c = 0U;
    std::uint8_t k = 0U;
    REQUIRE(fsmh_can::decode(f, m, c, k) == DecodeStatus::ok);
    const real_t expect = fsmh::R(4.3);
    CHECK(std::memcmp(&m.ObjLength, &expect, sizeof(real_t)) == 0);
    CHECK(static_cast<double>(m.ObjLength) == Approx(static_cast<double>(expect)).epsilon(0).margin(0));
    // And 4.3 encodes to raw 43 (not 42 from 4.2999... truncation).
    msg::ObjectSize t{};
    t.ObjLength = fsmh::R(4.3);
    t.ObjWidth = fsmh::R(1.9);
    REQUIRE(fsmh_can::encode(t, 0U, 0U, f) == EncodeStatus::ok);
    CHECK(fsmh_can_test::extract_raw(f, s->start_bit, s->length, false) == 43);
    CHECK(fsmh_can_test::extract_raw(f, 24U, 6U, false) == 19);  // ObjWidth 24|6
}

TEST_CASE("codec: round half away from zero, saturation and NaN in the scaling helper", "[codec]") {
    using fsmh_can::detail::Packer;
    using fsmh_can::detail::scaled_to_raw;
    struct Case {
        double x;
        std::int64_t raw;
        std::uint8_t saturated;
        std::uint8_t invalid;
    };
    const double inf = std::numeric_limits<double>::infinity();
    const Case cases[] = {
        {0.5, 1, 0, 0},     {-0.5, -1, 0, 0},    {2.5, 3, 0, 0},      {-2.5, -3, 0, 0},
        {1.49, 1, 0, 0},    {-1.49, -1, 0, 0},   {0.0, 0, 0, 0},      {99.5, 100, 0, 0},
        {100.49, 100, 0, 0}, {100.5, 100, 1, 0}, {-100.5, -100, 1, 0}, {inf, 100, 1, 0},
        {-inf, -100, 1, 0}, {std::numeric_limits<double>::quiet_NaN(), 0, 0, 1},
    };
    for (const Case& c : cases) {
        Packer p{0U, 0U, 0U};
        INFO("x = " << c.x);
        CHECK(scaled_to_raw(p, static_cast<real_t>(c.x), -100, 100) == c.raw);
        CHECK(p.saturated == c.saturated);
        CHECK(p.invalid == c.invalid);
    }
    // Through a real message: -0.0004 m/s^2 is -0.8 raw steps of EgoAccel -> -1 -> -0.0005.
    msg::EgoLong m{};
    m.EgoAccel = fsmh::R(-0.0004);
    Frame f{};
    std::uint8_t c = 0U;
    std::uint8_t k = 0U;
    REQUIRE(fsmh_can::encode(m, 0U, 0U, f) == EncodeStatus::ok);
    REQUIRE(fsmh_can::decode(f, m, c, k) == DecodeStatus::ok);
    CHECK(static_cast<double>(m.EgoAccel) == Approx(static_cast<double>(fsmh::R(-0.0005))).epsilon(0).margin(0));
}

TEMPLATE_TEST_CASE("codec: decode rejects wrong ids, DLCs and every flipped bit, outputs untouched", "[codec]",
                   FSMH_ALL_MESSAGES) {
    using M = TestType;
    std::mt19937_64 rng(0xBADU + M::kBaseId);
    const M sent = random_message<M>(rng);
    Frame good{};
    REQUIRE(fsmh_can::encode(sent, 9U, 0U, good) == EncodeStatus::ok);

    auto expect_rejected = [](const Frame& f, DecodeStatus status) {
        M out = sentinel<M>();
        const M before = out;
        std::uint8_t c = 0xEEU;
        std::uint8_t k = 0xEEU;
        CHECK(fsmh_can::decode(f, out, c, k) == status);
        CHECK(same_bytes(out, before));
        CHECK(c == 0xEEU);
        CHECK(k == 0xEEU);
    };

    SECTION("every single bit of bytes 0..7 flipped -> bad_crc") {
        for (std::uint32_t bit = 0U; bit < 64U; ++bit) {
            Frame f = good;
            f.data[bit / 8U] = static_cast<std::uint8_t>(f.data[bit / 8U] ^ (1U << (bit % 8U)));
            INFO("bit " << bit);
            expect_rejected(f, DecodeStatus::bad_crc);
        }
    }
    SECTION("DLC other than 8 -> wrong_dlc") {
        for (std::uint8_t dlc = 0U; dlc < 16U; ++dlc) {
            if (dlc != 8U) {
                Frame f = good;
                f.dlc = dlc;
                expect_rejected(f, DecodeStatus::wrong_dlc);
            }
        }
    }
    SECTION("ids outside base..base+slots-1 -> wrong_id, even with a matching CRC") {
        for (const std::uint32_t id : {M::kBaseId - 1U, M::kBaseId + M::kSlots, M::kBaseId + 0x1FU,
                                       M::kBaseId + 0x20U, std::uint32_t{0x000U}, std::uint32_t{0x7FFU},
                                       M::kBaseId | 0x80000000U}) {
            Frame f = good;
            f.id = id;
            restamp(f);
            INFO("id " << id);
            expect_rejected(f, DecodeStatus::wrong_id);
            std::uint8_t slot = 0xEEU;
            CHECK(fsmh_can::identify(id, slot) != M::kKind);
        }
        // Every other message's slot-0 id.
        for (const auto& other : fsmh_can::kMessages) {
            if (other.base_id != M::kBaseId) {
                Frame f = good;
                f.id = other.base_id;
                restamp(f);
                expect_rejected(f, DecodeStatus::wrong_id);
            }
        }
    }
    SECTION("a frame relabelled to another slot fails its CRC (the Data ID is protected)") {
        if (M::kSlots > 1U) {
            Frame f = good;
            f.id = M::kBaseId + 1U;
            expect_rejected(f, DecodeStatus::bad_crc);
        }
    }
}

TEMPLATE_TEST_CASE("codec: bench slots: base + k decodes as slot k, base + 16 does not", "[codec]",
                   FSMH_ALL_MESSAGES) {
    using M = TestType;
    std::mt19937_64 rng(0x510U + M::kBaseId);
    const M sent = random_message<M>(rng);
    for (std::uint32_t k = 0U; k < 17U; ++k) {
        Frame f{};
        const auto slot = static_cast<std::uint8_t>(k);
        std::uint8_t id_slot = 0xEEU;
        if (k < M::kSlots) {
            REQUIRE(fsmh_can::encode(sent, 1U, slot, f) == EncodeStatus::ok);
            CHECK(f.id == M::kBaseId + k);
            M got{};
            std::uint8_t c = 0U;
            std::uint8_t s = 0xEEU;
            REQUIRE(fsmh_can::decode(f, got, c, s) == DecodeStatus::ok);
            CHECK(s == slot);
            CHECK(fsmh_can::identify(f.id, id_slot) == M::kKind);
            CHECK(id_slot == slot);
        } else {
            Frame untouched{};
            std::memset(&untouched, 0x5A, sizeof(Frame));
            f = untouched;
            CHECK(fsmh_can::encode(sent, 1U, slot, f) == EncodeStatus::bad_slot);
            CHECK(std::memcmp(&f, &untouched, sizeof(Frame)) == 0);
            CHECK(fsmh_can::identify(M::kBaseId + k, id_slot) != M::kKind);
            CHECK(id_slot == 0xEEU);
        }
    }
    Frame f{};
    CHECK(fsmh_can::encode(sent, 1U, 255U, f) == EncodeStatus::bad_slot);
}

TEST_CASE("codec: identify covers exactly the DBC's id ranges", "[codec]") {
    for (std::uint32_t id = 0U; id <= 0x7FFU; ++id) {
        fsmh_can::MessageKind expect = fsmh_can::MessageKind::unknown;
        std::uint8_t expect_slot = 0U;
        for (std::uint8_t i = 0U; i < fsmh_can::kMessageCount; ++i) {
            const auto& mi = fsmh_can::kMessages[i];
            if (id >= mi.base_id && id < mi.base_id + mi.slots) {
                expect = static_cast<fsmh_can::MessageKind>(i + 1U);
                expect_slot = static_cast<std::uint8_t>(id - mi.base_id);
            }
        }
        std::uint8_t slot = 0xEEU;
        const fsmh_can::MessageKind kind = fsmh_can::identify(id, slot);
        CHECK(kind == expect);
        if (expect != fsmh_can::MessageKind::unknown) {
            CHECK(slot == expect_slot);
        } else {
            CHECK(slot == 0xEEU);
        }
    }
    std::uint8_t slot = 0U;
    CHECK(fsmh_can::identify(0x300U, slot) == fsmh_can::MessageKind::EcuStatus);
    CHECK(fsmh_can::identify(0x301U, slot) == fsmh_can::MessageKind::unknown);
    CHECK(fsmh_can::identify(0x100U | 0x800U, slot) == fsmh_can::MessageKind::unknown);
}

TEMPLATE_TEST_CASE("codec: counter nibble and payload_equal", "[codec]", FSMH_ALL_MESSAGES) {
    using M = TestType;
    std::mt19937_64 rng(0xC0U + M::kBaseId);
    const M m = random_message<M>(rng);
    Frame a{};
    Frame b{};
    REQUIRE(fsmh_can::encode(m, 3U, 0U, a) == EncodeStatus::ok);
    REQUIRE(fsmh_can::encode(m, 0x14U, 0U, b) == EncodeStatus::ok);  // only the low 4 bits are sent
    CHECK((b.data[1] & 0x0FU) == 4U);
    CHECK(fsmh_can::payload_equal(a, b));
    CHECK(a.data[0] != b.data[0]);  // the CRC covers the counter
    // Any change of a payload bit is a change.
    for (std::uint32_t bit = 12U; bit < 64U; ++bit) {
        Frame c = a;
        c.data[bit / 8U] = static_cast<std::uint8_t>(c.data[bit / 8U] ^ (1U << (bit % 8U)));
        CHECK_FALSE(fsmh_can::payload_equal(a, c));
    }
    // A changed signal value is a change.
    for (const auto& fd : fsmh_can_test::fields<M>()) {
        M m2 = m;
        const SignalInfo& s = info(fd);
        const double v = fd.get(m);
        const double step = fd.is_real ? 3.0 * s.factor : 1.0;
        fd.set(m2, (v + step <= s.max) ? v + step : v - step);
        Frame c{};
        REQUIRE(fsmh_can::encode(m2, 3U, 0U, c) == EncodeStatus::ok);
        CHECK_FALSE(fsmh_can::payload_equal(a, c));
    }
}
