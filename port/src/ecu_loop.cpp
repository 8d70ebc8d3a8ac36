// fsmh — the ECU loop (see ecu_loop.hpp).
#include "fsmh_port/ecu_loop.hpp"

#include "fsmh_port/clock.hpp"

namespace fsmh_port {

bool EcuLoop::flush(std::size_t n) noexcept {
    std::size_t done = 0U;
    while (done < n) {
        std::size_t sent = 0U;
        const BusStatus s = bus_.send_batch(out_ + done, n - done, sent);
        done += sent;
        sent_ += sent;
        if (s == BusStatus::error) {
            return false;
        }
        if ((s == BusStatus::would_block) && (sent == 0U)) {
            return false;  // the bus cannot take more: reported, never spun on
        }
    }
    return true;
}

std::size_t EcuLoop::poll(std::int64_t now_ns, bool& bus_failed) noexcept {
    bus_failed = false;
    std::size_t processed = 0U;
    std::size_t pending = 0U;
    TimedFrame in{};
    for (;;) {
        const BusStatus s = bus_.try_receive(in);
        if (s == BusStatus::would_block) {
            break;
        }
        if (s != BusStatus::ok) {
            bus_failed = true;
            break;
        }
        ++processed;
        pending += core_.on_frame(in.frame, now_ns, out_ + pending, kOutCapacity - pending);
        if ((kOutCapacity - pending) < kMaxTxPerCall) {
            if (!flush(pending)) {
                bus_failed = true;
                return processed;
            }
            pending = 0U;
        }
    }
    if ((pending > 0U) && !flush(pending)) {
        bus_failed = true;
    }
    return processed;
}

void EcuLoop::cycle(std::int64_t now_ns, LatencyLog* latency, bool& bus_failed) noexcept {
    bus_failed = false;
    TimedFrame in{};
    for (;;) {
        const BusStatus s = bus_.try_receive(in);
        if (s == BusStatus::would_block) {
            break;
        }
        if (s != BusStatus::ok) {
            bus_failed = true;
            return;
        }
        std::uint8_t slot = 0U;
        if (fsmh_can::identify(in.frame.id, slot) == fsmh_can::MessageKind::ObjectPos) {
            newest_target_rx_ns_ = in.rx_time_ns;
        }
        (void)core_.on_frame(in.frame, now_ns, out_, kOutCapacity);
    }
    const std::size_t n = core_.on_cycle(now_ns, out_, kOutCapacity);
    if ((n > 0U) && !flush(n)) {
        bus_failed = true;
        return;
    }
    if ((latency != nullptr) && (newest_target_rx_ns_ != 0) && (newest_target_rx_ns_ != last_used_rx_ns_) &&
        (latency->count < LatencyLog::kCapacity)) {
        // Frame in (kernel receive timestamp, CLOCK_REALTIME) to frame out (after the send call).
        latency->samples_ns[latency->count] = realtime_ns() - newest_target_rx_ns_;
        latency->count = latency->count + 1U;
        last_used_rx_ns_ = newest_target_rx_ns_;
    }
}

}  // namespace fsmh_port
