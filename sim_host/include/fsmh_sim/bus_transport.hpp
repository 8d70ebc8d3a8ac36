// fsmh-sim — transports that put the reference behind the CAN interface
// (docs/design.md "The data path"):
//   codec      encode to frames and decode again, in-process (no ECU loop)
//   loopback   frames through the in-memory bus and the ECU loop, same process
//   socketcan  frames over a SocketCAN bus to a separate fsmh-ecu process
// All three quantise identically, so their outcomes and traces are
// bit-identical; `ideal` versus `codec` shows what the wire resolution costs.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fsmh_can/e2e.hpp"
#include "fsmh_can/fsmh_codec.hpp"
#include "fsmh_can/mapping.hpp"
#include "fsmh_port/bus.hpp"
#include "fsmh_port/candump_log.hpp"
#include "fsmh_sim/scenario.hpp"
#include "fsmh_sim/sweep.hpp"

namespace fsmh_sim {

enum class TransportKind : std::uint8_t { ideal = 0, codec = 1, loopback = 2, socketcan = 3 };
const char* transport_name(TransportKind kind);
bool parse_transport(const std::string& text, TransportKind& kind);

/// In-process quantisation: perception and command pass through encode/decode.
class CodecTransport final : public Transport {
public:
    CodecTransport(const SimConfig& config, std::size_t slots);
    std::size_t slots() const override { return states_.size(); }
    void begin_case(std::size_t slot, fsmh::Model model) override;
    bool exchange(std::size_t count, const std::uint8_t* active, const std::int32_t* tick,
                  const fsmh::Perception* in, fsmh::Command* out) override;

private:
    ModelSetups setups_;
    std::vector<fsmh::AnyState> states_;
};

/// The simulator's side of the wire protocol: per-slot E2E counters, the
/// on-change transmission of the perception messages, and the reassembly of
/// the ECU's answer (explanations, then the command, last).
class SimWire {
public:
    SimWire(std::size_t slots, std::int32_t rate_hz);
    void begin_case(std::size_t slot, fsmh::Model model);
    /// Frames of one lockstep tick for the active slots, appended to `out`.
    void build(std::size_t count, const std::uint8_t* active, const std::int32_t* tick, const fsmh::Perception* in,
               std::vector<fsmh_can::Frame>& out);
    /// Take one frame from the ECU. False (with `error`) on a protocol violation.
    bool on_frame(const fsmh_can::Frame& frame, std::string& error);
    /// All active slots have their command for this tick.
    bool complete(std::size_t count, const std::uint8_t* active) const;
    fsmh::Command command(std::size_t slot) const;
    /// The commands of the active slots into out[k] (once complete()); the others' are left as they are.
    void commands(std::size_t count, const std::uint8_t* active, fsmh::Command* out) const;

private:
    struct TxState {
        fsmh_can::Frame last{};
        std::uint8_t counter = 0U;
        bool sent = false;
        std::int32_t since_sent = 0;
    };
    /// Per slot: the ego messages on change, one alive counter per object message (whatever the
    /// index) and per object index the on-change state of its motion and size.
    struct SlotState {
        TxState ego[2];
        TxState motion[fsmh::kMaxObjects];
        TxState size[fsmh::kMaxObjects];
        std::uint8_t pos_counter = 0U;
        std::uint8_t motion_counter = 0U;
        std::uint8_t size_counter = 0U;
        std::uint8_t sync_counter = 0U;
        bool case_start = false;
        fsmh::Model model = fsmh::Model::fsm;
        std::uint32_t expected_tick = 0U;
        bool answered = false;
        fsmh_can::CounterState rx_counter[7]{};
        fsmh_can::CommandMessages rx{};  ///< the latest of each answer message
    };
    /// Append `frame` when `always`, on a payload change or when a refresh is due; advances `counter`.
    void send_on_change(TxState& tx, const fsmh_can::Frame& frame, bool always, std::uint8_t& counter,
                        std::vector<fsmh_can::Frame>& out) const;
    std::vector<SlotState> slots_;
    std::int32_t refresh_ticks_ = 10;
};

/// Frames through an in-memory bus and the ECU loop, in this process.
class LoopbackTransport final : public Transport {
public:
    LoopbackTransport(const SimConfig& config, std::size_t slots, const std::string& log_path);
    ~LoopbackTransport() override;
    std::size_t slots() const override;
    void begin_case(std::size_t slot, fsmh::Model model) override;
    bool exchange(std::size_t count, const std::uint8_t* active, const std::int32_t* tick,
                  const fsmh::Perception* in, fsmh::Command* out) override;
    std::string error() const override { return error_; }
    /// Close the log (atomically renamed into place). False with error() on failure.
    bool finish();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::string error_;
};

/// Frames over SocketCAN to a separate fsmh-ecu process (lockstep).
class SocketCanTransport final : public Transport {
public:
    SocketCanTransport(const SimConfig& config, std::size_t slots, const std::string& iface,
                       const std::string& log_path);
    ~SocketCanTransport() override;
    /// False with error() if the bus cannot be opened.
    bool ok() const { return error_.empty(); }
    std::size_t slots() const override;
    void begin_case(std::size_t slot, fsmh::Model model) override;
    bool exchange(std::size_t count, const std::uint8_t* active, const std::int32_t* tick,
                  const fsmh::Perception* in, fsmh::Command* out) override;
    std::string error() const override { return error_; }
    bool finish();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::string error_;
};

/// Transport factory for sweeps: kind, slots, bus interface, optional candump log.
/// For bus transports, threads must be 1 (one ECU, one log).
TransportFactory make_transport_factory(TransportKind kind, std::size_t slots, const std::string& iface,
                                        const std::string& log_path);

}  // namespace fsmh_sim
