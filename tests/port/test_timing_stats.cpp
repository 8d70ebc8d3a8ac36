// fsmh tests — timing statistics of the real-time loop
// (port/include/fsmh_port/timing_stats.hpp): the log-linear histogram's
// buckets and nearest-rank percentiles against hand-computed values, the
// cycle recording, and the atomic JSON report.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "counting_alloc.hpp"
#include "fsmh_port/timing_stats.hpp"
#include "port_test_support.hpp"

using fsmh_port::TimeHistogram;

TEST_CASE("timing: values below 128 ns have a bucket each; above, buckets are 1/128 wide", "[port][timing]") {
    for (std::int64_t v = 0; v < 128; ++v) {
        const std::size_t b = TimeHistogram::bucket_of(v);
        CHECK(TimeHistogram::bucket_low(b) == v);
        CHECK(TimeHistogram::bucket_high(b) == v);
    }
    // Hand-computed: 128..255 step 1; 256..511 step 2; 1000 = 0b1111101000 lies in
    // [2^9, 2^10) with step 2^(9-7) = 4: bucket [1000, 1003]; 1,000,000 in
    // [2^19, 2^20) with step 2^12 = 4096: 1,000,000 = 244 * 4096 + 576, bucket
    // [999,424, 1,003,519].
    CHECK(TimeHistogram::bucket_low(TimeHistogram::bucket_of(200)) == 200);
    CHECK(TimeHistogram::bucket_high(TimeHistogram::bucket_of(257)) == 257);
    CHECK(TimeHistogram::bucket_low(TimeHistogram::bucket_of(257)) == 256);
    CHECK(TimeHistogram::bucket_low(TimeHistogram::bucket_of(1000)) == 1000);
    CHECK(TimeHistogram::bucket_high(TimeHistogram::bucket_of(1001)) == 1003);
    CHECK(TimeHistogram::bucket_low(TimeHistogram::bucket_of(1000000)) == 999424);
    CHECK(TimeHistogram::bucket_high(TimeHistogram::bucket_of(1000000)) == 1003519);
    CHECK(TimeHistogram::bucket_of(INT64_MAX) == TimeHistogram::kBuckets - 1U);
    CHECK(TimeHistogram::bucket_high(TimeHistogram::kBuckets - 1U) == INT64_MAX);

    // Every value lies in its bucket, buckets are contiguous and at most 1/128 wide.
    std::mt19937_64 rng(157U);
    for (int k = 0; k < 100000; ++k) {
        const auto v = static_cast<std::int64_t>(rng() >> (1U + rng() % 62U));
        const std::size_t b = TimeHistogram::bucket_of(v);
        const std::int64_t lo = TimeHistogram::bucket_low(b);
        const std::int64_t hi = TimeHistogram::bucket_high(b);
        REQUIRE(lo <= v);
        REQUIRE(v <= hi);
        REQUIRE(static_cast<double>(hi - lo + 1) <= static_cast<double>(lo) / 128.0 + 1.0);
    }
    for (std::size_t b = 1U; b < TimeHistogram::kBuckets; ++b) {
        REQUIRE(TimeHistogram::bucket_low(b) == TimeHistogram::bucket_high(b - 1U) + 1);
    }
}

TEST_CASE("timing: percentiles are the nearest rank, to within the bucket width", "[port][timing]") {
    auto h = std::make_unique<TimeHistogram>();
    CHECK(h->count() == 0U);
    CHECK(h->percentile_ns(0.5) == 0);
    // 1, 2, ..., 1000 us, in a shuffled order.
    std::vector<std::int64_t> values;
    for (std::int64_t k = 1; k <= 1000; ++k) {
        values.push_back(k * 1000);
    }
    std::shuffle(values.begin(), values.end(), std::mt19937(7U));
    for (const std::int64_t v : values) {
        h->record(v);
    }
    CHECK(h->count() == 1000U);
    CHECK(h->min_ns() == 1000);
    CHECK(h->max_ns() == 1000000);
    CHECK(h->mean_ns() == Approx(500500.0));
    // Nearest rank: p50 -> the 500th smallest (500 us), p99 -> 990th, p99.9 -> 999th;
    // reported as the top of its bucket: at most 1/128 above.
    const auto within = [](std::int64_t got, std::int64_t exact) {
        return (got >= exact) && (static_cast<double>(got) <= static_cast<double>(exact) * (1.0 + 1.0 / 128.0));
    };
    CHECK(within(h->percentile_ns(0.50), 500000));
    CHECK(within(h->percentile_ns(0.90), 900000));
    CHECK(within(h->percentile_ns(0.99), 990000));
    CHECK(within(h->percentile_ns(0.999), 999000));
    CHECK(h->percentile_ns(1.0) == 1000000);
    CHECK(h->percentile_ns(0.0) == 1000);
    // The top bucket holds 1,000,000 (bucket [999,424, 1,003,519]): clamped to the maximum.
    CHECK(h->percentile_ns(0.9999) == 1000000);
}

TEST_CASE("timing: percentiles never leave [min, max] and keep their order", "[port][timing]") {
    auto h = std::make_unique<TimeHistogram>();
    std::mt19937_64 rng(11U);
    std::lognormal_distribution<double> d(10.0, 1.5);
    for (int k = 0; k < 20000; ++k) {
        h->record(static_cast<std::int64_t>(d(rng)));
    }
    const std::int64_t p50 = h->percentile_ns(0.5);
    const std::int64_t p99 = h->percentile_ns(0.99);
    const std::int64_t p999 = h->percentile_ns(0.999);
    CHECK(h->min_ns() <= p50);
    CHECK(p50 <= p99);
    CHECK(p99 <= p999);
    CHECK(p999 <= h->max_ns());
    // One sample: every percentile is it.
    auto one = std::make_unique<TimeHistogram>();
    one->record(123456789);
    CHECK(one->percentile_ns(0.5) == 123456789);
    CHECK(one->percentile_ns(0.999) == 123456789);
}

TEST_CASE("timing: negative values count as 0 and are counted", "[port][timing]") {
    auto h = std::make_unique<TimeHistogram>();
    h->record(-5);
    h->record(10);
    CHECK(h->negatives() == 1U);
    CHECK(h->min_ns() == 0);
    CHECK(h->percentile_ns(0.5) == 0);
    h->clear();
    CHECK(h->count() == 0U);
    CHECK(h->negatives() == 0U);
}

TEST_CASE("timing: record_cycle takes the latency samples and allocates nothing", "[port][timing][alloc]") {
    auto stats = std::make_unique<fsmh_port::RealtimeStats>();
    stats->start("", 1000);
    auto log = std::make_unique<fsmh_port::LatencyLog>();
    log->count = 0U;
    fsmh_alloc::clear();
    {
        fsmh_alloc::ArmedScope armed;
        // Deadline 10 ms, woke 50 us late, cycle 20 us; one latency sample of 5 ms.
        log->samples_ns[0] = 5000000;
        log->count = 1U;
        stats->record_cycle(10000000, 10050000, 10070000, *log);
        stats->record_cycle(20000000, 20030000, 20040000, *log);  // no new sample
    }
    CHECK(fsmh_alloc::counts().total() == 0U);
    CHECK(log->count == 0U);
    CHECK(stats->cycles() == 2U);
    CHECK(stats->wakeup_jitter().min_ns() == 30000);
    CHECK(stats->wakeup_jitter().max_ns() == 50000);
    CHECK(stats->cycle().min_ns() == 10000);
    CHECK(stats->cycle().max_ns() == 20000);
    CHECK(stats->latency().count() == 1U);
    CHECK(stats->latency().max_ns() == 5000000);
}

TEST_CASE("timing: the JSON report is written whole or not at all", "[port][timing]") {
    const std::string dir = fsmh_port_test::temp_path("timing_report");
    ::mkdir(dir.c_str(), 0755);
    const std::string path = dir + "/report.json";
    std::remove(path.c_str());
    std::string err;
    auto stats = std::make_unique<fsmh_port::RealtimeStats>();
    CHECK_FALSE(stats->begin(dir + "/no/such/folder/r.json", err));
    CHECK(err.find("no folder") != std::string::npos);
    CHECK_FALSE(stats->begin(dir, err));  // a folder, not a file
    REQUIRE(stats->begin(path, err));
    stats->start("", 0);
    auto log = std::make_unique<fsmh_port::LatencyLog>();
    log->count = 1U;
    log->samples_ns[0] = 4000000;
    stats->record_cycle(10000000, 10040000, 10060000, *log);
    fsmh_port::RealtimeStats::Totals t;
    t.tool = "fsmh-ecu";
    t.bus = "unix:test";
    t.period_ms = 10;
    t.counters.steps = 1U;
    REQUIRE(stats->write_json(t, err));
    const std::string text = fsmh_port_test::read_text(path);
    for (const char* key : {"\"rate_hz\": 100", "\"cycles\": 1", "\"steps_computed\": 1", "\"wakeup_jitter_us\"",
                            "\"latency_us\"", "\"cycle_us\"", "\"p99_9\"", "\"loadavg_start\"", "\"sched_fifo\""}) {
        CHECK(text.find(key) != std::string::npos);
    }
    CHECK(text.find("\"max\": 40.000") != std::string::npos);  // the wake-up 40 us late
    CHECK(text.find("\"max\": 4000.000") != std::string::npos);  // the latency sample
    CHECK(text.back() == '\n');
    const std::string summary = stats->summary(t);
    CHECK(summary.rfind("fsmh-ecu: timing 100 Hz (10 ms)", 0) == 0);
    CHECK(summary.find('\n') == std::string::npos);

    // The folder disappears before the end: an error, and no file (nor temporary) left.
    const std::string gone_dir = dir + "/gone";
    ::mkdir(gone_dir.c_str(), 0755);
    auto gone = std::make_unique<fsmh_port::RealtimeStats>();
    REQUIRE(gone->begin(gone_dir + "/r.json", err));
    ::rmdir(gone_dir.c_str());
    CHECK_FALSE(gone->write_json(t, err));
    CHECK(err.find("cannot write the statistics file") != std::string::npos);
    struct stat st {};
    CHECK(::stat(gone_dir.c_str(), &st) != 0);
}
