// fsmh tests — helpers for the port tests: child processes (fsmh-replay,
// can-utils), temporary files.
#pragma once

#include <string>
#include <vector>

#include <sys/types.h>

namespace fsmh_port_test {

struct RunResult {
    int exit_code;    ///< exit status, 128+signal if killed by a signal, -1 on timeout/spawn failure
    std::string out;  ///< standard output
    std::string err;  ///< standard error
};

/// Folder for this process's temporary files (created on first use).
std::string temp_dir();
std::string temp_path(const std::string& name);

/// Start argv[0] (searched in PATH) with stdout/stderr redirected to the given
/// files ("" = inherit). Returns the child's pid, or -1.
pid_t spawn(const std::vector<std::string>& argv, const std::string& out_path, const std::string& err_path);

/// Wait for a child we started. Returns like RunResult::exit_code; on timeout
/// the child (this pid only) is killed with SIGKILL and reaped, and -1 returned.
int wait_exit(pid_t pid, int timeout_ms);

/// spawn + wait_exit, capturing both streams.
RunResult run(const std::vector<std::string>& argv, int timeout_ms);

std::string read_text(const std::string& path);
void write_text(const std::string& path, const std::string& text);
/// Lines of a text, without their "\n".
std::vector<std::string> split_lines(const std::string& text);
/// Is `name` an executable in PATH?
bool have_program(const std::string& name);

}  // namespace fsmh_port_test
