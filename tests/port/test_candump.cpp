// fsmh tests — can-utils candump log format (port/include/fsmh_port/candump_log.hpp).
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "counting_alloc.hpp"
#include "fsmh_port/candump_log.hpp"

namespace {

using fsmh_port::CandumpParse;

fsmh_can::Frame make_frame(std::uint32_t id, std::uint8_t dlc, std::uint8_t seed) {
    fsmh_can::Frame f{};
    f.id = id;
    f.dlc = dlc;
    for (std::uint8_t k = 0U; k < dlc; ++k) {
        f.data[k] = static_cast<std::uint8_t>(seed * 37U + k * 11U);
    }
    return f;
}

std::string fmt(std::int64_t t_us, const char* iface, const fsmh_can::Frame& f) {
    char buf[fsmh_port::kCandumpLineMax];
    const int n = fsmh_port::format_candump_line(buf, sizeof(buf), t_us, iface, f);
    REQUIRE(n >= 0);
    REQUIRE(static_cast<std::size_t>(n) == std::strlen(buf));
    return std::string(buf);
}

CandumpParse parse(const char* line) {
    fsmh_port::TimedFrame tf{};
    char iface[16];
    return fsmh_port::parse_candump_line_ex(line, tf, iface, sizeof(iface));
}

std::string tmp_path(const std::string& name) {
    return std::string(FSMH_TEST_TMPDIR) + "/candump_" + std::to_string(static_cast<long>(::getpid())) + "_" + name;
}

bool file_exists(const std::string& p) { return ::access(p.c_str(), F_OK) == 0; }

void write_text(const std::string& path, const std::string& text) {
    std::ofstream o(path, std::ios::binary | std::ios::trunc);
    o << text;
}

}  // namespace

TEST_CASE("candump: exact text of known frames (as candump -L prints them)", "[port][candump]") {
    fsmh_can::Frame f{};
    f.id = 0x123U;
    f.dlc = 4U;
    f.data[0] = 0xDEU;
    f.data[1] = 0xADU;
    f.data[2] = 0xBEU;
    f.data[3] = 0xEFU;
    CHECK(fmt(1700000000123456, "vcan0", f) == "(1700000000.123456) vcan0 123#DEADBEEF");

    fsmh_can::Frame empty{};
    empty.id = 0x7FFU;
    CHECK(fmt(1000000, "can0", empty) == "(0000000001.000000) can0 7FF#");

    fsmh_can::Frame small{};
    small.id = 0x001U;
    small.dlc = 8U;
    for (std::uint8_t k = 0U; k < 8U; ++k) {
        small.data[k] = static_cast<std::uint8_t>(k * 0x11U + 0x0AU);
    }
    CHECK(fmt(7, "vcan0", small) == "(0000000000.000007) vcan0 001#0A1B2C3D4E5F7081");
    // More than 10 digits of seconds: candump's %010 is a minimum width.
    CHECK(fmt(12345678901000001, "x", empty) == "(12345678901.000001) x 7FF#");
}

TEST_CASE("candump: format/parse round trip for every id 0x000..0x7FF and every DLC", "[port][candump]") {
    char buf[fsmh_port::kCandumpLineMax];
    char iface[16];
    std::size_t checked = 0U;
    std::size_t failures = 0U;
    for (std::uint32_t id = 0U; id <= 0x7FFU; ++id) {
        for (std::uint8_t dlc = 0U; dlc <= 8U; ++dlc) {
            const fsmh_can::Frame f = make_frame(id, dlc, static_cast<std::uint8_t>(id ^ dlc));
            const std::int64_t t_us = 1700000000000000 + static_cast<std::int64_t>(id) * 1009 + dlc;
            const int n = fsmh_port::format_candump_line(buf, sizeof(buf), t_us, "vcan0", f);
            fsmh_port::TimedFrame tf{};
            const bool ok = (n > 0) && fsmh_port::parse_candump_line(buf, tf, iface, sizeof(iface));
            if (!ok || (std::memcmp(&tf.frame, &f, sizeof(f)) != 0) || (tf.rx_time_ns != t_us * 1000) ||
                (std::strcmp(iface, "vcan0") != 0)) {
                ++failures;
            }
            ++checked;
        }
    }
    CHECK(checked == 2048U * 9U);
    CHECK(failures == 0U);
}

TEST_CASE("candump: the parser accepts what can-utils writes and accepts", "[port][candump]") {
    fsmh_port::TimedFrame tf{};
    char iface[16];
    // Real `candump -L vcan0` lines (can-utils 2020.11 inside User-Mode Linux).
    REQUIRE(fsmh_port::parse_candump_line("(1797152300.907747) vcan0 319#A08B68\n", tf, iface, sizeof(iface)));
    CHECK(tf.frame.id == 0x319U);
    CHECK(tf.frame.dlc == 3U);
    CHECK(tf.frame.data[0] == 0xA0U);
    CHECK(tf.frame.data[2] == 0x68U);
    CHECK(tf.frame.data[3] == 0U);
    CHECK(tf.rx_time_ns == 1797152300907747000);
    CHECK(std::string(iface) == "vcan0");
    CHECK(parse("(1797152301.310536) vcan0 55B#E5008E1989FA") == CandumpParse::ok);
    // Lowercase hex, '.' separators, CRLF, several blanks, direction mark (-x).
    REQUIRE(fsmh_port::parse_candump_line("(1.000001)  can1\t1ab#de.ad.be.ef\r\n", tf, iface, sizeof(iface)));
    CHECK(tf.frame.id == 0x1ABU);
    CHECK(tf.frame.dlc == 4U);
    CHECK(tf.frame.data[3] == 0xEFU);
    CHECK(std::string(iface) == "can1");
    CHECK(tf.rx_time_ns == 1000001000);
    CHECK(parse("(0000000001.000000) vcan0 123#11 R") == CandumpParse::ok);
    CHECK(parse("(0000000001.000000) vcan0 123#11 T\n") == CandumpParse::ok);
    CHECK(parse("(0000000001.000000) vcan0 000#") == CandumpParse::ok);
    // iface == nullptr: validate only.
    CHECK(fsmh_port::parse_candump_line("(1.000000) vcan0 7FF#00", tf, nullptr, 0U));
}

TEST_CASE("candump: malformed and unsupported lines are rejected with a reason", "[port][candump]") {
    struct Case {
        const char* line;
        CandumpParse want;
    };
    const Case cases[] = {
        {"", CandumpParse::not_a_frame_line},
        {"DROPCOUNT: dropped 3 CAN frames on 'vcan0' socket (total drops 3)", CandumpParse::not_a_frame_line},
        {" (1.000000) vcan0 123#", CandumpParse::not_a_frame_line},
        {"(.000000) vcan0 123#", CandumpParse::bad_timestamp},
        {"(1) vcan0 123#", CandumpParse::bad_timestamp},
        {"(1.00000) vcan0 123#", CandumpParse::bad_timestamp},
        {"(1.0000000) vcan0 123#", CandumpParse::bad_timestamp},
        {"(1.00000a) vcan0 123#", CandumpParse::bad_timestamp},
        {"(1.000000 vcan0 123#", CandumpParse::bad_timestamp},
        {"(1.000000)vcan0 123#", CandumpParse::bad_timestamp},
        {"(-1.000000) vcan0 123#", CandumpParse::bad_timestamp},
        {"(99999999999999999999.000000) vcan0 123#", CandumpParse::timestamp_range},
        {"(9223372036.000000) vcan0 123#", CandumpParse::timestamp_range},
        {"(1.000000)", CandumpParse::missing_interface},
        {"(1.000000) ", CandumpParse::missing_interface},
        {"(1.000000) vcan0", CandumpParse::missing_frame},
        {"(1.000000) vcan0   \n", CandumpParse::missing_frame},
        {"(1.000000) averyveryverylongname 123#", CandumpParse::interface_too_long},
        {"(1.000000) vcan0 123", CandumpParse::bad_identifier},
        {"(1.000000) vcan0 12#11", CandumpParse::bad_identifier},
        {"(1.000000) vcan0 1234#11", CandumpParse::bad_identifier},
        {"(1.000000) vcan0 12G#11", CandumpParse::bad_identifier},
        {"(1.000000) vcan0 800#11", CandumpParse::bad_identifier},
        {"(1.000000) vcan0 #11", CandumpParse::bad_identifier},
        {"(1.000000) vcan0 123#1", CandumpParse::bad_data},
        {"(1.000000) vcan0 123#123", CandumpParse::bad_data},
        {"(1.000000) vcan0 123#GG", CandumpParse::bad_data},
        {"(1.000000) vcan0 123#11.", CandumpParse::bad_data},
        {"(1.000000) vcan0 123#.11", CandumpParse::bad_data},
        {"(1.000000) vcan0 123#11..22", CandumpParse::bad_data},
        {"(1.000000) vcan0 123#112233445566778899", CandumpParse::too_much_data},
        {"(1.000000) vcan0 123#11 junk", CandumpParse::trailing_garbage},
        {"(1.000000) vcan0 123#11 R R", CandumpParse::trailing_garbage},
        {"(1.000000) vcan0 123#11\n\n", CandumpParse::trailing_garbage},
        {"(1797152300.236337) vcan0 0C7F8284#74", CandumpParse::extended_frame},
        {"(1.000000) vcan0 00000123#11", CandumpParse::extended_frame},
        {"(1.000000) vcan0 20000080#0000000000000000", CandumpParse::error_frame},
        {"(1797152301.580826) vcan0 430#R8", CandumpParse::remote_frame},
        {"(1.000000) vcan0 4EF#R", CandumpParse::remote_frame},
        {"(1.000000) vcan0 123##1112233", CandumpParse::fd_frame},
        {"(1.000000) vcan0 123###1122", CandumpParse::fd_frame},
        {"(1.000000) vcan0 123#1122334455667788_9", CandumpParse::raw_dlc},
        {"(1.000000) vcan0 123#11_9", CandumpParse::bad_data},
    };
    for (const Case& c : cases) {
        INFO("line: \"" << c.line << "\"");
        const CandumpParse got = parse(c.line);
        CHECK(static_cast<int>(got) == static_cast<int>(c.want));
        CHECK(std::string(fsmh_port::candump_parse_text(got)).size() > 5U);
    }
    // The bool form reports the reason text.
    fsmh_port::TimedFrame tf{};
    const char* reason = nullptr;
    CHECK_FALSE(fsmh_port::parse_candump_line("(1.000000) vcan0 0C7F8284#74", tf, nullptr, 0U, &reason));
    REQUIRE(reason != nullptr);
    CHECK(std::string(reason) == "extended (29-bit) identifier not supported");
    CHECK(fsmh_port::candump_parse_is_unsupported(CandumpParse::remote_frame));
    CHECK_FALSE(fsmh_port::candump_parse_is_unsupported(CandumpParse::bad_data));
    // An interface name longer than the caller's buffer is an error, not a truncation.
    char small[4];
    CHECK(fsmh_port::parse_candump_line_ex("(1.000000) vcan0 123#", tf, small, sizeof(small)) ==
          CandumpParse::interface_too_long);
    CHECK(fsmh_port::parse_candump_line_ex("(1.000000) can 123#", tf, small, sizeof(small)) == CandumpParse::ok);
    // Largest representable timestamp.
    CHECK(parse("(9223372035.999999) vcan0 123#") == CandumpParse::ok);
}

TEST_CASE("candump: format refuses what it cannot write", "[port][candump]") {
    const fsmh_can::Frame ok = make_frame(0x100U, 8U, 1U);
    char buf[fsmh_port::kCandumpLineMax];
    CHECK(fsmh_port::format_candump_line(buf, sizeof(buf), -1, "vcan0", ok) == -1);
    CHECK(fsmh_port::format_candump_line(buf, sizeof(buf), 0, "", ok) == -1);
    CHECK(fsmh_port::format_candump_line(buf, sizeof(buf), 0, nullptr, ok) == -1);
    CHECK(fsmh_port::format_candump_line(buf, sizeof(buf), 0, "vc an0", ok) == -1);
    CHECK(fsmh_port::format_candump_line(buf, sizeof(buf), 0, "a23456789012345X", ok) == -1);
    CHECK(fsmh_port::format_candump_line(buf, sizeof(buf), 0, "a23456789012345", ok) > 0);
    fsmh_can::Frame bad = ok;
    bad.id = 0x800U;
    CHECK(fsmh_port::format_candump_line(buf, sizeof(buf), 0, "vcan0", bad) == -1);
    bad = ok;
    bad.dlc = 9U;
    CHECK(fsmh_port::format_candump_line(buf, sizeof(buf), 0, "vcan0", bad) == -1);
    // Buffer exactly one short, then exactly right.
    const int n = fsmh_port::format_candump_line(buf, sizeof(buf), 0, "vcan0", ok);
    REQUIRE(n > 0);
    char exact[64];
    CHECK(fsmh_port::format_candump_line(exact, static_cast<std::size_t>(n), 0, "vcan0", ok) == -1);
    CHECK(exact[0] == '\0');
    CHECK(fsmh_port::format_candump_line(exact, static_cast<std::size_t>(n) + 1U, 0, "vcan0", ok) == n);
    // The longest line fits in kCandumpLineMax.
    fsmh_can::Frame longest = make_frame(0x7FFU, 8U, 3U);
    CHECK(fsmh_port::format_candump_line(buf, sizeof(buf), INT64_MAX, "a23456789012345", longest) > 0);
}

TEST_CASE("candump: parse and format allocate nothing", "[port][candump][alloc]") {
    char buf[fsmh_port::kCandumpLineMax];
    char iface[16];
    int good = 0;
    fsmh_alloc::clear();
    {
        fsmh_alloc::ArmedScope armed;
        for (std::uint32_t id = 0U; id < 0x800U; id += 7U) {
            const fsmh_can::Frame f = make_frame(id, static_cast<std::uint8_t>(id % 9U), 5U);
            fsmh_port::TimedFrame tf{};
            if ((fsmh_port::format_candump_line(buf, sizeof(buf), 123456789, "can0", f) > 0) &&
                fsmh_port::parse_candump_line(buf, tf, iface, sizeof(iface))) {
                ++good;
            }
        }
    }
    CHECK(fsmh_alloc::counts().total() == 0U);
    CHECK(good == 293);
}

TEST_CASE("candump: CandumpWriter writes atomically and reads back", "[port][candump][file]") {
    const std::string path = tmp_path("writer.log");
    (void)std::remove(path.c_str());
    std::vector<fsmh_can::Frame> frames;
    for (std::uint32_t k = 0U; k < 100U; ++k) {
        frames.push_back(make_frame((k * 97U) & 0x7FFU, static_cast<std::uint8_t>(k % 9U), static_cast<std::uint8_t>(k)));
    }
    {
        fsmh_port::CandumpWriter w;
        std::string err;
        REQUIRE(w.open(path, err));
        CHECK(w.temp_path() == path + ".tmp." + std::to_string(static_cast<long>(::getpid())));
        for (std::size_t k = 0U; k < frames.size(); ++k) {
            REQUIRE(w.write(1700000000000000 + static_cast<std::int64_t>(k) * 1000, "vcan0", frames[k]));
        }
        CHECK(file_exists(w.temp_path()));
        CHECK_FALSE(file_exists(path));  // no half file under the final name
        const std::string tmp = w.temp_path();
        REQUIRE(w.close(err));
        CHECK(err.empty());
        CHECK_FALSE(file_exists(tmp));
        CHECK(w.lines() == 100U);
    }
    REQUIRE(file_exists(path));
    std::vector<fsmh_port::TimedFrame> back;
    std::string err;
    REQUIRE(fsmh_port::read_candump_file(path, back, err));
    REQUIRE(back.size() == frames.size());
    for (std::size_t k = 0U; k < frames.size(); ++k) {
        CHECK(std::memcmp(&back[k].frame, &frames[k], sizeof(fsmh_can::Frame)) == 0);
        CHECK(back[k].rx_time_ns == (1700000000000000 + static_cast<std::int64_t>(k) * 1000) * 1000);
    }
    // The first line, byte for byte.
    std::ifstream in(path);
    std::string first;
    std::getline(in, first);
    CHECK(first == "(1700000000.000000) vcan0 000#");
    (void)std::remove(path.c_str());
}

TEST_CASE("candump: no file is left when the writer is not closed or a write fails", "[port][candump][file]") {
    const std::string path = tmp_path("abandoned.log");
    (void)std::remove(path.c_str());
    std::string tmp;
    {
        fsmh_port::CandumpWriter w;
        std::string err;
        REQUIRE(w.open(path, err));
        tmp = w.temp_path();
        REQUIRE(w.write(1, "vcan0", make_frame(1U, 1U, 1U)));
    }  // destroyed without close()
    CHECK_FALSE(file_exists(tmp));
    CHECK_FALSE(file_exists(path));

    fsmh_port::CandumpWriter w;
    std::string err;
    REQUIRE(w.open(path, err));
    tmp = w.temp_path();
    REQUIRE(w.write(1, "vcan0", make_frame(1U, 1U, 1U)));
    CHECK_FALSE(w.write(2, "vcan0", make_frame(0x900U, 1U, 1U)));  // bad id: sticky error
    CHECK_FALSE(w.write(3, "vcan0", make_frame(2U, 1U, 1U)));
    CHECK_FALSE(w.close(err));
    INFO(err);
    CHECK(err.find("line 2") != std::string::npos);
    CHECK_FALSE(file_exists(tmp));
    CHECK_FALSE(file_exists(path));

    // Unwritable folder: open fails with one line.
    fsmh_port::CandumpWriter w2;
    CHECK_FALSE(w2.open("/nonexistent-dir/x.log", err));
    CHECK(err.find("cannot create") != std::string::npos);
}

TEST_CASE("candump: read_candump_file skips comments, reports the bad line", "[port][candump][file]") {
    const std::string path = tmp_path("reader.log");
    write_text(path,
               "# a comment\n"
               "\n"
               "(1700000000.000001) vcan0 100#01\n"
               "DROPCOUNT: dropped 1 CAN frame on 'vcan0' socket (total drops 1)\n"
               "(1700000000.000002) can1 101#0202\r\n"
               "(1700000000.000003) vcan0 12345678#03\n"
               "(1700000000.000004) vcan0 102#R\n"
               "(1700000000.000005) vcan0 103#030303");  // no final newline
    std::vector<fsmh_port::CandumpRecord> recs;
    std::string err;
    CHECK_FALSE(fsmh_port::read_candump_file(path, recs, err));
    CHECK(err == path + ":6: extended (29-bit) identifier not supported");
    CHECK(recs.size() == 2U);

    recs.clear();
    fsmh_port::CandumpReadOptions opt;
    opt.skip_unsupported = true;
    std::size_t skipped = 0U;
    REQUIRE(fsmh_port::read_candump_file(path, recs, err, opt, &skipped));
    CHECK(skipped == 2U);
    REQUIRE(recs.size() == 3U);
    CHECK(recs[0].frame.frame.id == 0x100U);
    CHECK(std::string(recs[1].iface) == "can1");
    CHECK(recs[1].line == 5U);
    CHECK(recs[2].frame.frame.id == 0x103U);
    CHECK(recs[2].frame.frame.dlc == 3U);

    // Malformed lines fail even with skip_unsupported.
    write_text(path, "(1700000000.000001) vcan0 100#01\n(1700000000.00000) vcan0 100#01\n");
    recs.clear();
    CHECK_FALSE(fsmh_port::read_candump_file(path, recs, err, opt));
    CHECK(err == path + ":2: bad timestamp (expected \"(SECONDS.UUUUUU)\" with 6 decimals)");

    // Missing file.
    std::vector<fsmh_port::TimedFrame> frames;
    CHECK_FALSE(fsmh_port::read_candump_file(path + ".missing", frames, err));
    CHECK(err == path + ".missing: cannot open (No such file or directory)");
    (void)std::remove(path.c_str());
}
