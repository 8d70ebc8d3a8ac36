// fsmh — the ECU core: frames in, reference step, frames out. Shared by the
// fsmh-ecu program (SocketCAN) and the simulator's loopback transport, so the
// two run the very same code. Heap-free: every table is a fixed array sized at
// compile time (kMaxSlots); nothing here allocates, throws or reads a clock
// (times are handed in by the caller).
//
// Reactions (also in docs/design.md "Errors" and README.md "Bench users: talking
// to fsmh-ecu from scratch"; can_dbc/fsmh.dbc's FSMH_EcuStatus comments say the same):
// - A frame with a wrong DLC, a bad CRC or a repeated alive counter is rejected
//   and counted; a skipped counter (frames lost) is accepted and its lost
//   frames counted. Any of these makes the next step of that slot command the
//   fail-safe, with the wire fault bit set (fsmh_can::wire_fault). A rejected
//   frame leaves a gap in its message's counter, so the next frame of that
//   message counts one lost frame (and flags the counter bit) as well.
// - A perception message not received for more than timeout_cycles of its
//   cycle time is stale: the slot commands the fail-safe (kTimeout) until it
//   arrives again. Lockstep counts cycles as syncs of the slot (10 Hz: one sync
//   = 100 ms); real time counts CLOCK_MONOTONIC nanoseconds. Becoming stale is
//   one timeout event (counted once per message and outage) and resets that
//   message's alive-counter check (the next frame is "first").
// - The object list (FSMH_ObjectPos/Motion/Size, multiplexed by ObjIndex) is assembled per
//   tick: a sync's ObjectCount n names objects 0..n-1. In lockstep each of them needs an
//   ObjectPos frame of its index received since the previous sync of the slot; in real time
//   an ObjectPos not older than timeout_cycles of its cycle time. A named object with
//   ObjValid 1 also needs ObjectMotion and ObjectSize frames not older than timeout_cycles
//   of their cycle times. A missing or stale object frame, or n > kMaxObjects, is a wire
//   fault (kTimeout, one timeout event per object message and outage): the fail-safe.
//   Real time before the slot's first sync: n = 1 + the highest index whose ObjectPos
//   has arrived. Objects from n on are empty (valid 0). Object frames keep one alive counter per
//   message and slot (whatever the index).
// - Unknown ids (not in the DBC, or a slot >= slots) and ECU->SIM ids on the
//   input are counted apart and ignored.
// - Fail-safe = the library's fail-safe command (a_x = -failsafe_decel, a_y = 0,
//   phase fault); the controller is not stepped on such a tick.
// - FSMH_EcuStatus is a heartbeat every GenMsgCycleTime (100 ms): in lockstep
//   every status_every_ticks() ECU ticks (an ECU tick begins with a sync of a
//   slot that has already stepped in the current one, so any set of slots
//   gives one tick per simulated dt), after that sync's Command; in real time
//   at the first cycle at or after each 100 ms of the caller's clock, after the
//   cycle's frames. Its WireFaults and EcuState cover the interval since the
//   previous status frame; its counters are totals since init(), saturating
//   at their signal's maximum.
#pragma once

#include <cstddef>
#include <cstdint>

#include "fsmh/controllers.hpp"
#include "fsmh_can/e2e.hpp"
#include "fsmh_can/frame.hpp"
#include "fsmh_can/fsmh_codec.hpp"
#include "fsmh_can/mapping.hpp"

namespace fsmh_port {

constexpr std::size_t kMaxSlots = fsmh_can::kMaxSlots;
/// Frames one step of one slot can produce: 4 metric explanations, the lateral and the rule
/// explanation, the command (in this order).
constexpr std::size_t kMaxTxPerStep = 7U;
/// Upper bound of frames one on_frame()/on_cycle() call can append (all slots + status).
constexpr std::size_t kMaxTxPerCall = kMaxSlots * kMaxTxPerStep + 1U;

enum class EcuMode : std::uint8_t { lockstep = 0, realtime = 1 };

struct EcuConfig {
    fsmh::Params params{};            ///< parameter set incl. dt; per model via params_for_model
    std::uint8_t slots = 1U;          ///< 1..kMaxSlots
    EcuMode mode = EcuMode::lockstep;
    std::int32_t timeout_cycles = 3;  ///< stale after this many cycle times (1..100)
    /// Real time only: default model of every slot until a sync frame says otherwise.
    fsmh::Model default_model = fsmh::Model::fsm_h;
};

struct EcuCounters {
    std::uint32_t rx_frames;
    std::uint32_t rx_crc_errors;
    std::uint32_t rx_dlc_errors;
    std::uint32_t rx_counter_repeated; ///< frames rejected for a repeated counter
    std::uint32_t rx_counter_skipped;  ///< frames accepted after a counter jump of 2..15 (events)
    std::uint32_t rx_counter_lost;     ///< frames lost according to those jumps (sum of delta - 1)
    std::uint32_t rx_unknown_id;       ///< ids not in the DBC, or SIM->ECU ids of a slot not served
    std::uint32_t rx_wrong_direction;  ///< ECU->SIM ids (any slot, EcuStatus too) seen on the ECU's input
    std::uint32_t rx_early;            ///< real time: arrived < 0.5 cycle after the previous one
    std::uint32_t rx_late;             ///< real time: arrived > 1.5 cycles after the previous one
    std::uint32_t timeouts;            ///< timeout events: a perception message of a slot became stale
    std::uint32_t failsafe_steps;      ///< steps commanded fail-safe for any reason
    std::uint32_t steps;
    std::uint32_t sync_out_of_sequence; ///< lockstep: syncs whose Tick is not the slot's previous + 1 (real time: never)
    std::uint32_t overruns;            ///< real time: set by the caller (the loop owns time)
    std::uint32_t status_frames;       ///< FSMH_EcuStatus frames produced
};

class EcuCore {
public:
    /// Validate and prepare (one Setup per model). False on invalid parameters;
    /// `bad_field` then names the field.
    bool init(const EcuConfig& config, const char*& bad_field) noexcept;

    /// Lockstep and real time: take one received frame. In lockstep a sync
    /// frame steps its slot and appends that step's frames (and, when it
    /// begins a heartbeat tick, the status frame after them) to `out`.
    /// Returns the number of frames appended.
    std::size_t on_frame(const fsmh_can::Frame& frame, std::int64_t now_ns, fsmh_can::Frame* out,
                         std::size_t capacity) noexcept;

    /// Real time: one period. Steps every slot that has received data and
    /// appends its frames, then the status frame when one is due (the first
    /// cycle, then the first cycle at or after each further 100 ms).
    std::size_t on_cycle(std::int64_t now_ns, fsmh_can::Frame* out, std::size_t capacity) noexcept;

    const EcuCounters& counters() const noexcept { return counters_; }
    /// Count an overrun of the real-time loop (reported in the status frame).
    void note_overrun() noexcept { ++counters_.overruns; }
    /// Lockstep: the heartbeat period in ECU ticks, max(1, round(100 ms / dt)).
    std::int32_t status_every_ticks() const noexcept { return status_every_ticks_; }

private:
    enum DataMsg : std::uint8_t { kEgoLong = 0, kEgoLat = 1, kEgoMsgs = 2 };
    /// The multiplexed object messages (one alive counter each per slot, one age per object).
    enum ObjectMsg : std::uint8_t { kObjectPos = 0, kObjectMotion = 1, kObjectSize = 2, kObjectMsgs = 3 };

    struct RxMessage {
        fsmh_can::CounterState counter;
        std::int64_t last_rx;     ///< lockstep: slot tick count at reception; real time: ns
        std::uint8_t received;    ///< received since the slot started
        std::uint8_t stale;       ///< 1 from the step that found it stale (one timeout event) until received
        std::uint8_t reserved[6];
    };

    struct TxMessage {
        fsmh_can::Frame last;     ///< last frame sent (on-change comparison)
        std::uint8_t counter;
        std::uint8_t sent;        ///< 1 once a frame was sent
        std::uint8_t reserved[2];
        std::int32_t since_sent;  ///< steps since the last transmission
    };

    struct ObjectAge {
        std::int64_t last_rx;     ///< as RxMessage::last_rx
        std::uint8_t received;
        std::uint8_t stale;       ///< 1 from the step that found it stale/missing until received
        std::uint8_t reserved[6];
    };

    struct Slot {
        fsmh::AnyState state;
        fsmh_can::PerceptionMessages perception;  ///< the latest frames (ego, every object index)
        RxMessage rx[kEgoMsgs];
        fsmh_can::CounterState object_counter[kObjectMsgs];
        ObjectAge object_age[kObjectMsgs][fsmh::kMaxObjects];
        fsmh_can::CounterState sync_counter;
        TxMessage tx[kMaxTxPerStep];
        std::int64_t sync_ticks;      ///< syncs received since the slot's case start
        std::uint32_t last_tick;
        std::uint16_t pending_wire_faults;  ///< rejected frames since the last step
        std::uint8_t started;
        std::uint8_t has_tick;
        std::uint8_t pos_since_sync;  ///< bit k: an ObjectPos of index k arrived since the previous sync
        std::uint8_t object_count;    ///< ObjectCount of the latest sync (real time uses it)
        std::uint8_t count_fault;     ///< 1 while the syncs' ObjectCount exceeds kMaxObjects (one event)
        std::uint8_t count_from_sync; ///< 1 once a sync gave object_count (real time before it: pos_seen)
        std::uint8_t pos_seen;        ///< bit k: an ObjectPos of index k arrived since the slot started
    };

    std::size_t step_slot(std::size_t slot, std::uint32_t tick, std::int64_t now, fsmh_can::Frame* out,
                          std::size_t capacity) noexcept;
    std::size_t emit_status(fsmh_can::Frame* out, std::size_t capacity) noexcept;
    void reject(std::size_t slot, std::uint16_t wire_fault) noexcept;
    std::int64_t stale_after(std::int64_t cycle_ms) const noexcept;
    bool objects_stale(Slot& s, std::int64_t now) noexcept;

    EcuConfig config_{};
    fsmh::Setup setups_[fsmh::kModelCount]{};
    Slot slots_[kMaxSlots]{};
    EcuCounters counters_{};
    std::int64_t ecu_tick_ = -1;            ///< lockstep: index of the current ECU tick (-1: none yet)
    std::int64_t next_status_ns_ = 0;       ///< real time: the status frame is due at this time
    std::int32_t status_every_ticks_ = 1;   ///< lockstep heartbeat period in ECU ticks
    std::uint16_t tick_slots_ = 0U;         ///< lockstep: slots stepped in the current ECU tick (bit k)
    std::uint16_t status_wire_faults_ = 0U; ///< wire faults seen since the previous status frame
    std::uint8_t status_failsafe_ = 0U;     ///< a fail-safe Command was sent since the previous status frame
    std::uint8_t stepped_ = 0U;             ///< any slot has stepped since init()
    std::uint8_t status_counter_ = 0U;
    std::uint8_t initialised_ = 0U;
};

}  // namespace fsmh_port
