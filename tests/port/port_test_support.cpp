// fsmh tests — helpers for the port tests (see port_test_support.hpp).
#include "port_test_support.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <system_error>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace fsmh_port_test {

namespace {

/// Removes this process's temporary folder at exit (FSMH_KEEP_TMP=1 keeps it).
struct TempDir {
    std::string path;
    TempDir() : path(std::string(FSMH_TEST_TMPDIR) + "/tmp_" + std::to_string(static_cast<long>(::getpid()))) {
        (void)::mkdir(path.c_str(), 0755);
    }
    ~TempDir() {
        if (std::getenv("FSMH_KEEP_TMP") == nullptr) {
            std::error_code ec;
            (void)std::filesystem::remove_all(path, ec);
        }
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
};

}  // namespace

std::string temp_dir() {
    static const TempDir dir;
    return dir.path;
}

std::string temp_path(const std::string& name) { return temp_dir() + "/" + name; }

pid_t spawn(const std::vector<std::string>& argv, const std::string& out_path, const std::string& err_path) {
    if (argv.empty()) {
        return -1;
    }
    std::vector<char*> args;
    for (const std::string& a : argv) {
        args.push_back(const_cast<char*>(a.c_str()));
    }
    args.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    if (posix_spawn_file_actions_init(&fa) != 0) {
        return -1;
    }
    (void)posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    if (!out_path.empty()) {
        (void)posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    }
    if (!err_path.empty()) {
        (void)posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    }
    pid_t pid = -1;
    const int rc = posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), environ);
    (void)posix_spawn_file_actions_destroy(&fa);
    return (rc == 0) ? pid : -1;
}

int wait_exit(pid_t pid, int timeout_ms) {
    if (pid <= 0) {
        return -1;
    }
    const int step_us = 2000;
    for (long waited_us = 0; waited_us <= static_cast<long>(timeout_ms) * 1000L; waited_us += step_us) {
        int status = 0;
        const pid_t r = ::waitpid(pid, &status, WNOHANG);
        if (r == pid) {
            if (WIFEXITED(status)) {
                return WEXITSTATUS(status);
            }
            if (WIFSIGNALED(status)) {
                return 128 + WTERMSIG(status);
            }
            return -1;
        }
        if (r < 0) {
            return -1;
        }
        (void)::usleep(static_cast<useconds_t>(step_us));
    }
    (void)::kill(pid, SIGKILL);
    int status = 0;
    (void)::waitpid(pid, &status, 0);
    return -1;
}

RunResult run(const std::vector<std::string>& argv, int timeout_ms) {
    static int counter = 0;
    ++counter;
    const std::string out = temp_path("run" + std::to_string(counter) + ".out");
    const std::string err = temp_path("run" + std::to_string(counter) + ".err");
    RunResult r{-1, {}, {}};
    const pid_t pid = spawn(argv, out, err);
    if (pid > 0) {
        r.exit_code = wait_exit(pid, timeout_ms);
    }
    r.out = read_text(out);
    r.err = read_text(err);
    (void)std::remove(out.c_str());
    (void)std::remove(err.c_str());
    return r;
}

std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void write_text(const std::string& path, const std::string& text) {
    std::ofstream o(path, std::ios::binary | std::ios::trunc);
    o << text;
}

std::vector<std::string> split_lines(const std::string& text) {
    std::vector<std::string> lines;
    std::string cur;
    for (const char c : text) {
        if (c == '\n') {
            lines.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    if (!cur.empty()) {
        lines.push_back(cur);
    }
    return lines;
}

bool have_program(const std::string& name) {
    const char* path = std::getenv("PATH");
    std::string p = (path != nullptr) ? path : "/usr/bin:/bin";
    std::size_t start = 0U;
    while (start <= p.size()) {
        std::size_t colon = p.find(':', start);
        if (colon == std::string::npos) {
            colon = p.size();
        }
        const std::string cand = p.substr(start, colon - start) + "/" + name;
        if (::access(cand.c_str(), X_OK) == 0) {
            return true;
        }
        start = colon + 1U;
    }
    return false;
}

}  // namespace fsmh_port_test
