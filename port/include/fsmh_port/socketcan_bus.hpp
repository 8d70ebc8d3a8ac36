// fsmh — Linux SocketCAN backend of fsmh_port::Bus (CAN_RAW, classical
// frames with 11-bit identifiers only).
//
//   fsmh_port::SocketCanBus bus;
//   const fsmh_port::SocketCanBus::Filter f[] = {{0x100U, 0x700U}};  // 0x100..0x1FF
//   std::string err;
//   if (!bus.open("vcan0", f, 1U, err)) { std::fprintf(stderr, "%s\n", err.c_str()); return 1; }
//
// The socket: PF_CAN/SOCK_RAW/CAN_RAW bound to one interface, O_NONBLOCK,
// CAN_RAW_FILTER from the given filters (none: receive every standard frame),
// kernel receive timestamps (SO_TIMESTAMPNS, CLOCK_REALTIME) in
// TimedFrame::rx_time_ns, drop counter (SO_RXQ_OVFL), receive/send buffers
// raised towards 4 MiB (SO_RCVBUFFORCE when privileged, else SO_RCVBUF up to
// net.core.rmem_max; failure tolerated, see rcvbuf_bytes()), own frames not
// received (CAN_RAW_RECV_OWN_MSGS 0) but looped back to the other sockets on
// the host (CAN_RAW_LOOPBACK 1), so candump and other processes see them.
//
// Only classical data frames with an 11-bit identifier reach the caller:
// extended-id, RTR and error frames are filtered out by the kernel filter
// and, as a second line, in try_receive (counted in rejected_count()).
//
// System calls: open() allocates (once). After that no call allocates.
//  - send():        one write().
//  - send_batch():  sendmmsg() over a fixed internal array of kTxBatch frames,
//                   looped for larger counts. When the kernel says ENOBUFS /
//                   EAGAIN (queue or socket buffer full) it waits (poll for
//                   POLLOUT / short sleep) and retries, for at most
//                   send_retry_budget_ns() per call; only then does it return
//                   would_block, with `sent` telling exactly how many frames were
//                   queued. A burst is never dropped silently: between
//                   chunks it also calls sched_yield(), because frames to local
//                   receivers (vcan, and the echo of real interfaces) pass the
//                   kernel's receive backlog (net.core.netdev_max_backlog, 1000),
//                   which drops them without any error when its softirq has been
//                   deferred to ksoftirqd and the sender keeps the CPU (seen
//                   inside User-Mode Linux on a loaded host: ~1000 of a 2000-frame
//                   burst lost without the yield, none with it).
//  - try_receive(): pops from an internal ring of kRxBatch frames refilled by
//                   one recvmmsg() when empty, so a burst costs one system call
//                   per kRxBatch frames (inside User-Mode Linux each system
//                   call, clock_gettime included, costs ~65-190 us measured);
//                   a batch shorter than kRxBatch emptied the queue, so the
//                   call that finds the ring empty after it answers would_block
//                   without a system call (once; the next call asks the kernel).
//  - wait_until():  returns ok at once if the ring holds a frame, else one
//                   clock_gettime + one ppoll() with the time left to the
//                   CLOCK_MONOTONIC deadline (restarted after EINTR);
//                   wait_for_ns() skips the clock read. ok means "try_receive() is likely to
//                   yield a frame"; callers loop on try_receive until would_block.
//
// Not thread-safe: one thread per SocketCanBus object (two objects on the same
// interface in two threads are fine).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "fsmh_can/frame.hpp"
#include "fsmh_port/bus.hpp"

namespace fsmh_port {

class SocketCanBus final : public Bus {
public:
    /// Acceptance filter: a frame is received when (frame.id & mask) == (id & mask).
    /// Both are 11-bit values (bits above 0x7FF are ignored). {0, 0} accepts all.
    struct Filter {
        std::uint32_t id;
        std::uint32_t mask;
    };

    static constexpr std::size_t kRxBatch = 256U;  ///< frames per recvmmsg()
    static constexpr std::size_t kTxBatch = 128U;  ///< frames per sendmmsg() (16 slots x 5 perception frames + syncs fit in one)
    static constexpr std::size_t kMaxFilters = 512U;  ///< CAN_RAW_FILTER_MAX
    static constexpr int kWantedBufferBytes = 4 * 1024 * 1024;
    static constexpr std::int64_t kDefaultSendRetryBudgetNs = 50000000;  ///< 50 ms

    SocketCanBus() noexcept;
    ~SocketCanBus() override;
    SocketCanBus(const SocketCanBus&) = delete;
    SocketCanBus& operator=(const SocketCanBus&) = delete;
    SocketCanBus(SocketCanBus&&) = delete;
    SocketCanBus& operator=(SocketCanBus&&) = delete;

    /// Open and bind to `iface` ("vcan0", "can0"). `filters` may be nullptr when
    /// n == 0 (receive every standard frame). On failure returns false, sets
    /// `error` to one line ("SocketCAN vcan9: no such interface (No such device)")
    /// and last_error() to errno; the object stays closed. Re-opening an open
    /// bus closes it first.
    bool open(const char* iface, const Filter* filters, std::size_t n, std::string& error);
    bool open(const char* iface, std::string& error) { return open(iface, nullptr, 0U, error); }
    /// Open for sending only: no receive filter at all, so the socket queues
    /// nothing (for replayers and pure transmitters; try_receive -> would_block).
    bool open_send_only(const char* iface, std::string& error);

    /// Factory form of open(): nullptr (and `error` set) on failure.
    static std::unique_ptr<SocketCanBus> create(const char* iface, const Filter* filters, std::size_t n,
                                                std::string& error);

    /// Close the socket (also done by the destructor). Idempotent.
    void close() noexcept;
    bool is_open() const noexcept { return fd_ >= 0; }
    /// The socket, for callers that poll several descriptors; -1 when closed.
    int fd() const noexcept { return fd_; }
    const char* iface() const noexcept { return iface_; }

    // --- Bus ---
    /// One write(). id > 0x7FF or dlc > 8 -> error (EINVAL). Queue full -> would_block.
    BusStatus send(const fsmh_can::Frame& frame) override;
    BusStatus send_batch(const fsmh_can::Frame* frames, std::size_t count, std::size_t& sent) override;
    BusStatus try_receive(TimedFrame& out) override;
    BusStatus wait_until(std::int64_t deadline_ns) override;
    int last_error() const override { return last_errno_; }

    /// As wait_until, with a relative timeout: no clock read (one system call
    /// instead of two; each costs ~0.1 ms inside User-Mode Linux). After a
    /// signal (EINTR) it returns ok early, so the caller's loop re-checks; use
    /// wait_until when the deadline itself matters.
    BusStatus wait_for_ns(std::int64_t timeout_ns);

    // --- diagnostics ---
    /// Receive/send buffer sizes the kernel reports after open (the kernel
    /// doubles the requested value for its bookkeeping).
    int rcvbuf_bytes() const noexcept { return rcvbuf_bytes_; }
    int sndbuf_bytes() const noexcept { return sndbuf_bytes_; }
    /// Frames the kernel dropped because the receive buffer was full (SO_RXQ_OVFL).
    std::uint32_t kernel_drop_count() const noexcept { return kernel_drops_; }
    /// Received frames discarded here (extended id, RTR, error, bad length).
    std::uint64_t rejected_count() const noexcept { return rejected_; }
    /// Frames whose first send attempt met ENOBUFS/EAGAIN (retried in send_batch).
    std::uint64_t tx_retry_count() const noexcept { return tx_retries_; }
    /// System calls issued for receiving (recvmmsg) and sending (write/sendmmsg).
    std::uint64_t rx_syscall_count() const noexcept { return rx_syscalls_; }
    std::uint64_t tx_syscall_count() const noexcept { return tx_syscalls_; }
    /// sched_yield() calls between send_batch chunks (see send_batch).
    std::uint64_t tx_yield_count() const noexcept { return tx_yields_; }

    /// How long send_batch may wait in total for room in the queue (default 50 ms;
    /// 0 = never wait, behave like send()).
    void set_send_retry_budget_ns(std::int64_t ns) noexcept { send_retry_budget_ns_ = (ns < 0) ? 0 : ns; }
    std::int64_t send_retry_budget_ns() const noexcept { return send_retry_budget_ns_; }

private:
    struct Buffers;  // recvmmsg/sendmmsg arrays (allocated once in open())

    bool open_impl(const char* iface, const Filter* filters, std::size_t n, bool receive, std::string& error);
    BusStatus refill() noexcept;
    BusStatus fail(int err) noexcept;

    int fd_{-1};
    int last_errno_{0};
    int rcvbuf_bytes_{0};
    int sndbuf_bytes_{0};
    std::unique_ptr<Buffers> buf_;
    std::size_t rx_pos_{0U};
    std::size_t rx_count_{0U};
    bool rx_drained_{false};  ///< the last refill was short: the next empty-ring call says would_block
    std::uint32_t kernel_drops_{0U};
    std::uint64_t rejected_{0U};
    std::uint64_t tx_retries_{0U};
    std::uint64_t rx_syscalls_{0U};
    std::uint64_t tx_syscalls_{0U};
    std::uint64_t tx_yields_{0U};
    std::int64_t send_retry_budget_ns_{kDefaultSendRetryBudgetNs};
    char iface_[16]{};
};

}  // namespace fsmh_port
