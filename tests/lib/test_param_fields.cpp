// Unit tests of the public field table fsmh::param_fields() (lib/include/fsmh/params.hpp), which
// host tools use to set a real-valued parameter by its name (fsmh-sim sensitivity --vary).
//
// The expectations are the documented contract: the range table at the top of params.hpp (rows
// transcribed below for the fields this test probes) and validate()'s promise to name the first bad
// field. A row whose name did not belong to its member, a missing or repeated field, or a bound that
// differs from the documented one fails here.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <string>

#include "fsmh/params.hpp"

using fsmh::ParamField;
using fsmh::Params;
using fsmh::R;
using fsmh::real_t;

namespace {

// A value outside the field's documented range (below it when the lower end allows, else above).
real_t outside(const ParamField& f) {
    return f.lo_inclusive ? std::nextafter(f.lo, -std::numeric_limits<real_t>::infinity())
                          : f.lo;  // an exclusive lower end is itself outside
}

}  // namespace

TEST_CASE("param_fields: every row's name is its member's (validate names exactly that row)", "[params][fields]") {
    const auto& fields = fsmh::param_fields();
    REQUIRE(fields.size() == fsmh::kParamFieldCount);
    for (const ParamField& f : fields) {
        INFO(f.name);
        REQUIRE(f.member != nullptr);
        Params p{};
        p.*(f.member) = outside(f);
        const fsmh::ValidationResult v = fsmh::validate(p);
        CHECK(v.status == fsmh::Status::out_of_range);
        CHECK(std::strcmp(v.field, f.name) == 0);
        CHECK_FALSE(fsmh::in_range(p.*(f.member), f));
        CHECK(fsmh::in_range(Params{}.*(f.member), f));  // every default is inside its own range
    }
}

TEST_CASE("param_fields: names and members are unique, in declaration order", "[params][fields]") {
    std::set<std::string> names;
    const auto& fields = fsmh::param_fields();
    for (std::size_t k = 0; k < fields.size(); ++k) {
        CHECK(names.insert(fields[k].name).second);
        for (std::size_t j = 0; j < k; ++j) {
            CHECK(fields[j].member != fields[k].member);
        }
    }
    // Declaration order (params.hpp): dt_s first, tau_s, tau_check_lane_s, ..., reg157_ttc_margin_s last.
    CHECK(std::string(fields.front().name) == "dt_s");
    CHECK(std::string(fields[1].name) == "tau_s");
    CHECK(std::string(fields[2].name) == "tau_check_lane_s");
    CHECK(std::string(fields.back().name) == "reg157_ttc_margin_s");
    // 36 real-valued members (params.hpp): 23 for the fuzzy models and the escape corridor, 13 for the
    // regulation's other reference models.
    CHECK(fields.size() == 36U);
}

TEST_CASE("param_fields: the documented ranges (params.hpp table)", "[params][fields]") {
    struct Row {
        const char* name;
        double lo;
        double hi;
        bool lo_inclusive;
        bool hi_inclusive;
    };
    // Transcribed from the table in params.hpp, not from params.cpp.
    const Row rows[] = {
        {"tau_s", 0.0, 10.0, true, true},                   // [0, 10]
        {"tau_check_lane_s", 0.0, 10.0, true, true},        // [0, 10]
        {"b_comf_mps2", 0.0, 20.0, false, false},           // (0, 20)
        {"b_max_mps2", 0.0, 20.0, false, true},             // (0, 20]
        {"a_y_comf_mps2", 0.0, 20.0, false, false},         // (0, 20)
        {"a_y_evasive_mps2", 0.0, 20.0, false, true},       // (0, 20]
        {"lat_jerk_mps3", 0.0, 1000.0, false, true},        // (0, 1000]
        {"lat_clearance_m", 0.0, 10.0, false, true},        // (0, 10]
        {"d_margin_m", 0.0, 50.0, true, true},              // [0, 50]
        {"pfs_gap_margin_m", 0.0, 50.0, true, true},        // [0, 50]
        {"corridor_margin_lat_m", 0.0, 10.0, true, true},   // [0, 10]
        {"corridor_margin_lon_m", 0.0, 50.0, true, true},   // [0, 50]
    };
    for (const Row& row : rows) {
        INFO(row.name);
        const ParamField* found = nullptr;
        for (const ParamField& f : fsmh::param_fields()) {
            found = (std::strcmp(f.name, row.name) == 0) ? &f : found;
        }
        REQUIRE(found != nullptr);
        // exactly the documented bounds (neither below nor above)
        CHECK_FALSE(static_cast<double>(found->lo) < row.lo);
        CHECK_FALSE(static_cast<double>(found->lo) > row.lo);
        CHECK_FALSE(static_cast<double>(found->hi) < row.hi);
        CHECK_FALSE(static_cast<double>(found->hi) > row.hi);
        CHECK(found->lo_inclusive == row.lo_inclusive);
        CHECK(found->hi_inclusive == row.hi_inclusive);
        CHECK(fsmh::in_range(R(row.hi) - (row.hi_inclusive ? R(0.0) : R(0.5)), *found));
        CHECK_FALSE(fsmh::in_range(std::numeric_limits<real_t>::quiet_NaN(), *found));
        CHECK_FALSE(fsmh::in_range(std::numeric_limits<real_t>::infinity(), *found));
    }
}
