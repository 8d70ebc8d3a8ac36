// fsmh — SocketCAN backend (see socketcan_bus.hpp).
#include "fsmh_port/socketcan_bus.hpp"

#include <cerrno>
#include <cstring>
#include <ctime>
#include <new>
#include <vector>

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <poll.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include "fsmh_port/clock.hpp"
#include "socket_support.hpp"

namespace fsmh_port {

namespace {

constexpr std::uint32_t kSffMask = 0x7FFU;

using detail::cmsg_data;
using detail::cmsg_first;
using detail::cmsg_next;
using detail::cmsg_payload_len;
using detail::cmsg_space;
using detail::get_int_opt;
using detail::set_int_opt;
using detail::to_timespec;

// Control buffer per received message: timestamp + drop counter (u32).
constexpr std::size_t kCtrlBytes = detail::kTimestampCtrlBytes + cmsg_space(sizeof(std::uint32_t));

bool is_valid_tx(const fsmh_can::Frame& f) noexcept { return (f.id <= kSffMask) && (f.dlc <= fsmh_can::kMaxDlc); }

void to_can_frame(const fsmh_can::Frame& f, can_frame& cf) noexcept {
    std::memset(&cf, 0, sizeof(cf));
    cf.can_id = f.id & kSffMask;
    cf.len = f.dlc;
    std::memcpy(cf.data, f.data.data(), f.dlc);
}

std::string errno_text(int err) { return std::string(std::strerror(err)); }

}  // namespace

struct SocketCanBus::Buffers {
    can_frame rx_frames[kRxBatch];
    iovec rx_iov[kRxBatch];
    mmsghdr rx_msgs[kRxBatch];
    alignas(cmsghdr) unsigned char rx_ctrl[kRxBatch][kCtrlBytes];
    can_frame tx_frames[kTxBatch];
    iovec tx_iov[kTxBatch];
    mmsghdr tx_msgs[kTxBatch];
};

SocketCanBus::SocketCanBus() noexcept = default;

SocketCanBus::~SocketCanBus() { close(); }

void SocketCanBus::close() noexcept {
    if (fd_ >= 0) {
        (void)::close(fd_);
        fd_ = -1;
    }
    rx_pos_ = 0U;
    rx_count_ = 0U;
    rx_drained_ = false;
}

BusStatus SocketCanBus::fail(int err) noexcept {
    last_errno_ = (err != 0) ? err : EIO;
    return BusStatus::error;
}

std::unique_ptr<SocketCanBus> SocketCanBus::create(const char* iface, const Filter* filters, std::size_t n,
                                                   std::string& error) {
    std::unique_ptr<SocketCanBus> bus(new (std::nothrow) SocketCanBus());
    if (!bus) {
        error = "SocketCAN: out of memory";
        return nullptr;
    }
    if (!bus->open(iface, filters, n, error)) {
        return nullptr;
    }
    return bus;
}

bool SocketCanBus::open(const char* iface, const Filter* filters, std::size_t n, std::string& error) {
    return open_impl(iface, filters, n, true, error);
}

bool SocketCanBus::open_send_only(const char* iface, std::string& error) {
    return open_impl(iface, nullptr, 0U, false, error);
}

bool SocketCanBus::open_impl(const char* iface, const Filter* filters, std::size_t n, bool receive,
                             std::string& error) {
    close();
    error.clear();
    const std::string name = (iface != nullptr) ? std::string(iface) : std::string();
    const std::string where = "SocketCAN " + (name.empty() ? std::string("(no interface)") : name) + ": ";

    auto give_up = [&](int err, const std::string& what) {
        last_errno_ = err;
        error = where + what;
        if (err != 0) {
            error += " (" + errno_text(err) + ")";
        }
        close();
        return false;
    };

    if (name.empty()) {
        return give_up(EINVAL, "empty interface name");
    }
    if (name.size() >= IFNAMSIZ) {
        return give_up(EINVAL, "interface name longer than " + std::to_string(IFNAMSIZ - 1) + " characters");
    }
    if ((n > 0U) && (filters == nullptr)) {
        return give_up(EINVAL, "filter count given without filters");
    }
    if (n > kMaxFilters) {
        return give_up(EINVAL, "more than " + std::to_string(kMaxFilters) + " filters");
    }

    fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd_ < 0) {
        const int err = errno;
        return give_up(err, (err == EAFNOSUPPORT) ? "socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: this kernel has no "
                                                    "CAN support (run under scripts/with-vcan, see docs/vcan.md)"
                                                  : "socket(PF_CAN, SOCK_RAW, CAN_RAW) failed");
    }

    ifreq ifr{};
    std::memcpy(ifr.ifr_name, name.c_str(), name.size() + 1U);
    if (::ioctl(fd_, SIOCGIFINDEX, &ifr) != 0) {
        const int err = errno;
        return give_up(err, (err == ENODEV) ? "no such interface" : "cannot look up the interface index");
    }
    const int ifindex = ifr.ifr_ifindex;
    if (::ioctl(fd_, SIOCGIFHWADDR, &ifr) != 0) {
        return give_up(errno, "cannot read the interface type");
    }
    if (ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
        return give_up(ENODEV, "not a CAN interface");
    }
    if (::ioctl(fd_, SIOCGIFFLAGS, &ifr) != 0) {
        return give_up(errno, "cannot read the interface flags");
    }
    if ((static_cast<unsigned int>(ifr.ifr_flags) & static_cast<unsigned int>(IFF_UP)) == 0U) {
        return give_up(ENETDOWN, "interface is down (ip link set up " + name + ")");
    }

    // Acceptance filters. EFF and RTR are part of every mask with both bits
    // clear in the id, so the kernel passes only standard data frames.
    std::vector<can_filter> kfilters;
    const std::uint32_t flag_bits = CAN_EFF_FLAG | CAN_RTR_FLAG;
    if (n == 0U) {
        kfilters.push_back(can_filter{0U, flag_bits});
    } else {
        kfilters.reserve(n);
        for (std::size_t k = 0U; k < n; ++k) {
            kfilters.push_back(can_filter{filters[k].id & filters[k].mask & kSffMask,
                                          (filters[k].mask & kSffMask) | flag_bits});
        }
    }
    const socklen_t flen = receive ? static_cast<socklen_t>(kfilters.size() * sizeof(can_filter)) : 0U;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, receive ? kfilters.data() : nullptr, flen) != 0) {
        return give_up(errno, "setsockopt(CAN_RAW_FILTER) failed");
    }
    const can_err_mask_t no_errors = 0U;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &no_errors, sizeof(no_errors)) != 0) {
        return give_up(errno, "setsockopt(CAN_RAW_ERR_FILTER) failed");
    }
    if (set_int_opt(fd_, SOL_CAN_RAW, CAN_RAW_LOOPBACK, 1) != 0) {
        return give_up(errno, "setsockopt(CAN_RAW_LOOPBACK) failed");
    }
    if (set_int_opt(fd_, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, 0) != 0) {
        return give_up(errno, "setsockopt(CAN_RAW_RECV_OWN_MSGS) failed");
    }
    if (set_int_opt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, 1) != 0) {
        return give_up(errno, "setsockopt(SO_TIMESTAMPNS) failed");
    }
    (void)set_int_opt(fd_, SOL_SOCKET, SO_RXQ_OVFL, 1);  // drop counter: nice to have

    // Buffers: beyond net.core.[rw]mem_max only with CAP_NET_ADMIN (the FORCE
    // variants); otherwise the kernel silently caps the plain request.
    if (receive && (set_int_opt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, kWantedBufferBytes) != 0)) {
        (void)set_int_opt(fd_, SOL_SOCKET, SO_RCVBUF, kWantedBufferBytes);
    }
    if (set_int_opt(fd_, SOL_SOCKET, SO_SNDBUFFORCE, kWantedBufferBytes) != 0) {
        (void)set_int_opt(fd_, SOL_SOCKET, SO_SNDBUF, kWantedBufferBytes);
    }
    rcvbuf_bytes_ = get_int_opt(fd_, SOL_SOCKET, SO_RCVBUF);
    sndbuf_bytes_ = get_int_opt(fd_, SOL_SOCKET, SO_SNDBUF);

    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifindex;
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
        const int err = errno;
        return give_up(err, (err == ENODEV) ? "not a CAN interface" : "bind failed");
    }

    if (!buf_) {
        buf_.reset(new (std::nothrow) Buffers());
        if (!buf_) {
            return give_up(ENOMEM, "cannot allocate the receive/send arrays");
        }
    }
    Buffers& b = *buf_;
    for (std::size_t k = 0U; k < kRxBatch; ++k) {
        b.rx_iov[k].iov_base = &b.rx_frames[k];
        b.rx_iov[k].iov_len = sizeof(can_frame);
        msghdr& h = b.rx_msgs[k].msg_hdr;
        std::memset(&h, 0, sizeof(h));
        h.msg_iov = &b.rx_iov[k];
        h.msg_iovlen = 1U;
        h.msg_control = b.rx_ctrl[k];
        h.msg_controllen = kCtrlBytes;
        b.rx_msgs[k].msg_len = 0U;
    }
    for (std::size_t k = 0U; k < kTxBatch; ++k) {
        b.tx_iov[k].iov_base = &b.tx_frames[k];
        b.tx_iov[k].iov_len = sizeof(can_frame);
        msghdr& h = b.tx_msgs[k].msg_hdr;
        std::memset(&h, 0, sizeof(h));
        h.msg_iov = &b.tx_iov[k];
        h.msg_iovlen = 1U;
        b.tx_msgs[k].msg_len = 0U;
    }
    std::memcpy(iface_, name.c_str(), name.size() + 1U);
    rx_pos_ = 0U;
    rx_count_ = 0U;
    last_errno_ = 0;
    return true;
}

BusStatus SocketCanBus::send(const fsmh_can::Frame& frame) {
    if (fd_ < 0) {
        return fail(EBADF);
    }
    if (!is_valid_tx(frame)) {
        return fail(EINVAL);
    }
    can_frame cf;
    to_can_frame(frame, cf);
    for (;;) {
        ++tx_syscalls_;
        const ssize_t w = ::write(fd_, &cf, sizeof(cf));
        if (w == static_cast<ssize_t>(sizeof(cf))) {
            return BusStatus::ok;
        }
        if (w >= 0) {
            return fail(EIO);  // short write: cannot happen on CAN_RAW
        }
        const int err = errno;
        if (err == EINTR) {
            continue;
        }
        if ((err == EAGAIN) || (err == EWOULDBLOCK) || (err == ENOBUFS)) {
            last_errno_ = err;
            return BusStatus::would_block;
        }
        return fail(err);
    }
}

BusStatus SocketCanBus::send_batch(const fsmh_can::Frame* frames, std::size_t count, std::size_t& sent) {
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
    std::int64_t deadline = -1;  // set on the first refusal
    while (sent < count) {
        const std::size_t left = count - sent;
        const std::size_t chunk = (left < kTxBatch) ? left : kTxBatch;
        std::size_t valid = 0U;
        while ((valid < chunk) && is_valid_tx(frames[sent + valid])) {
            to_can_frame(frames[sent + valid], b.tx_frames[valid]);
            ++valid;
        }
        std::size_t done = 0U;
        while (done < valid) {
            ++tx_syscalls_;
            const int r = ::sendmmsg(fd_, &b.tx_msgs[done], static_cast<unsigned int>(valid - done), MSG_DONTWAIT);
            if (r > 0) {
                done += static_cast<std::size_t>(r);
                sent += static_cast<std::size_t>(r);
                continue;
            }
            const int err = (r == 0) ? EAGAIN : errno;
            if (err == EINTR) {
                continue;
            }
            if ((err != EAGAIN) && (err != EWOULDBLOCK) && (err != ENOBUFS)) {
                return fail(err);
            }
            // The interface queue (ENOBUFS) or the socket buffer (EAGAIN) is
            // full: wait a little for it to drain, then retry the same frame.
            ++tx_retries_;
            last_errno_ = err;
            const std::int64_t now = monotonic_ns();
            if (deadline < 0) {
                deadline = now + send_retry_budget_ns_;
            }
            if (now >= deadline) {
                return BusStatus::would_block;
            }
            const std::int64_t remaining = deadline - now;
            if (err == ENOBUFS) {
                // POLLOUT does not report room in the qdisc: sleep briefly
                // (one classical frame lasts ~0.25 ms at 500 kbit/s).
                const std::int64_t nap = (remaining < 100000) ? remaining : 100000;
                (void)sleep_until_ns(now + nap);
            } else {
                const std::int64_t cap = 2000000;
                const timespec ts = to_timespec((remaining < cap) ? remaining : cap);
                pollfd p{};
                p.fd = fd_;
                p.events = POLLOUT;
                (void)::ppoll(&p, 1U, &ts, nullptr);
            }
        }
        if (valid < chunk) {
            return fail(EINVAL);  // frames[sent] has id > 0x7FF or dlc > 8
        }
        if (sent < count) {
            // Local delivery (vcan, and the echo of real interfaces) goes
            // through the kernel's per-CPU receive backlog (netif_rx, at most
            // net.core.netdev_max_backlog = 1000 frames), drained by the
            // receive softirq. When that softirq has been deferred to
            // ksoftirqd, a sender that keeps the CPU overflows the backlog and
            // frames vanish without any error or socket drop counter. Yield
            // between chunks so ksoftirqd can run.
            ++tx_yields_;
            (void)::sched_yield();
        }
    }
    return BusStatus::ok;
}

BusStatus SocketCanBus::refill() noexcept {
    Buffers& b = *buf_;
    rx_pos_ = 0U;
    rx_count_ = 0U;
    for (std::size_t k = 0U; k < kRxBatch; ++k) {
        b.rx_msgs[k].msg_hdr.msg_controllen = kCtrlBytes;
        b.rx_msgs[k].msg_hdr.msg_flags = 0;
    }
    int err = 0;
    const BusStatus s = detail::receive_batch(fd_, b.rx_msgs, kRxBatch, rx_count_, err, rx_syscalls_);
    // A batch shorter than the array emptied the socket queue: the caller's next
    // "anything more?" is answered without asking the kernel again (see try_receive).
    rx_drained_ = (s == BusStatus::ok) && (rx_count_ < kRxBatch);
    return (s == BusStatus::error) ? fail(err) : s;
}

BusStatus SocketCanBus::try_receive(TimedFrame& out) {
    if (fd_ < 0) {
        return fail(EBADF);
    }
    Buffers& b = *buf_;
    // Bounded: at most a few refills even if every frame were rejected.
    for (int round = 0; round < 4; ++round) {
        while (rx_pos_ < rx_count_) {
            const std::size_t k = rx_pos_;
            ++rx_pos_;
            mmsghdr& m = b.rx_msgs[k];
            const can_frame& cf = b.rx_frames[k];

            std::int64_t stamp = 0;
            msghdr* h = &m.msg_hdr;
            for (cmsghdr* c = cmsg_first(h); c != nullptr; c = cmsg_next(h, c)) {
                if (detail::cmsg_timestamp_ns(c, stamp) || (c->cmsg_level != SOL_SOCKET)) {
                    continue;
                }
                if ((c->cmsg_type == SO_RXQ_OVFL) && (cmsg_payload_len(c) >= sizeof(std::uint32_t))) {
                    std::memcpy(&kernel_drops_, cmsg_data(c), sizeof(kernel_drops_));
                }
            }

            const bool classical = (m.msg_len == sizeof(can_frame));
            const bool standard = (cf.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) == 0U;
            if (!classical || !standard || (cf.len > fsmh_can::kMaxDlc)) {
                ++rejected_;
                continue;
            }
            std::memset(&out.frame, 0, sizeof(out.frame));
            out.frame.id = cf.can_id & kSffMask;
            out.frame.dlc = cf.len;
            std::memcpy(out.frame.data.data(), cf.data, cf.len);
            out.rx_time_ns = stamp;
            return BusStatus::ok;
        }
        if (rx_drained_) {
            // The last recvmmsg emptied the queue: say so once without a system call
            // (the next call, or wait_until, asks the kernel). Saves one recvmmsg per
            // drained burst: the lockstep ECU and the simulator each drain once a tick.
            rx_drained_ = false;
            return BusStatus::would_block;
        }
        const BusStatus s = refill();
        if (s != BusStatus::ok) {
            return s;
        }
    }
    return BusStatus::would_block;
}

BusStatus SocketCanBus::wait_until(std::int64_t deadline_ns) {
    if (fd_ < 0) {
        return fail(EBADF);
    }
    if (rx_pos_ < rx_count_) {
        return BusStatus::ok;
    }
    int err = 0;
    const BusStatus s = detail::poll_readable_until(fd_, deadline_ns, err);
    return (s == BusStatus::error) ? fail(err) : s;
}

}  // namespace fsmh_port

namespace fsmh_port {

BusStatus SocketCanBus::wait_for_ns(std::int64_t timeout_ns) {
    if (fd_ < 0) {
        return fail(EBADF);
    }
    if (rx_pos_ < rx_count_) {
        return BusStatus::ok;
    }
    const timespec ts = to_timespec((timeout_ns > 0) ? timeout_ns : 0);
    pollfd p{};
    p.fd = fd_;
    p.events = POLLIN;
    const int r = ::ppoll(&p, 1U, &ts, nullptr);
    if (r > 0) {
        if ((p.revents & POLLIN) != 0) {
            return BusStatus::ok;
        }
        return fail(detail::poll_error(fd_, p.revents));  // POLLERR/POLLHUP/POLLNVAL: the socket error
    }
    if (r == 0) {
        return BusStatus::timeout;
    }
    const int err = errno;
    return (err == EINTR) ? BusStatus::ok : fail(err);
}

}  // namespace fsmh_port
