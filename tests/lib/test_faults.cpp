// Fail-safe tests of the six controllers (FSM, FSM-LC, FSM-H; cc_driver, rss, reg157) and the
// AnyState dispatcher for each (lib/include/fsmh/controllers.hpp, input ranges in types.hpp).
//
// Every class of bad input must give: phase == fault, exactly the documented
// fault bit, ax == -failsafe_decel_mps2 (or -kFallbackFailsafeDecel when the
// Setup itself is invalid), ay == 0, and a State byte-for-byte unchanged.
// Just-inside values give no fault; target_present == 0 makes the target
// fields irrelevant (garbage there is not a fault).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "fsmh/controllers.hpp"
#include "fsmh/params.hpp"
#include "fsmh/types.hpp"

using fsmh::Command;
using fsmh::Perception;
using fsmh::Phase;
using fsmh::R;
using fsmh::real_t;
using fsmh::Setup;

namespace {

constexpr real_t kNaN = std::numeric_limits<real_t>::quiet_NaN();
constexpr real_t kPInf = std::numeric_limits<real_t>::infinity();

double D(real_t v) { return static_cast<double>(v); }
real_t up(real_t v) { return std::nextafter(v, kPInf); }
real_t down(real_t v) { return std::nextafter(v, -kPInf); }

// failsafe_decel_mps2 is set to 7 (not the default 4) so that the test can tell the
// parameter apart from kFallbackFailsafeDecel (4).
constexpr double kFailsafe = 7.0;

Setup valid_setup() {
    fsmh::Params p{};
    p.failsafe_decel_mps2 = R(kFailsafe);
    Setup s{};
    const fsmh::ValidationResult r = fsmh::prepare(p, s);
    REQUIRE(r.status == fsmh::Status::ok);
    REQUIRE(s.valid == 1U);
    return s;
}

// A threatening but valid scene: ego 30 m/s, target 20 m/s 15 m ahead (bumper gap
// (15 - 2.15) - 2.15 = 10.7 m) in the ego lane (lateral gap -1.9 m), so every model leaves idle
// and the state moves on every valid tick:
//   FSM/FSM-H  PFS = 1 (d' = 8.7 < U = 30*0.75 + 900/12 - 400/14 = 68.9)
//   FSM-LC     PFS-LC = 1 (10.7 < U = 61.3)
//   CC         TTC 10.7/10 = 1.07 <= 2
//   RSS        10.7 < d_long(30, 20) = 76.68 and -1.9 < d_lat 0.8625
//   Reg157     TTC 1.07 <= 10/12 + 0.35 + 0.1 = 1.283
// The delays are 8 ticks (tau, CC, RSS) and 4 (Reg157), so 4 threatening ticks stay in them.
Perception threat() {
    Perception in{};
    in.ego_speed_mps = R(30.0);
    in.ego_accel_mps2 = R(0.0);
    in.ego_lat_pos_m = R(0.0);
    in.ego_lat_speed_mps = R(0.0);
    in.objects[0].rel_x_m = R(15.0);
    in.objects[0].rel_y_m = R(0.0);
    in.objects[0].speed_mps = R(20.0);
    in.objects[0].lat_speed_mps = R(0.0);
    in.objects[0].length_m = R(4.3);
    in.objects[0].width_m = R(1.9);
    in.objects[0].valid = 1U;
    in.left_lane_free = 1U;
    in.right_lane_free = 1U;
    return in;
}

// One controller under test: the six namespaces and the dispatcher for each model.
enum class Kind {
    fsm, fsm_lc, fsm_h, cc_driver, rss, reg157,
    any_fsm, any_fsm_lc, any_fsm_h, any_cc_driver, any_rss, any_reg157
};
const Kind kKinds[] = {Kind::fsm,     Kind::fsm_lc,     Kind::fsm_h,     Kind::cc_driver,     Kind::rss,
                       Kind::reg157,  Kind::any_fsm,    Kind::any_fsm_lc, Kind::any_fsm_h,  Kind::any_cc_driver,
                       Kind::any_rss, Kind::any_reg157};

const char* kind_name(Kind k) {
    switch (k) {
        case Kind::fsm: return "fsm::step";
        case Kind::fsm_lc: return "fsm_lc::step";
        case Kind::fsm_h: return "fsm_h::step";
        case Kind::cc_driver: return "cc_driver::step";
        case Kind::rss: return "rss::step";
        case Kind::reg157: return "reg157::step";
        case Kind::any_fsm: return "step(AnyState fsm)";
        case Kind::any_fsm_lc: return "step(AnyState fsm_lc)";
        case Kind::any_fsm_h: return "step(AnyState fsm_h)";
        case Kind::any_cc_driver: return "step(AnyState cc_driver)";
        case Kind::any_rss: return "step(AnyState rss)";
        case Kind::any_reg157: return "step(AnyState reg157)";
        default: break;
    }
    return "?";
}

/// The model an AnyState kind dispatches to (fsm for the typed kinds, unused there).
fsmh::Model any_model(Kind k) {
    switch (k) {
        case Kind::any_fsm_lc: return fsmh::Model::fsm_lc;
        case Kind::any_fsm_h: return fsmh::Model::fsm_h;
        case Kind::any_cc_driver: return fsmh::Model::cc_driver;
        case Kind::any_rss: return fsmh::Model::rss;
        case Kind::any_reg157: return fsmh::Model::reg157;
        default: break;
    }
    return fsmh::Model::fsm;
}

template <typename T>
std::vector<unsigned char> bytes_of(const T& v) {
    std::vector<unsigned char> b(sizeof(T));
    std::memcpy(b.data(), &v, sizeof(T));
    return b;
}

struct Runner {
    explicit Runner(Kind k) : kind(k) { reset(); }

    void reset() {
        fsmh::fsm::reset(s_fsm);
        fsmh::fsm_lc::reset(s_lc);
        fsmh::fsm_h::reset(s_h);
        fsmh::cc_driver::reset(s_cc);
        fsmh::rss::reset(s_rss);
        fsmh::reg157::reset(s_reg);
        fsmh::reset(s_any, any_model(kind));
    }

    Command step(const Setup& s, const Perception& in) {
        switch (kind) {
            case Kind::fsm: return fsmh::fsm::step(s, in, s_fsm);
            case Kind::fsm_lc: return fsmh::fsm_lc::step(s, in, s_lc);
            case Kind::fsm_h: return fsmh::fsm_h::step(s, in, s_h);
            case Kind::cc_driver: return fsmh::cc_driver::step(s, in, s_cc);
            case Kind::rss: return fsmh::rss::step(s, in, s_rss);
            case Kind::reg157: return fsmh::reg157::step(s, in, s_reg);
            default: break;
        }
        return fsmh::step(s, in, s_any);
    }

    // The state this controller owns, as bytes.
    std::vector<unsigned char> state_bytes() const {
        switch (kind) {
            case Kind::fsm: return bytes_of(s_fsm);
            case Kind::fsm_lc: return bytes_of(s_lc);
            case Kind::fsm_h: return bytes_of(s_h);
            case Kind::cc_driver: return bytes_of(s_cc);
            case Kind::rss: return bytes_of(s_rss);
            case Kind::reg157: return bytes_of(s_reg);
            default: break;
        }
        return bytes_of(s_any);
    }

    Kind kind;
    fsmh::fsm::State s_fsm{};
    fsmh::fsm_lc::State s_lc{};
    fsmh::fsm_h::State s_h{};
    fsmh::cc_driver::State s_cc{};
    fsmh::rss::State s_rss{};
    fsmh::reg157::State s_reg{};
    fsmh::AnyState s_any{};
};

void check_failsafe(const Command& c, std::uint16_t fault_bits, double decel) {
    INFO("faults 0x" << std::hex << c.faults << std::dec << " phase " << fsmh::phase_name(c.phase) << " ax "
                     << D(c.ax_mps2) << " ay " << D(c.ay_mps2));
    CHECK(std::string(fsmh::phase_name(c.phase)) == "fault");
    CHECK(c.phase == Phase::fault);
    CHECK(c.faults == fault_bits);
    CHECK(D(c.ax_mps2) == Approx(-decel).margin(0.0));
    CHECK(D(c.ay_mps2) == Approx(0.0).margin(0.0));
}

void check_no_fault(const Command& c) {
    INFO("faults 0x" << std::hex << c.faults << std::dec << " phase " << fsmh::phase_name(c.phase));
    CHECK(c.faults == 0U);
    CHECK(c.phase != Phase::fault);
}

// Bring the runner into a mid-delay state (3 threatening ticks: tau counting under way),
// then apply `bad` and check the fail-safe and that the state bytes did not move. Then
// a valid tick must move them (so the comparison is not vacuous).
void run_fault_case(Kind kind, const Setup& setup, const Perception& bad, std::uint16_t fault_bits, double decel) {
    INFO("controller " << kind_name(kind));
    Runner r(kind);
    const Setup good = valid_setup();
    for (int i = 0; i < 3; ++i) {
        const Command c = r.step(good, threat());
        REQUIRE(c.faults == 0U);
        REQUIRE(c.phase == Phase::perceiving);  // the delays are 8 and 4 ticks: still perceiving
    }
    const std::vector<unsigned char> before = r.state_bytes();
    const Command c = r.step(setup, bad);
    check_failsafe(c, fault_bits, decel);
    const std::vector<unsigned char> after = r.state_bytes();
    REQUIRE(before.size() == after.size());
    CHECK(std::memcmp(before.data(), after.data(), before.size()) == 0);
    // a second faulted tick in a row changes nothing either
    const Command c2 = r.step(setup, bad);
    check_failsafe(c2, fault_bits, decel);
    CHECK(std::memcmp(before.data(), r.state_bytes().data(), before.size()) == 0);
    // control: a valid tick does advance the state
    const Command ok = r.step(good, threat());
    CHECK(ok.faults == 0U);
    CHECK(std::memcmp(before.data(), r.state_bytes().data(), before.size()) != 0);
}

// From the initial state too (the idle state must not be left by a faulted tick).
void run_fault_case_from_reset(Kind kind, const Setup& setup, const Perception& bad, std::uint16_t fault_bits,
                               double decel) {
    INFO("controller " << kind_name(kind) << " from reset");
    Runner r(kind);
    const std::vector<unsigned char> before = r.state_bytes();
    check_failsafe(r.step(setup, bad), fault_bits, decel);
    CHECK(std::memcmp(before.data(), r.state_bytes().data(), before.size()) == 0);
}

void expect_fault_everywhere(const Perception& bad, std::uint16_t fault_bits) {
    const Setup s = valid_setup();
    for (const Kind k : kKinds) {
        run_fault_case(k, s, bad, fault_bits, kFailsafe);
        run_fault_case_from_reset(k, s, bad, fault_bits, kFailsafe);
    }
}

void expect_no_fault_everywhere(const Perception& in) {
    const Setup s = valid_setup();
    for (const Kind k : kKinds) {
        INFO("controller " << kind_name(k));
        Runner r(k);
        check_no_fault(r.step(s, in));
        check_no_fault(r.step(s, in));
    }
}

// A perception field: the ego's own, or one of objects[0] (the object slot the range table applies to).
using RealField = real_t& (*)(Perception&);

struct Field {
    const char* name;
    RealField field;
};

const Field kEgoFields[] = {
    {"ego_speed_mps", [](Perception& q) -> real_t& { return q.ego_speed_mps; }},
    {"ego_accel_mps2", [](Perception& q) -> real_t& { return q.ego_accel_mps2; }},
    {"ego_lat_pos_m", [](Perception& q) -> real_t& { return q.ego_lat_pos_m; }},
    {"ego_lat_speed_mps", [](Perception& q) -> real_t& { return q.ego_lat_speed_mps; }},
};

const Field kTargetFields[] = {
    {"objects[0].rel_x_m", [](Perception& q) -> real_t& { return q.objects[0].rel_x_m; }},
    {"objects[0].rel_y_m", [](Perception& q) -> real_t& { return q.objects[0].rel_y_m; }},
    {"objects[0].speed_mps", [](Perception& q) -> real_t& { return q.objects[0].speed_mps; }},
    {"objects[0].lat_speed_mps", [](Perception& q) -> real_t& { return q.objects[0].lat_speed_mps; }},
    {"objects[0].length_m", [](Perception& q) -> real_t& { return q.objects[0].length_m; }},
    {"objects[0].width_m", [](Perception& q) -> real_t& { return q.objects[0].width_m; }},
};

// The types.hpp range table.
struct Range {
    const char* name;
    RealField field;
    double lo;
    double hi;
    bool lo_inclusive;
    bool hi_inclusive;
    bool ego;
};

const Range kRanges[] = {
    {"ego_speed_mps", [](Perception& q) -> real_t& { return q.ego_speed_mps; }, 0.0, 100.0, true, true, true},               // [0, 100]
    {"ego_accel_mps2", [](Perception& q) -> real_t& { return q.ego_accel_mps2; }, -50.0, 50.0, true, true, true},            // [-50, 50]
    {"ego_lat_pos_m", [](Perception& q) -> real_t& { return q.ego_lat_pos_m; }, -20.0, 20.0, true, true, true},              // [-20, 20]
    {"ego_lat_speed_mps", [](Perception& q) -> real_t& { return q.ego_lat_speed_mps; }, -20.0, 20.0, true, true, true},      // [-20, 20]
    {"objects[0].rel_x_m", [](Perception& q) -> real_t& { return q.objects[0].rel_x_m; }, -1000.0, 1000.0, true, true, false},       // [-1000, 1000]
    {"objects[0].rel_y_m", [](Perception& q) -> real_t& { return q.objects[0].rel_y_m; }, -100.0, 100.0, true, true, false},         // [-100, 100]
    {"objects[0].speed_mps", [](Perception& q) -> real_t& { return q.objects[0].speed_mps; }, 0.0, 100.0, true, true, false},        // [0, 100]
    {"objects[0].lat_speed_mps", [](Perception& q) -> real_t& { return q.objects[0].lat_speed_mps; }, -20.0, 20.0, true, true, false},  // [-20, 20]
    {"objects[0].length_m", [](Perception& q) -> real_t& { return q.objects[0].length_m; }, 0.0, 30.0, false, true, false},          // (0, 30]
    {"objects[0].width_m", [](Perception& q) -> real_t& { return q.objects[0].width_m; }, 0.0, 5.0, false, true, false},             // (0, 5]
};

}  // namespace

// ======================================================== non-finite ==

TEST_CASE("faults/ego fields NaN, +inf, -inf -> kEgoNonFinite", "[faults]") {
    const real_t bad[] = {kNaN, kPInf, -kPInf};
    for (const Field& f : kEgoFields) {
        for (const real_t v : bad) {
            INFO(f.name << " = " << D(v));
            Perception in = threat();
            f.field(in) = v;
            expect_fault_everywhere(in, fsmh::fault::kEgoNonFinite);
        }
    }
}

TEST_CASE("faults/target fields NaN, +inf, -inf -> kTargetNonFinite", "[faults]") {
    const real_t bad[] = {kNaN, kPInf, -kPInf};
    for (const Field& f : kTargetFields) {
        for (const real_t v : bad) {
            INFO(f.name << " = " << D(v));
            Perception in = threat();
            f.field(in) = v;
            expect_fault_everywhere(in, fsmh::fault::kTargetNonFinite);
        }
    }
}

// ============================================================ ranges ==

TEST_CASE("faults/negative speeds", "[faults]") {
    {
        Perception in = threat();
        in.ego_speed_mps = R(-1.0);
        expect_fault_everywhere(in, fsmh::fault::kEgoRange);
    }
    {
        Perception in = threat();
        in.objects[0].speed_mps = R(-1.0);
        expect_fault_everywhere(in, fsmh::fault::kTargetRange);
    }
    {
        Perception in = threat();
        in.ego_speed_mps = -std::numeric_limits<real_t>::denorm_min();  // the smallest negative speed
        expect_fault_everywhere(in, fsmh::fault::kEgoRange);
    }
}

TEST_CASE("faults/every range bound: just outside faults, just inside does not", "[faults]") {
    for (const Range& r : kRanges) {
        const real_t lo = R(r.lo);
        const real_t hi = R(r.hi);
        const real_t lo_in = r.lo_inclusive ? lo : up(lo);
        const real_t lo_out = r.lo_inclusive ? down(lo) : lo;
        const real_t hi_in = r.hi_inclusive ? hi : down(hi);
        const real_t hi_out = r.hi_inclusive ? up(hi) : hi;
        const std::uint16_t bit = r.ego ? fsmh::fault::kEgoRange : fsmh::fault::kTargetRange;
        {
            INFO(r.name << " just below: " << D(lo_out));
            Perception in = threat();
            r.field(in) = lo_out;
            expect_fault_everywhere(in, bit);
        }
        {
            INFO(r.name << " just above: " << D(hi_out));
            Perception in = threat();
            r.field(in) = hi_out;
            expect_fault_everywhere(in, bit);
        }
        {
            INFO(r.name << " at the lower bound (inside): " << D(lo_in));
            Perception in = threat();
            r.field(in) = lo_in;
            expect_no_fault_everywhere(in);
        }
        {
            INFO(r.name << " at the upper bound (inside): " << D(hi_in));
            Perception in = threat();
            r.field(in) = hi_in;
            expect_no_fault_everywhere(in);
        }
    }
}

TEST_CASE("faults/target dimensions <= 0", "[faults]") {
    const real_t bad[] = {R(0.0), R(-0.0), R(-1.0), -std::numeric_limits<real_t>::denorm_min()};
    for (const real_t v : bad) {
        INFO("dimension " << D(v));
        Perception in = threat();
        in.objects[0].length_m = v;
        expect_fault_everywhere(in, fsmh::fault::kTargetRange);
        in = threat();
        in.objects[0].width_m = v;
        expect_fault_everywhere(in, fsmh::fault::kTargetRange);
    }
}

// ============================================================= flags ==

TEST_CASE("faults/flag bytes other than 0 or 1 -> kFlags", "[faults]") {
    const std::uint8_t bad[] = {2U, 255U};
    for (const std::uint8_t v : bad) {
        INFO("flag value " << static_cast<int>(v));
        Perception in = threat();
        in.objects[0].valid = v;
        expect_fault_everywhere(in, fsmh::fault::kFlags);
        in = threat();
        in.left_lane_free = v;
        expect_fault_everywhere(in, fsmh::fault::kFlags);
        in = threat();
        in.right_lane_free = v;
        expect_fault_everywhere(in, fsmh::fault::kFlags);
    }
    // 0 and 1 are fine in each flag
    Perception in = threat();
    in.left_lane_free = 0U;
    in.right_lane_free = 0U;
    expect_no_fault_everywhere(in);
    in.objects[0].valid = 0U;
    expect_no_fault_everywhere(in);
}

// ============================================================ params ==

TEST_CASE("faults/unprepared Setup -> kParams, fallback deceleration", "[faults]") {
    const Setup unprepared{};  // valid == 0
    REQUIRE(unprepared.valid == 0U);
    const double fallback = D(fsmh::kFallbackFailsafeDecel);
    CHECK(fallback == Approx(4.0));
    for (const Kind k : kKinds) {
        run_fault_case(k, unprepared, threat(), fsmh::fault::kParams, fallback);
        run_fault_case_from_reset(k, unprepared, threat(), fsmh::fault::kParams, fallback);
    }
}

TEST_CASE("faults/Setup from invalid params -> kParams, fallback (not the params') deceleration", "[faults]") {
    fsmh::Params p{};
    p.failsafe_decel_mps2 = R(kFailsafe);  // must NOT be used: the Setup is invalid
    p.b_comf_mps2 = kNaN;
    Setup s{};
    REQUIRE(fsmh::prepare(p, s).status == fsmh::Status::out_of_range);
    REQUIRE(s.valid == 0U);
    const double fallback = D(fsmh::kFallbackFailsafeDecel);
    for (const Kind k : kKinds) {
        run_fault_case(k, s, threat(), fsmh::fault::kParams, fallback);
    }
    // an inconsistent parameter set too
    fsmh::Params q{};
    q.failsafe_decel_mps2 = R(kFailsafe);
    q.a_y_comf_mps2 = R(6.0);
    Setup s2{};
    REQUIRE(fsmh::prepare(q, s2).status == fsmh::Status::inconsistent);
    for (const Kind k : kKinds) {
        run_fault_case(k, s2, threat(), fsmh::fault::kParams, fallback);
    }
    // an invalid Setup makes the inputs moot: bad inputs still report kParams only
    Perception bad = threat();
    bad.ego_speed_mps = kNaN;
    bad.objects[0].width_m = R(-1.0);
    bad.left_lane_free = 7U;
    for (const Kind k : kKinds) {
        run_fault_case(k, s, bad, fsmh::fault::kParams, fallback);
    }
}

TEST_CASE("faults/failsafe_decel_mps2 = 0 commands ax = 0 (still phase fault)", "[faults]") {
    fsmh::Params p{};
    p.failsafe_decel_mps2 = R(0.0);
    Setup s{};
    REQUIRE(fsmh::prepare(p, s).status == fsmh::Status::ok);
    Perception in = threat();
    in.ego_lat_pos_m = kNaN;
    for (const Kind k : kKinds) {
        INFO(kind_name(k));
        Runner r(k);
        check_failsafe(r.step(s, in), fsmh::fault::kEgoNonFinite, 0.0);
    }
}

// ====================================================== combinations ==

TEST_CASE("faults/several bad inputs set several bits", "[faults]") {
    Perception in = threat();
    in.ego_accel_mps2 = kNaN;        // kEgoNonFinite
    in.objects[0].rel_x_m = R(2000.0);   // kTargetRange
    in.right_lane_free = 2U;         // kFlags
    expect_fault_everywhere(in,
                            static_cast<std::uint16_t>(fsmh::fault::kEgoNonFinite | fsmh::fault::kTargetRange |
                                                       fsmh::fault::kFlags));
    in = threat();
    in.ego_speed_mps = R(150.0);     // kEgoRange
    in.objects[0].speed_mps = kNaN;      // kTargetNonFinite
    expect_fault_everywhere(in, static_cast<std::uint16_t>(fsmh::fault::kEgoRange | fsmh::fault::kTargetNonFinite));
    // ego non-finite and out of range at once: non-finite is reported (NaN fails every comparison)
    in = threat();
    in.ego_speed_mps = kNaN;
    in.ego_lat_pos_m = R(50.0);
    expect_fault_everywhere(in, fsmh::fault::kEgoNonFinite);
}

// =================================================== absent target ==

TEST_CASE("faults/target_present == 0: target fields are ignored, garbage is not a fault", "[faults]") {
    Perception in = threat();
    in.objects[0].valid = 0U;
    in.objects[0].rel_x_m = kNaN;
    in.objects[0].rel_y_m = kNaN;
    in.objects[0].speed_mps = kNaN;
    in.objects[0].lat_speed_mps = kNaN;
    in.objects[0].length_m = kNaN;
    in.objects[0].width_m = kNaN;
    expect_no_fault_everywhere(in);
    // infinities and out-of-range values likewise
    in.objects[0].rel_x_m = kPInf;
    in.objects[0].rel_y_m = -kPInf;
    in.objects[0].speed_mps = R(-5.0);
    in.objects[0].lat_speed_mps = R(1e6);
    in.objects[0].length_m = R(0.0);
    in.objects[0].width_m = R(-1.0);
    expect_no_fault_everywhere(in);
    // but the ego fields are still checked
    in.ego_lat_speed_mps = kNaN;
    expect_fault_everywhere(in, fsmh::fault::kEgoNonFinite);
}

// ============================================ dispatcher model tag ==

TEST_CASE("faults/AnyState with an unknown model tag commands the fail-safe", "[faults]") {
    const Setup s = valid_setup();
    // 6 is the first tag past the six models (kModelCount), 7 and 255 further out.
    for (const std::uint8_t tag : {std::uint8_t{6U}, std::uint8_t{7U}, std::uint8_t{255U}}) {
        INFO("model tag " << static_cast<int>(tag));
        fsmh::AnyState st{};
        fsmh::reset(st, fsmh::Model::fsm_h);
        st.model = static_cast<fsmh::Model>(tag);
        const std::vector<unsigned char> before = bytes_of(st);
        const Command c = fsmh::step(s, threat(), st);
        CHECK(c.phase == Phase::fault);
        CHECK((c.faults & fsmh::fault::kParams) != 0U);
        CHECK(D(c.ax_mps2) == Approx(-kFailsafe).margin(0.0));
        CHECK(D(c.ay_mps2) == Approx(0.0).margin(0.0));
        CHECK(std::memcmp(before.data(), bytes_of(st).data(), before.size()) == 0);
    }
}

TEST_CASE("faults/AnyState dispatches to each model: same command bits, only that model's state moves", "[faults]") {
    const Setup s = valid_setup();
    const Kind typed[] = {Kind::fsm, Kind::fsm_lc, Kind::fsm_h, Kind::cc_driver, Kind::rss, Kind::reg157};
    const Kind any[] = {Kind::any_fsm,       Kind::any_fsm_lc, Kind::any_fsm_h,
                        Kind::any_cc_driver, Kind::any_rss,    Kind::any_reg157};
    for (std::size_t m = 0U; m < 6U; ++m) {
        INFO(kind_name(any[m]));
        Runner t(typed[m]);
        Runner a(any[m]);
        REQUIRE(a.s_any.model == any_model(any[m]));
        CHECK(static_cast<std::size_t>(a.s_any.model) == m);  // Model values are 0..5 in this order
        const fsmh::AnyState reset_state = a.s_any;
        // 10 ticks: through the delay (4 or 8 ticks) into the reaction, then a fault, then more.
        for (int k = 0; k < 12; ++k) {
            Perception in = threat();
            if (k == 9) {
                in.ego_speed_mps = kNaN;
            }
            const Command ct = t.step(s, in);
            const Command ca = a.step(s, in);
            CHECK(std::memcmp(&ct, &ca, sizeof(Command)) == 0);
        }
        CHECK(a.s_any.model == reset_state.model);
        // the selected member moved exactly as the typed state did; the others did not move
        const fsmh::AnyState& st = a.s_any;
        CHECK((std::memcmp(&st.fsm, &reset_state.fsm, sizeof st.fsm) == 0) == (m != 0U));
        CHECK((std::memcmp(&st.fsm_lc, &reset_state.fsm_lc, sizeof st.fsm_lc) == 0) == (m != 1U));
        CHECK((std::memcmp(&st.fsm_h, &reset_state.fsm_h, sizeof st.fsm_h) == 0) == (m != 2U));
        CHECK((std::memcmp(&st.cc_driver, &reset_state.cc_driver, sizeof st.cc_driver) == 0) == (m != 3U));
        CHECK((std::memcmp(&st.rss, &reset_state.rss, sizeof st.rss) == 0) == (m != 4U));
        CHECK((std::memcmp(&st.reg157, &reset_state.reg157, sizeof st.reg157) == 0) == (m != 5U));
        switch (m) {
            case 3U: CHECK(std::memcmp(&st.cc_driver, &t.s_cc, sizeof st.cc_driver) == 0); break;
            case 4U: CHECK(std::memcmp(&st.rss, &t.s_rss, sizeof st.rss) == 0); break;
            case 5U: CHECK(std::memcmp(&st.reg157, &t.s_reg, sizeof st.reg157) == 0); break;
            default: break;
        }
    }
}

TEST_CASE("faults/the reference models' fail-safe from inside the reaction, not only the delay", "[faults]") {
    // After the delay (12 threatening ticks: braking), a faulted tick commands the fail-safe and
    // leaves the deceleration and the counters as they were: the next valid tick continues the ramp.
    const Setup s = valid_setup();
    for (const Kind k : {Kind::cc_driver, Kind::rss, Kind::reg157}) {
        INFO(kind_name(k));
        Runner with_fault(k);
        Runner without(k);
        for (int i = 0; i < 12; ++i) {
            const bool delay_over = i >= ((k == Kind::reg157) ? 4 : 8);
            REQUIRE(with_fault.step(s, threat()).phase == (delay_over ? Phase::braking : Phase::perceiving));
            (void)without.step(s, threat());
        }
        const std::vector<unsigned char> before = with_fault.state_bytes();
        Perception bad = threat();
        bad.objects[0].width_m = R(0.0);
        check_failsafe(with_fault.step(s, bad), fsmh::fault::kTargetRange, kFailsafe);
        CHECK(std::memcmp(before.data(), with_fault.state_bytes().data(), before.size()) == 0);
        const Command a = with_fault.step(s, threat());
        const Command b = without.step(s, threat());
        CHECK(a.phase == Phase::braking);
        CHECK(std::memcmp(&a, &b, sizeof(Command)) == 0);
    }
}
