// fsmh — AF_UNIX datagram backend (see unix_dgram_bus.hpp).
#include "fsmh_port/unix_dgram_bus.hpp"

#include <cerrno>
#include <cstring>
#include <new>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "socket_support.hpp"

namespace fsmh_port {

namespace {

constexpr std::uint32_t kSffMask = 0x7FFU;
constexpr std::size_t kFrameBytes = sizeof(fsmh_can::Frame);
constexpr std::size_t kDatagramBytes = UnixDgramBus::kFramesPerDatagram * kFrameBytes;

bool is_valid(const fsmh_can::Frame& f) noexcept { return (f.id <= kSffMask) && (f.dlc <= fsmh_can::kMaxDlc); }

/// The frame as it goes on the wire: bytes past the DLC and the reserved bytes zero.
void normalise(const fsmh_can::Frame& in, fsmh_can::Frame& out) noexcept {
    out = fsmh_can::Frame{};
    out.id = in.id;
    out.dlc = in.dlc;
    std::memcpy(out.data.data(), in.data.data(), in.dlc);
}

bool valid_name(const char* name) noexcept {
    if (name == nullptr) {
        return false;
    }
    const std::size_t n = std::strlen(name);
    if ((n == 0U) || (n > UnixDgramBus::kNameMax)) {
        return false;
    }
    for (std::size_t k = 0U; k < n; ++k) {
        const char c = name[k];
        const bool ok = ((c >= 'A') && (c <= 'Z')) || ((c >= 'a') && (c <= 'z')) || ((c >= '0') && (c <= '9')) ||
                        (c == '.') || (c == '_') || (c == '-');
        if (!ok) {
            return false;
        }
    }
    return true;
}

/// Abstract-namespace address "\0fsmh-bus/<name>/<end>"; returns its length.
socklen_t abstract_address(const char* name, UnixDgramBus::End end, sockaddr_un& addr) noexcept {
    addr = sockaddr_un{};
    addr.sun_family = AF_UNIX;
    const char* suffix = (end == UnixDgramBus::End::ecu) ? "/ecu" : "/sim";
    const char* prefix = "fsmh-bus/";
    std::size_t at = 1U;  // sun_path[0] = '\0': abstract
    for (const char* part : {prefix, name, suffix}) {
        const std::size_t n = std::strlen(part);
        std::memcpy(&addr.sun_path[at], part, n);
        at += n;
    }
    return static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + at);
}

}  // namespace

struct UnixDgramBus::Buffers {
    fsmh_can::Frame rx_frames[kRxDatagrams][kFramesPerDatagram];
    iovec rx_iov[kRxDatagrams];
    mmsghdr rx_msgs[kRxDatagrams];
    std::int64_t rx_stamp[kRxDatagrams];
    alignas(cmsghdr) unsigned char rx_ctrl[kRxDatagrams][detail::kTimestampCtrlBytes];
    fsmh_can::Frame tx_frames[kFramesPerDatagram];
    sockaddr_un peer;
    socklen_t peer_len;  ///< 0: connected (socketpair), send() without an address
};

UnixDgramBus::UnixDgramBus() noexcept = default;

UnixDgramBus::~UnixDgramBus() { close(); }

void UnixDgramBus::close() noexcept {
    if (fd_ >= 0) {
        (void)::close(fd_);
        fd_ = -1;
    }
    rx_msg_ = 0U;
    rx_frame_ = 0U;
    rx_msgs_ = 0U;
}

BusStatus UnixDgramBus::fail(int err) noexcept {
    last_errno_ = (err != 0) ? err : EIO;
    return BusStatus::error;
}

bool UnixDgramBus::prepare_buffers(std::string& error, const std::string& where) {
    if (!buf_) {
        buf_.reset(new (std::nothrow) Buffers());
        if (!buf_) {
            last_errno_ = ENOMEM;
            error = where + "cannot allocate the receive/send arrays";
            close();
            return false;
        }
    }
    Buffers& b = *buf_;
    for (std::size_t k = 0U; k < kRxDatagrams; ++k) {
        b.rx_iov[k].iov_base = &b.rx_frames[k][0];
        b.rx_iov[k].iov_len = kDatagramBytes;
        msghdr& h = b.rx_msgs[k].msg_hdr;
        std::memset(&h, 0, sizeof(h));
        h.msg_iov = &b.rx_iov[k];
        h.msg_iovlen = 1U;
        h.msg_control = b.rx_ctrl[k];
        h.msg_controllen = detail::kTimestampCtrlBytes;
        b.rx_msgs[k].msg_len = 0U;
        b.rx_stamp[k] = 0;
    }
    // Timestamps are needed for the latency figures; a kernel without them
    // still carries frames (rx_time_ns 0 = unknown).
    (void)detail::set_int_opt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, 1);
    rx_msg_ = 0U;
    rx_frame_ = 0U;
    rx_msgs_ = 0U;
    last_errno_ = 0;
    return true;
}

bool UnixDgramBus::open(const char* name, End end, std::string& error) {
    close();
    error.clear();
    const std::string label = (name != nullptr) ? std::string(name) : std::string();
    const std::string where = "unix:" + label + ": ";
    if (!valid_name(name)) {
        last_errno_ = EINVAL;
        error = where + "the name must be 1.." + std::to_string(kNameMax) + " characters of A-Z a-z 0-9 . _ -";
        return false;
    }
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0) {
        last_errno_ = errno;
        error = where + "socket(AF_UNIX, SOCK_DGRAM) failed (" + std::strerror(last_errno_) + ")";
        return false;
    }
    sockaddr_un own{};
    const socklen_t own_len = abstract_address(name, end, own);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&own), own_len) != 0) {
        last_errno_ = errno;
        error = where + "the " + std::string(end == End::ecu ? "ecu" : "sim") + " end cannot be bound" +
                std::string(last_errno_ == EADDRINUSE ? ": it is already in use" : "") + " (" +
                std::strerror(last_errno_) + ")";
        close();
        return false;
    }
    if (!prepare_buffers(error, where)) {
        return false;
    }
    buf_->peer_len = abstract_address(name, (end == End::ecu) ? End::sim : End::ecu, buf_->peer);
    return true;
}

bool UnixDgramBus::open_pair(UnixDgramBus& a, UnixDgramBus& b, std::string& error) {
    a.close();
    b.close();
    error.clear();
    int fds[2] = {-1, -1};
    if (::socketpair(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0, fds) != 0) {
        a.last_errno_ = errno;
        b.last_errno_ = a.last_errno_;
        error = std::string("unix pair: socketpair(AF_UNIX, SOCK_DGRAM) failed (") + std::strerror(a.last_errno_) + ")";
        return false;
    }
    a.fd_ = fds[0];
    b.fd_ = fds[1];
    if (!a.prepare_buffers(error, "unix pair: ") || !b.prepare_buffers(error, "unix pair: ")) {
        a.close();
        b.close();
        return false;
    }
    a.buf_->peer_len = 0U;
    b.buf_->peer_len = 0U;
    return true;
}

BusStatus UnixDgramBus::send_datagram(std::size_t frames) noexcept {
    Buffers& b = *buf_;
    const std::size_t bytes = frames * kFrameBytes;
    for (;;) {
        ++tx_syscalls_;
        const ssize_t w = (b.peer_len != 0U)
                              ? ::sendto(fd_, b.tx_frames, bytes, MSG_DONTWAIT | MSG_NOSIGNAL,
                                         reinterpret_cast<const sockaddr*>(&b.peer), b.peer_len)
                              : ::send(fd_, b.tx_frames, bytes, MSG_DONTWAIT | MSG_NOSIGNAL);
        if (w == static_cast<ssize_t>(bytes)) {
            return BusStatus::ok;
        }
        if (w >= 0) {
            return fail(EIO);  // a datagram is sent whole or not at all
        }
        const int err = errno;
        if (err == EINTR) {
            continue;
        }
        // The other end is absent, or its queue is full: the frames are lost,
        // as on a CAN bus (see the file comment), and the sender goes on.
        if ((err == ECONNREFUSED) || (err == ENOENT) || (err == ENOTCONN) || (err == EPIPE) ||
            (err == ECONNRESET)) {
            no_peer_drops_ += frames;
            last_errno_ = err;
            return BusStatus::ok;
        }
        if ((err == EAGAIN) || (err == EWOULDBLOCK) || (err == ENOBUFS)) {
            peer_full_drops_ += frames;
            last_errno_ = err;
            return BusStatus::ok;
        }
        return fail(err);
    }
}

BusStatus UnixDgramBus::send(const fsmh_can::Frame& frame) {
    std::size_t sent = 0U;
    return send_batch(&frame, 1U, sent);
}

BusStatus UnixDgramBus::send_batch(const fsmh_can::Frame* frames, std::size_t count, std::size_t& sent) {
    sent = 0U;
    if (fd_ < 0) {
        return fail(EBADF);
    }
    if (count == 0U) {
        return BusStatus::ok;
    }
    if (frames == nullptr) {
        return fail(EINVAL);
    }
    Buffers& b = *buf_;
    while (sent < count) {
        const std::size_t left = count - sent;
        const std::size_t chunk = (left < kFramesPerDatagram) ? left : kFramesPerDatagram;
        std::size_t valid = 0U;
        while ((valid < chunk) && is_valid(frames[sent + valid])) {
            normalise(frames[sent + valid], b.tx_frames[valid]);
            ++valid;
        }
        if (valid > 0U) {
            const BusStatus s = send_datagram(valid);
            if (s != BusStatus::ok) {
                return s;
            }
            sent += valid;
        }
        if (valid < chunk) {
            return fail(EINVAL);  // frames[sent] has id > 0x7FF or dlc > 8
        }
    }
    return BusStatus::ok;
}

BusStatus UnixDgramBus::refill() noexcept {
    Buffers& b = *buf_;
    rx_msg_ = 0U;
    rx_frame_ = 0U;
    rx_msgs_ = 0U;
    for (std::size_t k = 0U; k < kRxDatagrams; ++k) {
        b.rx_msgs[k].msg_hdr.msg_controllen = detail::kTimestampCtrlBytes;
        b.rx_msgs[k].msg_hdr.msg_flags = 0;
    }
    int err = 0;
    const BusStatus s = detail::receive_batch(fd_, b.rx_msgs, kRxDatagrams, rx_msgs_, err, rx_syscalls_);
    if (s != BusStatus::ok) {
        return (s == BusStatus::error) ? fail(err) : s;
    }
    for (std::size_t k = 0U; k < rx_msgs_; ++k) {
        std::int64_t stamp = 0;
        msghdr* h = &b.rx_msgs[k].msg_hdr;
        for (cmsghdr* c = detail::cmsg_first(h); c != nullptr; c = detail::cmsg_next(h, c)) {
            (void)detail::cmsg_timestamp_ns(c, stamp);
        }
        b.rx_stamp[k] = stamp;
    }
    return BusStatus::ok;
}

BusStatus UnixDgramBus::try_receive(TimedFrame& out) {
    if (fd_ < 0) {
        return fail(EBADF);
    }
    Buffers& b = *buf_;
    // Bounded: at most a few refills even if every datagram were malformed.
    for (int round = 0; round < 4; ++round) {
        while (rx_msg_ < rx_msgs_) {
            const mmsghdr& m = b.rx_msgs[rx_msg_];
            const std::size_t frames = m.msg_len / kFrameBytes;
            const bool whole = ((m.msg_hdr.msg_flags & MSG_TRUNC) == 0) && ((m.msg_len % kFrameBytes) == 0U) &&
                               (frames > 0U);
            if (!whole) {
                ++rejected_;  // one count for the datagram: its frames cannot be trusted
                ++rx_msg_;
                rx_frame_ = 0U;
                continue;
            }
            const std::size_t msg = rx_msg_;
            const fsmh_can::Frame& f = b.rx_frames[msg][rx_frame_];
            ++rx_frame_;
            if (rx_frame_ >= frames) {  // advance now, so that wait_until sees exactly what is left
                ++rx_msg_;
                rx_frame_ = 0U;
            }
            if (!is_valid(f)) {
                ++rejected_;
                continue;
            }
            normalise(f, out.frame);
            out.rx_time_ns = b.rx_stamp[msg];
            return BusStatus::ok;
        }
        const BusStatus s = refill();
        if (s != BusStatus::ok) {
            return s;
        }
    }
    return BusStatus::would_block;
}

BusStatus UnixDgramBus::wait_until(std::int64_t deadline_ns) {
    if (fd_ < 0) {
        return fail(EBADF);
    }
    if (rx_msg_ < rx_msgs_) {
        return BusStatus::ok;
    }
    int err = 0;
    const BusStatus s = detail::poll_readable_until(fd_, deadline_ns, err);
    return (s == BusStatus::error) ? fail(err) : s;
}

}  // namespace fsmh_port
