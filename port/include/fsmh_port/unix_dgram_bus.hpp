// fsmh — AF_UNIX datagram backend of fsmh_port::Bus: the ECU and a simulator
// (or stimulus) in two processes of one host, without kernel CAN. It exists
// for the host-side timing run (scripts/timing.sh): the real-time ECU loop on
// the host's own scheduler and timers, where SocketCAN would need vcan (and,
// on a kernel without CAN, User-Mode Linux, whose timers then set the figures).
//
//   fsmh_port::UnixDgramBus ecu;                 // fsmh-ecu --bus unix:bench1
//   std::string err;
//   if (!ecu.open("bench1", fsmh_port::UnixDgramBus::End::ecu, err)) { ... }
//   fsmh_port::UnixDgramBus sim;                 // fsmh-stimulus --bus unix:bench1
//   sim.open("bench1", fsmh_port::UnixDgramBus::End::sim, err);
//
// The link: two SOCK_DGRAM sockets bound to abstract-namespace names (no file
// is created) "fsmh-bus/<NAME>/ecu" and "fsmh-bus/<NAME>/sim"; each end sends
// to the other's name. NAME: 1..48 characters of [A-Za-z0-9._-]. open_pair()
// joins two objects by socketpair() instead (one process, e.g. two threads or
// a test).
//
// Wire format: a datagram carries 1..kFramesPerDatagram fsmh_can::Frame
// structs (16 bytes each, host byte order: both ends are on one host); a
// send_batch() of n frames is ceil(n / kFramesPerDatagram) datagrams, so a
// whole ECU cycle is one system call and one queue entry. Received frames with
// id > 0x7FF or dlc > 8, and datagrams whose length is not a multiple of 16 or
// that were truncated, are dropped and counted (rejected_count()).
//
// CAN semantics, deliberately: a frame sent when nobody listens (the peer's
// name is not bound, or the peer closed) or when the peer's receive queue is
// full is lost, counted (no_peer_drop_count(), peer_full_drop_count()) and
// send() still returns ok: as on a CAN bus, a receiver that is absent or does
// not keep up loses frames, and the sender is never stalled by it. The queue
// of a named end holds about net.unix.max_dgram_qlen datagrams (10 by
// default: 10 ECU cycles) while its owner does not read; a socketpair's is
// bounded by the sender's socket buffer instead. The only send errors are the sender's own (a bad frame:
// EINVAL, a closed bus: EBADF, or an unexpected errno).
//
// Receive time: SO_TIMESTAMPNS (CLOCK_REALTIME, the kernel's time of the send
// on a local socket) in TimedFrame::rx_time_ns, as on SocketCAN; every frame
// of a datagram has the datagram's time.
//
// System calls: open() allocates (once). After that no call allocates.
//  - send(): one sendto() of a 1-frame datagram; send_batch(): one sendto() per
//    kFramesPerDatagram frames. Never waits.
//  - try_receive(): pops from an internal array refilled by one recvmmsg() of
//    up to kRxDatagrams datagrams when empty.
//  - wait_until(): ok at once if a received frame is waiting, else one
//    clock_gettime and one ppoll() with the time left to the CLOCK_MONOTONIC
//    deadline (restarted after EINTR).
// Not thread-safe: one thread per object (the two ends in two threads are fine).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "fsmh_can/frame.hpp"
#include "fsmh_port/bus.hpp"

namespace fsmh_port {

class UnixDgramBus final : public Bus {
public:
    enum class End : std::uint8_t { ecu = 0, sim = 1 };

    static constexpr std::size_t kFramesPerDatagram = 64U;
    static constexpr std::size_t kRxDatagrams = 16U;  ///< datagrams per recvmmsg()
    static constexpr std::size_t kNameMax = 48U;

    UnixDgramBus() noexcept;
    ~UnixDgramBus() override;
    UnixDgramBus(const UnixDgramBus&) = delete;
    UnixDgramBus& operator=(const UnixDgramBus&) = delete;
    UnixDgramBus(UnixDgramBus&&) = delete;
    UnixDgramBus& operator=(UnixDgramBus&&) = delete;

    /// Bind this end's name and address the other end's. On failure returns
    /// false, sets `error` to one line ("unix:bench1: the ecu end is already in
    /// use (Address already in use)") and last_error() to errno; the object
    /// stays closed. Re-opening an open bus closes it first.
    bool open(const char* name, End end, std::string& error);
    /// Join `a` and `b` by socketpair(); either may be open (closed first).
    static bool open_pair(UnixDgramBus& a, UnixDgramBus& b, std::string& error);

    /// Close the socket (also done by the destructor). Idempotent.
    void close() noexcept;
    bool is_open() const noexcept { return fd_ >= 0; }
    int fd() const noexcept { return fd_; }

    // --- Bus ---
    BusStatus send(const fsmh_can::Frame& frame) override;
    BusStatus send_batch(const fsmh_can::Frame* frames, std::size_t count, std::size_t& sent) override;
    BusStatus try_receive(TimedFrame& out) override;
    BusStatus wait_until(std::int64_t deadline_ns) override;
    int last_error() const override { return last_errno_; }

    // --- diagnostics ---
    /// Frames lost because the other end was not there (name unbound, closed).
    std::uint64_t no_peer_drop_count() const noexcept { return no_peer_drops_; }
    /// Frames lost because the other end's receive queue was full.
    std::uint64_t peer_full_drop_count() const noexcept { return peer_full_drops_; }
    /// Received frames (or whole datagrams' worth) discarded as malformed.
    std::uint64_t rejected_count() const noexcept { return rejected_; }
    std::uint64_t rx_syscall_count() const noexcept { return rx_syscalls_; }
    std::uint64_t tx_syscall_count() const noexcept { return tx_syscalls_; }

private:
    struct Buffers;  // recvmmsg arrays and the send datagram (allocated once in open())

    bool prepare_buffers(std::string& error, const std::string& where);
    BusStatus send_datagram(std::size_t frames) noexcept;
    BusStatus refill() noexcept;
    BusStatus fail(int err) noexcept;

    int fd_{-1};
    int last_errno_{0};
    std::unique_ptr<Buffers> buf_;
    std::size_t rx_msg_{0U};    ///< datagram being read
    std::size_t rx_frame_{0U};  ///< next frame in it
    std::size_t rx_msgs_{0U};   ///< datagrams in the buffers
    std::uint64_t no_peer_drops_{0U};
    std::uint64_t peer_full_drops_{0U};
    std::uint64_t rejected_{0U};
    std::uint64_t rx_syscalls_{0U};
    std::uint64_t tx_syscalls_{0U};
};

}  // namespace fsmh_port
