// fsmh — the ECU loop: a Bus, an EcuCore, and fixed buffers in between. The
// fsmh-ecu program runs it over SocketCAN; the simulator's loopback transport
// runs the same poll over an in-memory bus. Nothing here allocates after
// construction (tests/port/test_ecu_alloc.cpp counts).
#pragma once

#include <cstddef>
#include <cstdint>

#include "fsmh_port/bus.hpp"
#include "fsmh_port/ecu_core.hpp"

namespace fsmh_port {

/// Latency samples of the real-time loop: frame in (kernel receive time of the
/// newest ObjectPos used) to frame out (after the send call), fixed capacity.
struct LatencyLog {
    static constexpr std::size_t kCapacity = 1U << 16U;
    std::int64_t samples_ns[kCapacity];
    std::size_t count;
};

class EcuLoop {
public:
    EcuLoop(Bus& bus, EcuCore& core) noexcept : bus_(bus), core_(core) {}

    /// Lockstep: process every frame that can be received now; send what the
    /// core answers. Returns the number of frames processed; sets `bus_failed`.
    std::size_t poll(std::int64_t now_ns, bool& bus_failed) noexcept;

    /// Real time: drain the input, then one step of every slot, then send.
    /// `latency` (optional) gets one sample per cycle that used fresh input.
    void cycle(std::int64_t now_ns, LatencyLog* latency, bool& bus_failed) noexcept;

    std::uint64_t frames_sent() const noexcept { return sent_; }

private:
    bool flush(std::size_t n) noexcept;
    Bus& bus_;
    EcuCore& core_;
    /// Output frames are gathered over a whole poll and sent in few system calls.
    static constexpr std::size_t kOutCapacity = 4U * kMaxTxPerCall;
    fsmh_can::Frame out_[kOutCapacity]{};
    std::uint64_t sent_ = 0U;
    std::int64_t newest_target_rx_ns_ = 0;
    std::int64_t last_used_rx_ns_ = 0;
};

}  // namespace fsmh_port
