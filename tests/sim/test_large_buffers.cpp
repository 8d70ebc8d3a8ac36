// fsmh-sim — the sweep's large buffers: the result rows on 2 MiB-aligned mappings (large_pages.hpp)
// and the cells of cases.csv (its pieces: test_cases_stream.cpp).
#include <catch2/catch.hpp>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "fsmh_sim/grids.hpp"
#include "fsmh_sim/large_pages.hpp"
#include "fsmh_sim/outputs.hpp"
#include "fsmh_sim/sweep.hpp"

TEST_CASE("large buffers: blocks from 4 MiB on are 2 MiB-aligned, hold their values, copy and move", "[sim]") {
    constexpr std::size_t kMiB = std::size_t{1} << 20U;
    // 160-byte rows as in CaseResults: 40,000 of them are 6.4 MB, a mapped block.
    struct Row {
        double values[20];
    };
    static_assert(sizeof(Row) == 160U, "the rows of this test are CaseResult-sized");
    std::vector<Row, fsmh_sim::LargePageAllocator<Row>> rows(40000U);
    REQUIRE(rows.size() * sizeof(Row) >= fsmh_sim::kLargeBlockBytes);
    CHECK(reinterpret_cast<std::uintptr_t>(rows.data()) % (2U * kMiB) == 0U);
    for (std::size_t k = 0; k < rows.size(); ++k) {
        rows[k].values[0] = static_cast<double>(k);
        rows[k].values[19] = -static_cast<double>(k);
    }
    const std::vector<Row, fsmh_sim::LargePageAllocator<Row>> copy = rows;
    CHECK(reinterpret_cast<std::uintptr_t>(copy.data()) % (2U * kMiB) == 0U);
    CHECK(copy[39999].values[0] == Approx(39999.0));
    CHECK(copy[12345].values[19] == Approx(-12345.0));
    std::vector<Row, fsmh_sim::LargePageAllocator<Row>> moved = std::move(rows);
    CHECK(moved[7].values[0] == Approx(7.0));
    moved.resize(80000U);  // grows into a new mapping, keeps the values
    CHECK(moved[39999].values[19] == Approx(-39999.0));
    // Small blocks come from operator new: any address, still usable.
    std::vector<Row, fsmh_sim::LargePageAllocator<Row>> few(3U);
    few[2].values[5] = 2.5;
    CHECK(few[2].values[5] == Approx(2.5));
}

TEST_CASE("large buffers: reserve_large keeps its storage through a copy assignment that fits", "[sim]") {
    // study.cpp reserves the copy of a sweep's case list with reserve_large() and then assigns the
    // whole request: the copy must land in that storage, not in a new allocation.
    const std::vector<fsmh_sim::CaseSpec> paper = fsmh_sim::grid_paper(157);
    std::vector<fsmh_sim::CaseSpec> copy;
    fsmh_sim::reserve_large(copy, paper.size());
    REQUIRE(copy.capacity() >= paper.size());
    const fsmh_sim::CaseSpec* const storage = copy.data();
    copy = paper;
    CHECK(copy.data() == storage);
    REQUIRE(copy.size() == paper.size());
    CHECK(copy[75599].long_dist_m == Approx(paper[75599].long_dist_m));
    // Reserving less than the capacity changes nothing.
    fsmh_sim::reserve_large(copy, 10U);
    CHECK(copy.data() == storage);
}

TEST_CASE("large buffers: prefault_pages writes one zero per 4 KiB page of the range, on any number of threads",
          "[sim]") {
    // The range starts 17 bytes into a page and ends 50 bytes short of the buffer: its pages are
    // touched at offsets 0, 4096, 8192, ... from its start, ceil(bytes / 4096) of them, and nothing
    // outside it is written.
    constexpr std::size_t kBuffer = (std::size_t{5} << 20U) + 123U;
    constexpr std::size_t kStart = 4096U + 17U;
    constexpr std::size_t kBytes = kBuffer - kStart - 50U;
    constexpr std::size_t kTouched = (kBytes + 4095U) / 4096U;  // 5,238,840 bytes: 1279 whole pages and 56 bytes, 1280
    static_assert(kTouched == 1280U, "the hand count of the pages");
    for (const std::int32_t threads : {1, 2, 3, 7, 0}) {
        std::vector<unsigned char> buffer(kBuffer, 0xABU);
        fsmh_sim::prefault_pages(buffer.data() + kStart, kBytes, threads);
        std::size_t zeros = 0U;
        bool only_page_starts = true;
        for (std::size_t k = 0; k < kBuffer; ++k) {
            if (buffer[k] == 0U) {
                ++zeros;
                only_page_starts = only_page_starts && (k >= kStart) && ((k - kStart) % 4096U == 0U) &&
                                   (k < kStart + kBytes);
            } else if (buffer[k] != 0xABU) {
                only_page_starts = false;
            }
        }
        INFO("threads " << threads);
        CHECK(zeros == kTouched);
        CHECK(only_page_starts);
    }
    // An empty range touches nothing.
    std::vector<unsigned char> one(16U, 0xABU);
    fsmh_sim::prefault_pages(one.data(), 0U, 2);
    CHECK(one[0] == 0xABU);
}

TEST_CASE("cases.csv cells: format_double is std::to_chars' shortest form, whole numbers included", "[sim]") {
    // The reference is the standard library's shortest round-trip form (what the cells have always
    // been); format_double writes whole numbers in [0, 10^4) as integers, which must be the same text.
    auto shortest = [](double v) {
        char buf[64];
        const auto res = std::to_chars(buf, buf + sizeof(buf), v);
        return std::string(buf, res.ptr);
    };
    std::size_t differ = 0U;
    for (std::int32_t k = -20000; k <= 200000; ++k) {
        const double v = static_cast<double>(k);
        differ += (fsmh_sim::format_double(v) == shortest(v)) ? 0U : 1U;
        const double near_whole = std::nextafter(v, 1e9);  // not whole: the general path
        differ += (fsmh_sim::format_double(near_whole) == shortest(near_whole)) ? 0U : 1U;
    }
    CHECK(differ == 0U);
    CHECK(fsmh_sim::format_double(-0.0) == "-0");
    CHECK(fsmh_sim::format_double(0.0) == "0");
    CHECK(fsmh_sim::format_double(1.0) == "1");
    CHECK(fsmh_sim::format_double(9999.0) == "9999");
    CHECK(fsmh_sim::format_double(100000.0) == "1e+05");
    CHECK(fsmh_sim::format_double(0.5) == "0.5");
    CHECK(fsmh_sim::format_double(1e-7) == "1e-07");
    CHECK(fsmh_sim::format_double(12.261386908573419) == "12.261386908573419");
}

TEST_CASE("cases.csv rows at their widest: every outcome cell at its longest text, FSM and a lateral model", "[sim]") {
    // The row writer formats into fixed stack buffers: the widest values of every cell must come out
    // whole. Expected rows written out by hand: INT32_MIN / INT32_MAX in the integer cells and
    // -2.2250738585072014e-308 (-DBL_MIN, 24 characters, the longest shortest form) in the doubles.
    fsmh_sim::SweepRequest request;
    fsmh_sim::CaseSpec spec;
    spec.ego_kmh = 130.0;
    spec.cutin_kmh = 10.0;
    spec.long_dist_m = 12.261386908573419;
    spec.lat_vel_mps = 0.5;
    request.cases = {spec};
    request.models = {fsmh::Model::fsm, fsmh::Model::fsm_lc};
    const double widest = -std::numeric_limits<double>::min();
    fsmh_sim::CaseResult r;
    r.crash = true;
    r.crash_type = std::numeric_limits<std::int32_t>::min();
    r.crash_step = std::numeric_limits<std::int32_t>::min();
    r.impact_speed_ego = widest;
    r.impact_speed_rel = widest;
    r.react_step = std::numeric_limits<std::int32_t>::min();
    r.max_pfs = widest;
    r.max_cfs = widest;
    r.min_ttc = widest;
    r.has_min_ttc = true;
    r.steered = true;
    r.pfs_only = true;
    r.switch_step = std::numeric_limits<std::int32_t>::max();
    r.switch_ttc = widest;
    r.cfs_lc_steered = true;
    fsmh_sim::SweepResult result;
    result.results.assign(2U, fsmh_sim::CaseResults(1U, r));
    const std::string d = "-2.2250738585072014e-308";
    const std::string i_min = "-2147483648";
    const std::string head = ",130,10,12.261386908573419,0.5,True," + i_min + "," + i_min + "," + d + "," + d + "," +
                             i_min + "," + d + "," + d + "," + d + ",";
    const std::string expected =
        "model,ego_kmh,cutin_kmh,long_dist,lat_vel,crash,crash_type,crash_step,impact_speed_ego,impact_speed_rel,"
        "react_step,max_pfs,max_cfs,min_ttc,steered,pfs_only,switch_step,switch_ttc,cfs_lc_steered,case_id\n"
        "fsm" + head + ",,,,,0\n" +
        "fsm-lc" + head + "True,True,2147483647," + d + ",True,0\n";
    CHECK(fsmh_sim::cases_csv(request, result) == expected);
}
