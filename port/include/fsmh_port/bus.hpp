// fsmh — the bus interface of the port layer (docs/design.md: port/ is the only
// code that touches an operating system). Implementations: SocketCAN
// (socketcan_bus.hpp), in-memory loopback (loopback_bus.hpp).
//
// Contract: no call allocates after construction; send/try_receive never
// block; wait_until blocks at most until the deadline.
#pragma once

#include <cstddef>
#include <cstdint>

#include "fsmh_can/frame.hpp"

namespace fsmh_port {

enum class BusStatus : std::uint8_t {
    ok = 0,
    would_block = 1,  ///< nothing to receive now / no room to send now
    timeout = 2,      ///< wait_until reached the deadline
    error = 3,        ///< the OS reported an error (see last_error())
};

struct TimedFrame {
    fsmh_can::Frame frame;
    std::int64_t rx_time_ns;  ///< receive time, CLOCK_REALTIME ns (kernel timestamp on SocketCAN), 0 if unknown
};

class Bus {
public:
    virtual ~Bus() = default;
    /// Queue one frame for transmission.
    virtual BusStatus send(const fsmh_can::Frame& frame) = 0;
    /// Queue several frames (one system call where the backend allows it).
    /// `sent` receives how many were queued.
    virtual BusStatus send_batch(const fsmh_can::Frame* frames, std::size_t count, std::size_t& sent) {
        sent = 0;
        for (std::size_t k = 0; k < count; ++k) {
            const BusStatus s = send(frames[k]);
            if (s != BusStatus::ok) {
                return s;
            }
            ++sent;
        }
        return BusStatus::ok;
    }
    /// Take one received frame if any (non-blocking).
    virtual BusStatus try_receive(TimedFrame& out) = 0;
    /// Block until a frame can be received or CLOCK_MONOTONIC reaches deadline_ns.
    virtual BusStatus wait_until(std::int64_t deadline_ns) = 0;
    /// errno of the last failure (0 if none), for one-line diagnostics.
    virtual int last_error() const { return 0; }
};

}  // namespace fsmh_port
