// fsmh tests — fsmh-replay command-line errors: one clear line on stderr and
// a non-zero exit (docs/design.md "Errors"). Needs no CAN bus; the replay itself is
// tested on vcan0 in test_canutils_vcan.cpp.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "port_test_support.hpp"

namespace {

using fsmh_port_test::RunResult;

RunResult replay(const std::vector<std::string>& args) {
    std::vector<std::string> argv{FSMH_REPLAY_EXE};
    argv.insert(argv.end(), args.begin(), args.end());
    return fsmh_port_test::run(argv, 20000);
}

void check_one_line_error(const RunResult& r, int code, const std::string& fragment) {
    INFO("stderr: " << r.err);
    CHECK(r.exit_code == code);
    CHECK(r.out.empty());
    REQUIRE(!r.err.empty());
    CHECK(r.err.rfind("fsmh-replay: ", 0) == 0U);
    CHECK(r.err.find('\n') == r.err.size() - 1U);  // exactly one line
    CHECK(r.err.find(fragment) != std::string::npos);
}

}  // namespace

TEST_CASE("fsmh-replay: usage errors exit 2 with one line", "[port][replay][cli]") {
    const std::string log = fsmh_port_test::temp_path("cli_good.log");
    fsmh_port_test::write_text(log, "(1700000000.000000) vcan0 123#11\n");
    check_one_line_error(replay({}), 2, "no LOG file given");
    check_one_line_error(replay({"--bus", "vcan0"}), 2, "no LOG file given");
    check_one_line_error(replay({log}), 2, "no bus given");
    check_one_line_error(replay({"--bus"}), 2, "--bus needs a value");
    check_one_line_error(replay({"--bus", "vcan0", log, log}), 2, "more than one LOG");
    check_one_line_error(replay({"--bus", "vcan0", "--ids", "800", log}), 2, "--ids: '800'");
    check_one_line_error(replay({"--bus", "vcan0", "--ids", "1A0-100", log}), 2, "--ids: '1A0-100'");
    check_one_line_error(replay({"--bus", "vcan0", "--ids", "100,,200", log}), 2, "--ids: ''");
    check_one_line_error(replay({"--bus", "vcan0", "--ids", "", log}), 2, "--ids: empty");
    check_one_line_error(replay({"--bus", "vcan0", "--gap-us", "1ms", log}), 2, "--gap-us: '1ms'");
    check_one_line_error(replay({"--bus", "vcan0", "--gap-us", "-5", log}), 2, "--gap-us: '-5'");
    check_one_line_error(replay({"--bus", "vcan0", "--gap-us", "5", "--realtime", log}), 2, "exclude each other");
    check_one_line_error(replay({"--bus", "vcan0", "--iface-map", "can0", log}), 2, "not FROM=TO");
    check_one_line_error(replay({"--bus", "vcan0", "--iface-map", "=vcan0", log}), 2, "not FROM=TO");
    check_one_line_error(replay({"--iface-map", "a=b", "--iface-map", "a=c", log}), 2, "mapped twice");
    check_one_line_error(replay({"--bus", "vcan0", "--frobnicate", log}), 2, "unknown option '--frobnicate'");
    check_one_line_error(replay({"--bus", "a", "--bus", "b", log}), 2, "--bus given twice");
}

TEST_CASE("fsmh-replay: unreadable or malformed log exits 1 before touching a bus", "[port][replay][cli]") {
    const std::string missing = fsmh_port_test::temp_path("cli_missing.log");
    check_one_line_error(replay({"--bus", "vcan0", missing}), 1, missing + ": cannot open (No such file or directory)");
    const std::string bad = fsmh_port_test::temp_path("cli_bad.log");
    fsmh_port_test::write_text(bad, "(1700000000.000000) vcan0 123#11\n(1700000000.000001) vcan0 123#1\n");
    check_one_line_error(replay({"--bus", "vcan0", bad}), 1, bad + ":2: bad data");
    const std::string ext = fsmh_port_test::temp_path("cli_ext.log");
    fsmh_port_test::write_text(ext, "(1700000000.000000) vcan0 12345678#11\n");
    check_one_line_error(replay({"--bus", "vcan0", ext}), 1, ext + ":1: extended (29-bit) identifier not supported");
}

TEST_CASE("fsmh-replay: a missing bus exits 1 with one line", "[port][replay][cli]") {
    const std::string log = fsmh_port_test::temp_path("cli_bus.log");
    fsmh_port_test::write_text(log, "(1700000000.000000) vcan0 123#11\n");
    // Without CAN in the kernel this is "socket(PF_CAN...) failed", with CAN
    // "no such interface": either way one line naming the bus.
    check_one_line_error(replay({"--bus", "nosuchcan7", log}), 1, "SocketCAN nosuchcan7: ");
    check_one_line_error(replay({"--bus", "this-name-is-far-too-long", log}), 1, "interface name longer than 15");
    check_one_line_error(replay({"--iface-map", "vcan0=nosuchcan3", log}), 1, "SocketCAN nosuchcan3: ");
}

TEST_CASE("fsmh-replay: --help prints the usage and exits 0", "[port][replay][cli]") {
    const RunResult r = replay({"--help"});
    CHECK(r.exit_code == 0);
    CHECK(r.out.find("usage: fsmh-replay --bus IFACE LOG") != std::string::npos);
    CHECK(r.err.empty());
}
