// fsmh-sim — cases.csv written while its sweep runs (outputs.hpp CasesCsvStream).
//
// The file grows for the whole sweep, so it is written where an interrupted run cannot leave it
// behind: an unnamed file in the output directory (open(2) with O_TMPFILE), given its name only
// when complete (linkat(2) to PATH.tmp.PID, then rename(2) over PATH, as write_file_atomic()).
// A run killed before that leaves nothing: the kernel frees an unnamed file with its last
// descriptor. Where the file system has no unnamed files, a named PATH.tmp.PID is written instead,
// and removed by the destructor of an unfinished stream (a killed run leaves that one behind). Where
// the file cannot be linked (no /proc), finish() writes the file whole from the results.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cases_csv_pieces.hpp"
#include "fsmh_sim/outputs.hpp"

namespace fsmh_sim {

using csv_pieces::CaseBlock;

namespace {

/// The directory part of a path ("." for a bare name).
std::string directory_of(const std::string& path) {
    const std::size_t slash = path.find_last_of('/');
    if (slash == std::string::npos) {
        return ".";
    }
    return (slash == 0U) ? "/" : path.substr(0U, slash);
}

}  // namespace

struct CasesCsvStream::State {
    std::string path;
    std::string tmp;  // PATH.tmp.PID: the name the finished file gets first (or the file, if named)
    SweepRequest request;  // a copy: its case list is shared (case_list.hpp)
    const ScenarioRules* rules = nullptr;
    std::size_t n_blocks = 0U;
    std::size_t n_pieces = 0U;
    std::size_t next_piece = 0U;  // the first piece not written yet
    std::vector<CaseBlock> blocks;
    std::string buffer;
    int fd = -1;
    bool unnamed = false;     // fd is an O_TMPFILE file
    bool write_failed = false;
    int write_errno = 0;
    bool finished = false;

    void write_all(const std::string& text) {
        const char* p = text.data();
        std::size_t left = text.size();
        while (!write_failed && (left > 0U)) {
            const ssize_t n = ::write(fd, p, left);
            if (n < 0) {
                if (errno == EINTR) {
                    continue;
                }
                write_failed = true;
                write_errno = errno;
                return;
            }
            p += n;
            left -= static_cast<std::size_t>(n);
        }
    }

    /// Write pieces from next_piece while every job of theirs is below jobs_done.
    void write_pieces(const SweepResult& result, std::size_t jobs_done) {
        const std::size_t n_cases = request.cases.size();
        while (next_piece < n_pieces) {
            const std::size_t m = next_piece / n_blocks;
            const std::size_t b = next_piece % n_blocks;
            const std::size_t block_end = std::min(n_cases, (b + 1U) * csv_pieces::kBlockCases);
            if (m * n_cases + block_end > jobs_done) {
                return;
            }
            if (m == 0U) {
                csv_pieces::format_case_block(request, *rules, b, blocks[b]);  // once per block
            }
            csv_pieces::format_piece(buffer, request, result, *rules, m, blocks[b]);
            write_all(buffer);
            ++next_piece;
        }
    }
};

CasesCsvStream::CasesCsvStream(std::string path, SweepRequest request) : state_(std::make_unique<State>()) {
    State& st = *state_;
    st.path = std::move(path);
    st.tmp = st.path + ".tmp." + std::to_string(static_cast<long>(::getpid()));
    st.request = std::move(request);
    st.rules = &scenario_rules(st.request.base.scenario);
    st.n_blocks = csv_pieces::block_count(st.request);
    st.n_pieces = st.request.models.size() * st.n_blocks;
    st.blocks.resize(st.n_blocks);
}

CasesCsvStream::~CasesCsvStream() {
    State& st = *state_;
    if (st.fd >= 0) {
        (void)::close(st.fd);
        if (!st.unnamed) {
            (void)std::remove(st.tmp.c_str());  // an unfinished named file
        }
    }
}

bool CasesCsvStream::open(std::string& error) {
    State& st = *state_;
    st.fd = ::open(directory_of(st.path).c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666);
    st.unnamed = (st.fd >= 0);
    if (!st.unnamed) {
        st.fd = ::open(st.tmp.c_str(), O_CREAT | O_TRUNC | O_WRONLY | O_CLOEXEC, 0666);
        if (st.fd < 0) {
            error = "cannot write '" + st.tmp + "'";
            return false;
        }
    }
    st.write_all(csv_pieces::cases_csv_header(st.request, *st.rules));
    return true;
}

void CasesCsvStream::rows_done(const SweepResult& partial, std::size_t jobs_done) {
    if ((state_->fd >= 0) && !state_->finished) {
        state_->write_pieces(partial, jobs_done);
    }
}

bool CasesCsvStream::finish(const SweepResult& result, std::string& error) {
    State& st = *state_;
    if ((st.fd < 0) || st.finished) {
        error = "cases.csv for '" + st.path + "' is not open";
        return false;
    }
    st.finished = true;
    st.write_pieces(result, std::numeric_limits<std::size_t>::max());
    if (st.write_failed) {
        error = "write to '" + st.tmp + "' failed: " + std::strerror(st.write_errno);
        return false;  // the destructor closes (and removes a named file)
    }
    if (st.unnamed) {
        // Name the complete file: /proc/self/fd/N links the descriptor's file without privileges.
        (void)std::remove(st.tmp.c_str());  // a stale one of an earlier run with this pid
        const std::string self = "/proc/self/fd/" + std::to_string(st.fd);
        if (::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, st.tmp.c_str(), AT_SYMLINK_FOLLOW) != 0) {
            // No /proc (a chroot, a sandbox): the results are all here, so write the file whole.
            (void)::close(st.fd);
            st.fd = -1;
            return write_cases_csv_atomic(st.path, st.request, result, st.request.threads, error);
        }
    }
    const int closed = ::close(st.fd);
    st.fd = -1;
    if (closed != 0) {
        error = "write to '" + st.tmp + "' failed: " + std::strerror(errno);
        (void)std::remove(st.tmp.c_str());
        return false;
    }
    if (std::rename(st.tmp.c_str(), st.path.c_str()) != 0) {
        error = "cannot rename '" + st.tmp + "' to '" + st.path + "'";
        (void)std::remove(st.tmp.c_str());
        return false;
    }
    return true;
}

}  // namespace fsmh_sim
