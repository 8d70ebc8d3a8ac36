// fsmh — helpers shared by the socket backends of fsmh_port::Bus
// (socketcan_bus.cpp, unix_dgram_bus.cpp): the <sys/socket.h> control-message
// macros behind functions, integer socket options, timespec conversion, the
// receive timestamp of a message, the batched non-blocking receive and the
// wait for readability until a CLOCK_MONOTONIC deadline. Private to port/src.
#pragma once

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <ctime>

#include <poll.h>
#include <sys/socket.h>

#include "fsmh_port/bus.hpp"
#include "fsmh_port/clock.hpp"

namespace fsmh_port::detail {

constexpr std::int64_t kNsPerSec = 1000000000;

// ---- Linux header macros, isolated: CMSG_* expand to C-style casts and
// mixed-sign arithmetic that -Wold-style-cast / -Wsign-conversion reject.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wcast-align"
#pragma GCC diagnostic ignored "-Wcast-qual"
constexpr std::size_t cmsg_space(std::size_t payload) noexcept { return CMSG_SPACE(payload); }
inline cmsghdr* cmsg_first(msghdr* m) noexcept { return CMSG_FIRSTHDR(m); }
inline cmsghdr* cmsg_next(msghdr* m, cmsghdr* c) noexcept { return CMSG_NXTHDR(m, c); }
inline const unsigned char* cmsg_data(const cmsghdr* c) noexcept { return CMSG_DATA(c); }
inline std::size_t cmsg_payload_len(const cmsghdr* c) noexcept {
    const std::size_t hdr = CMSG_LEN(0);
    return (c->cmsg_len > hdr) ? (c->cmsg_len - hdr) : 0U;
}
#pragma GCC diagnostic pop

/// Room for one receive timestamp (timespec, or the 64-bit __kernel_timespec
/// of SO_TIMESTAMPNS_NEW) in a control buffer.
constexpr std::size_t kTimestampCtrlBytes = cmsg_space(2U * sizeof(std::int64_t));

inline int set_int_opt(int fd, int level, int name, int value) noexcept {
    return setsockopt(fd, level, name, &value, sizeof(value));
}

inline int get_int_opt(int fd, int level, int name) noexcept {
    int value = 0;
    socklen_t len = sizeof(value);
    if (getsockopt(fd, level, name, &value, &len) != 0) {
        return -1;
    }
    return value;
}

inline timespec to_timespec(std::int64_t ns) noexcept {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(ns / kNsPerSec);
    ts.tv_nsec = static_cast<long>(ns % kNsPerSec);
    return ts;
}

/// If `c` is an SO_TIMESTAMPNS control message (old or 64-bit form), store its
/// CLOCK_REALTIME time in `stamp_ns` and return true.
inline bool cmsg_timestamp_ns(const cmsghdr* c, std::int64_t& stamp_ns) noexcept {
    if (c->cmsg_level != SOL_SOCKET) {
        return false;
    }
    const std::size_t plen = cmsg_payload_len(c);
    if ((c->cmsg_type == SCM_TIMESTAMPNS) && (plen >= sizeof(timespec))) {
        timespec ts{};
        std::memcpy(&ts, cmsg_data(c), sizeof(ts));
        stamp_ns = static_cast<std::int64_t>(ts.tv_sec) * kNsPerSec + static_cast<std::int64_t>(ts.tv_nsec);
        return true;
    }
#if defined(SO_TIMESTAMPNS_NEW)
    if ((c->cmsg_type == SO_TIMESTAMPNS_NEW) && (plen >= 2U * sizeof(std::int64_t))) {
        std::int64_t v[2] = {0, 0};
        std::memcpy(v, cmsg_data(c), sizeof(v));
        stamp_ns = v[0] * kNsPerSec + v[1];
        return true;
    }
#endif
    return false;
}

/// The error behind a poll() answer without POLLIN (POLLERR/POLLHUP/POLLNVAL):
/// the socket's pending error (reading it clears it), else EBADF or EIO.
inline int poll_error(int fd, short revents) noexcept {
    int soerr = get_int_opt(fd, SOL_SOCKET, SO_ERROR);
    if (soerr <= 0) {
        soerr = ((revents & POLLNVAL) != 0) ? EBADF : EIO;
    }
    return soerr;
}

/// ppoll() `fd` for POLLIN until CLOCK_MONOTONIC reaches deadline_ns (a past
/// deadline polls once without waiting; EINTR restarts with the time left).
/// ok: readable; timeout; error with `err` set.
inline BusStatus poll_readable_until(int fd, std::int64_t deadline_ns, int& err) noexcept {
    for (;;) {
        std::int64_t remaining = deadline_ns - monotonic_ns();
        if (remaining < 0) {
            remaining = 0;
        }
        const timespec ts = to_timespec(remaining);
        pollfd p{};
        p.fd = fd;
        p.events = POLLIN;
        const int r = ::ppoll(&p, 1U, &ts, nullptr);
        if (r > 0) {
            if ((p.revents & POLLIN) != 0) {
                return BusStatus::ok;
            }
            err = poll_error(fd, p.revents);
            return BusStatus::error;
        }
        if (r == 0) {
            return BusStatus::timeout;
        }
        if (errno != EINTR) {
            err = errno;
            return BusStatus::error;
        }
        if (remaining == 0) {
            return BusStatus::timeout;
        }
    }
}

/// One recvmmsg(MSG_DONTWAIT) of up to `n` messages, restarted after EINTR
/// (each call counted in `syscalls`). ok with `received` > 0; would_block when
/// nothing is waiting; error with `err` set.
inline BusStatus receive_batch(int fd, mmsghdr* msgs, std::size_t n, std::size_t& received, int& err,
                               std::uint64_t& syscalls) noexcept {
    received = 0U;
    for (;;) {
        ++syscalls;
        const int r = ::recvmmsg(fd, msgs, static_cast<unsigned int>(n), MSG_DONTWAIT, nullptr);
        if (r > 0) {
            received = static_cast<std::size_t>(r);
            return BusStatus::ok;
        }
        const int e = (r == 0) ? EAGAIN : errno;
        if (e == EINTR) {
            continue;
        }
        if ((e == EAGAIN) || (e == EWOULDBLOCK)) {
            return BusStatus::would_block;
        }
        err = e;
        return BusStatus::error;
    }
}

}  // namespace fsmh_port::detail
