// fsmh — the ECU core (reactions documented in ecu_core.hpp, docs/design.md "Errors" and
// README.md "Bench users: talking to fsmh-ecu from scratch").
#include "fsmh_port/ecu_core.hpp"

#include "fsmh_can/mapping.hpp"

namespace fsmh_port {

namespace {

using fsmh_can::DecodeStatus;
using fsmh_can::Frame;
using fsmh_can::MessageKind;

std::uint16_t wire_fault_for(DecodeStatus s) noexcept {
    if ((s == DecodeStatus::bad_crc) || (s == DecodeStatus::bad_mux)) {
        // bad_mux is not reachable with fsmh.dbc (ObjIndex's 3 bits are all object indices): a
        // malformed frame of a served id, rejected like a CRC error.
        return fsmh_can::wire_fault::kCrc;
    }
    if (s == DecodeStatus::wrong_dlc) {
        return fsmh_can::wire_fault::kDlc;
    }
    return 0U;
}

/// One multiplexed object frame (ObjectPos, ObjectMotion, ObjectSize): decoded, and `index` its
/// ObjIndex (the multiplexor, 0..7: the object's index in the list).
template <typename ObjectFrame>
DecodeStatus decode_object(const Frame& frame, ObjectFrame& m, std::uint8_t& counter, std::uint8_t& slot,
                           std::uint8_t& index) noexcept {
    const DecodeStatus status = fsmh_can::decode(frame, m, counter, slot);
    index = m.ObjIndex;
    return status;
}

constexpr bool same_name(const char* a, const char* b) noexcept {
    while ((*a != '\0') && (*a == *b)) {
        ++a;
        ++b;
    }
    return *a == *b;
}

/// The largest raw value of an FSMH_EcuStatus signal, from the DBC (generated
/// table): every counter of the status frame saturates there.
constexpr std::uint32_t status_signal_max(const char* signal) noexcept {
    const fsmh_can::MessageInfo& m = fsmh_can::kMessages[fsmh_can::msg::EcuStatus::kIndex];
    for (std::size_t k = m.first_signal; k < static_cast<std::size_t>(m.first_signal) + m.signal_count; ++k) {
        if (same_name(fsmh_can::kSignals[k].name, signal)) {
            return static_cast<std::uint32_t>(fsmh_can::kSignals[k].raw_max);
        }
    }
    return 0U;
}

std::uint8_t saturate(std::uint32_t v, std::uint32_t max) noexcept {
    return static_cast<std::uint8_t>((v > max) ? max : v);
}

constexpr std::uint32_t kMaxCrc = status_signal_max("RxCrcErrors");
constexpr std::uint32_t kMaxCounter = status_signal_max("RxCounterErrors");
constexpr std::uint32_t kMaxDlc = status_signal_max("RxDlcErrors");
constexpr std::uint32_t kMaxTimeouts = status_signal_max("RxTimeouts");
constexpr std::uint32_t kMaxOverruns = status_signal_max("Overruns");
constexpr std::uint32_t kMaxUnknown = status_signal_max("RxUnknownIds");
constexpr std::uint32_t kMaxWrongDirection = status_signal_max("RxWrongDirection");
static_assert((kMaxCrc > 0U) && (kMaxCounter > 0U) && (kMaxDlc > 0U) && (kMaxTimeouts > 0U) &&
                  (kMaxOverruns > 0U) && (kMaxUnknown > 0U) && (kMaxWrongDirection > 0U),
              "every FSMH_EcuStatus counter must be in the DBC");
static_assert((kMaxCrc <= 255U) && (kMaxCounter <= 255U) && (kMaxDlc <= 255U) && (kMaxTimeouts <= 255U) &&
                  (kMaxOverruns <= 255U) && (kMaxUnknown <= 255U) && (kMaxWrongDirection <= 255U),
              "the status counters are 8-bit fields");

/// The heartbeat cycle of FSMH_EcuStatus (DBC GenMsgCycleTime, 100 ms).
constexpr std::int64_t kStatusCycleNs = std::int64_t{fsmh_can::msg::EcuStatus::kCycleMs} * 1000000;

}  // namespace

bool EcuCore::init(const EcuConfig& config, const char*& bad_field) noexcept {
    initialised_ = 0U;
    bad_field = "";
    if ((config.slots < 1U) || (config.slots > kMaxSlots)) {
        bad_field = "slots";
        return false;
    }
    if ((config.timeout_cycles < 1) || (config.timeout_cycles > 100)) {
        bad_field = "timeout_cycles";
        return false;
    }
    for (std::uint8_t m = 0U; m < fsmh::kModelCount; ++m) {
        const fsmh::ValidationResult v =
            fsmh::prepare(fsmh::params_for_model(config.params, static_cast<fsmh::Model>(m)), setups_[m]);
        if (v.status != fsmh::Status::ok) {
            bad_field = v.field;
            return false;
        }
    }
    config_ = config;
    counters_ = EcuCounters{};
    for (std::size_t k = 0U; k < kMaxSlots; ++k) {
        slots_[k] = Slot{};
        fsmh::reset(slots_[k].state, config.default_model);
    }
    // Lockstep heartbeat: every max(1, round(100 ms / dt)) ECU ticks (10 Hz: every tick; 100 Hz: every 10th).
    const double dt_ms = static_cast<double>(config.params.dt_s) * 1000.0;
    const auto every = static_cast<std::int32_t>(static_cast<double>(fsmh_can::msg::EcuStatus::kCycleMs) / dt_ms + 0.5);
    status_every_ticks_ = (every < 1) ? 1 : every;
    ecu_tick_ = -1;
    next_status_ns_ = 0;
    tick_slots_ = 0U;
    status_wire_faults_ = 0U;
    status_failsafe_ = 0U;
    stepped_ = 0U;
    status_counter_ = 0U;
    initialised_ = 1U;
    return true;
}

void EcuCore::reject(std::size_t slot, std::uint16_t wire_fault) noexcept {
    if (slot < kMaxSlots) {
        slots_[slot].pending_wire_faults = static_cast<std::uint16_t>(slots_[slot].pending_wire_faults | wire_fault);
    }
    // Reported in the next status frame even if this slot never steps again.
    status_wire_faults_ = static_cast<std::uint16_t>(status_wire_faults_ | wire_fault);
}

std::int64_t EcuCore::stale_after(std::int64_t cycle_ms) const noexcept {
    // Cycle times from the DBC: ObjectPos 100 ms, the on-change messages at least every 1000 ms.
    const std::int64_t cycles = config_.timeout_cycles;
    if (config_.mode == EcuMode::lockstep) {
        // In syncs of the slot: one sync is dt.
        const double dt_ms = static_cast<double>(config_.params.dt_s) * 1000.0;
        const double ticks = static_cast<double>(cycle_ms * cycles) / dt_ms;
        return static_cast<std::int64_t>(ticks + 0.5);
    }
    return cycle_ms * cycles * 1000000;
}

std::size_t EcuCore::on_frame(const Frame& frame, std::int64_t now_ns, Frame* out, std::size_t capacity) noexcept {
    if (initialised_ == 0U) {
        return 0U;
    }
    ++counters_.rx_frames;
    std::uint8_t slot = 0U;
    const MessageKind kind = fsmh_can::identify(frame.id, slot);
    if (kind == MessageKind::unknown) {
        ++counters_.rx_unknown_id;
        return 0U;
    }
    if (fsmh_can::message_info(kind).from_sim == 0U) {
        ++counters_.rx_wrong_direction;  // an ECU->SIM message (any slot) sent by another node
        return 0U;
    }
    if (slot >= config_.slots) {
        ++counters_.rx_unknown_id;  // a slot this ECU does not serve
        return 0U;
    }
    Slot& s = slots_[slot];
    std::uint8_t counter = 0U;
    std::uint8_t decoded_slot = 0U;
    DecodeStatus status = DecodeStatus::ok;
    fsmh_can::CounterState* counter_state = nullptr;
    DataMsg data = kEgoMsgs;
    ObjectMsg object = kObjectMsgs;
    std::uint8_t index = 0U;  // of an object frame
    fsmh_can::msg::Sync sync{};
    fsmh_can::msg::EgoLong ego_long{};
    fsmh_can::msg::EgoLat ego_lat{};
    fsmh_can::msg::ObjectPos object_pos{};
    fsmh_can::msg::ObjectMotion object_motion{};
    fsmh_can::msg::ObjectSize object_size{};
    switch (kind) {
        case MessageKind::Sync:
            status = fsmh_can::decode(frame, sync, counter, decoded_slot);
            counter_state = &s.sync_counter;
            break;
        case MessageKind::EgoLong:
            status = fsmh_can::decode(frame, ego_long, counter, decoded_slot);
            data = kEgoLong;
            break;
        case MessageKind::EgoLat:
            status = fsmh_can::decode(frame, ego_lat, counter, decoded_slot);
            data = kEgoLat;
            break;
        case MessageKind::ObjectPos:
            status = decode_object(frame, object_pos, counter, decoded_slot, index);
            object = kObjectPos;
            break;
        case MessageKind::ObjectMotion:
            status = decode_object(frame, object_motion, counter, decoded_slot, index);
            object = kObjectMotion;
            break;
        case MessageKind::ObjectSize:
            status = decode_object(frame, object_size, counter, decoded_slot, index);
            object = kObjectSize;
            break;
        default:
            ++counters_.rx_wrong_direction;  // not reached: ECU->SIM kinds returned above
            return 0U;
    }
    if (status != DecodeStatus::ok) {
        if ((status == DecodeStatus::bad_crc) || (status == DecodeStatus::bad_mux)) {
            ++counters_.rx_crc_errors;  // bad_mux: see wire_fault_for
        } else if (status == DecodeStatus::wrong_dlc) {
            ++counters_.rx_dlc_errors;
        } else {
            ++counters_.rx_unknown_id;
        }
        reject(slot, wire_fault_for(status));
        return 0U;
    }
    if (data != kEgoMsgs) {
        counter_state = &s.rx[data].counter;
    } else if (object != kObjectMsgs) {
        counter_state = &s.object_counter[object];
    } else {
        // the sync's own counter
    }
    std::uint8_t lost = 0U;
    const fsmh_can::CounterResult cr = fsmh_can::check_counter(*counter_state, counter, lost);
    if (cr == fsmh_can::CounterResult::repeated) {
        ++counters_.rx_counter_repeated;
        reject(slot, fsmh_can::wire_fault::kCounter);
        return 0U;
    }
    if (cr == fsmh_can::CounterResult::skipped) {
        ++counters_.rx_counter_skipped;
        counters_.rx_counter_lost += lost;
        reject(slot, fsmh_can::wire_fault::kCounter);  // frames were lost: flag this step, keep the data
    }
    const std::int64_t now = (config_.mode == EcuMode::lockstep) ? s.sync_ticks : now_ns;
    if (object != kObjectMsgs) {
        if (index >= fsmh::kMaxObjects) {
            return 0U;  // not reachable: the 3-bit multiplexor holds 0..7 only
        }
        ObjectAge& age = s.object_age[object][index];
        if ((config_.mode == EcuMode::realtime) && (age.received != 0U) && (object == kObjectPos)) {
            // Early/late apply to the cyclic message of each object (the others are sent on
            // change), against the ECU's own period: at 100 Hz the simulator sends every 10 ms.
            const auto cycle_ns = static_cast<std::int64_t>(static_cast<double>(config_.params.dt_s) * 1e9);
            const std::int64_t gap = now_ns - age.last_rx;
            if (gap * 2 < cycle_ns) {
                ++counters_.rx_early;
            } else if (gap * 2 > cycle_ns * 3) {
                ++counters_.rx_late;
            } else {
                // on time
            }
        }
        age.last_rx = now;
        age.received = 1U;
        age.stale = 0U;  // the outage (if any) is over: a later one is a new timeout event
        if (object == kObjectPos) {
            s.perception.pos[index] = object_pos;
            s.pos_since_sync = static_cast<std::uint8_t>(s.pos_since_sync | (1U << index));
            s.pos_seen = static_cast<std::uint8_t>(s.pos_seen | (1U << index));
            if (s.count_from_sync == 0U) {
                // Real time without syncs: the list is every index whose position has arrived.
                s.object_count = (s.object_count > index) ? s.object_count : static_cast<std::uint8_t>(index + 1U);
            }
        } else if (object == kObjectMotion) {
            s.perception.motion[index] = object_motion;
        } else {
            s.perception.size[index] = object_size;
        }
        return 0U;
    }
    if (data != kEgoMsgs) {
        RxMessage& rx = s.rx[data];
        rx.last_rx = now;
        rx.received = 1U;
        rx.stale = 0U;  // the outage (if any) is over: a later one is a new timeout event
        if (data == kEgoLong) {
            s.perception.ego_long = ego_long;
        } else {
            s.perception.ego_lat = ego_lat;
        }
        return 0U;
    }
    // A sync frame.
    if (sync.CaseStart != 0U) {
        const fsmh::Model model = (sync.Model < fsmh::kModelCount) ? static_cast<fsmh::Model>(sync.Model) : fsmh::Model::fsm_h;
        fsmh::reset(s.state, model);
        s.sync_ticks = 0;
        s.started = 1U;
        // Data received just before the case start belongs to the new case. Lockstep ages
        // count syncs from 0 again, so that data is "received at sync 0". Real time keeps
        // the clock's receive times: rebasing them to 0 made every message look ancient
        // and the first step a spurious stale fail-safe (found by the timing campaign).
        if (config_.mode == EcuMode::lockstep) {
            for (RxMessage& rx : s.rx) {
                if (rx.received != 0U) {
                    rx.last_rx = 0;
                }
            }
            for (auto& per_msg : s.object_age) {
                for (ObjectAge& age : per_msg) {
                    if (age.received != 0U) {
                        age.last_rx = 0;
                    }
                }
            }
        }
    } else if ((config_.mode == EcuMode::lockstep) && (s.has_tick != 0U) && (sync.Tick != s.last_tick + 1U)) {
        // Lockstep only: in real time the slot's tick advances with the ECU's cycles
        // (TickEcho counts +1 per cycle) and syncs are optional, so a sync's Tick need
        // not follow the previous one and is no sequence error.
        ++counters_.sync_out_of_sequence;
    } else {
        // in sequence
    }
    s.last_tick = sync.Tick;
    s.has_tick = 1U;
    s.object_count = sync.ObjectCount;
    s.count_from_sync = 1U;
    if (config_.mode != EcuMode::lockstep) {
        return 0U;  // real time steps on its own clock; the sync only selects the model
    }
    // ECU tick: begins with the first sync ever and with each sync of a slot
    // that has already stepped in the current one. Slots stepped side by side
    // share a tick, so the heartbeat follows simulated time whichever slots run.
    const auto bit = static_cast<std::uint16_t>(1U << slot);
    bool tick_begins = false;
    if ((ecu_tick_ < 0) || ((tick_slots_ & bit) != 0U)) {
        ++ecu_tick_;
        tick_slots_ = 0U;
        tick_begins = true;
    }
    tick_slots_ = static_cast<std::uint16_t>(tick_slots_ | bit);
    std::size_t n = step_slot(slot, sync.Tick, s.sync_ticks, out, capacity);
    ++s.sync_ticks;
    s.pos_since_sync = 0U;  // the next tick's objects must arrive again
    if (tick_begins && ((ecu_tick_ % status_every_ticks_) == 0)) {
        n += emit_status(out + n, capacity - n);  // after this sync's Command
    }
    return n;
}

std::size_t EcuCore::on_cycle(std::int64_t now_ns, Frame* out, std::size_t capacity) noexcept {
    if ((initialised_ == 0U) || (config_.mode != EcuMode::realtime)) {
        return 0U;
    }
    std::size_t n = 0U;
    for (std::size_t k = 0U; k < config_.slots; ++k) {
        Slot& s = slots_[k];
        bool any = false;
        for (const RxMessage& rx : s.rx) {
            any = any || (rx.received != 0U);
        }
        for (const auto& per_msg : s.object_age) {
            for (const ObjectAge& age : per_msg) {
                any = any || (age.received != 0U);
            }
        }
        if (!any) {
            continue;
        }
        n += step_slot(k, s.last_tick, now_ns, out + n, capacity - n);
        s.last_tick = s.last_tick + 1U;
    }
    // Heartbeat on the caller's clock: the first cycle, then the first cycle at
    // or after each further 100 ms (missed marks are skipped, never sent in a burst).
    if ((counters_.status_frames == 0U) || (now_ns >= next_status_ns_)) {
        const std::size_t sent = emit_status(out + n, capacity - n);
        if (sent > 0U) {
            next_status_ns_ = (counters_.status_frames == 1U) ? (now_ns + kStatusCycleNs) : (next_status_ns_ + kStatusCycleNs);
            if (next_status_ns_ <= now_ns) {
                next_status_ns_ += ((now_ns - next_status_ns_) / kStatusCycleNs + 1) * kStatusCycleNs;
            }
        }
        n += sent;
    }
    return n;
}

bool EcuCore::objects_stale(Slot& s, std::int64_t now) noexcept {
    bool stale = false;
    if (s.object_count > fsmh::kMaxObjects) {
        // Objects 8..14 cannot arrive: the objects the sync names are missing (one event per outage).
        if (s.count_fault == 0U) {
            s.count_fault = 1U;
            ++counters_.timeouts;
        }
        return true;
    }
    s.count_fault = 0U;
    const std::int64_t cycle_ms[kObjectMsgs] = {std::int64_t{fsmh_can::msg::ObjectPos::kCycleMs},
                                                std::int64_t{fsmh_can::msg::ObjectMotion::kCycleMs},
                                                std::int64_t{fsmh_can::msg::ObjectSize::kCycleMs}};
    for (std::size_t k = 0U; k < s.object_count; ++k) {
        // An object whose position is missing may be valid: its motion and size count as needed.
        bool valid = true;
        for (std::size_t m = 0U; m < kObjectMsgs; ++m) {
            ObjectAge& age = s.object_age[m][k];
            bool missing = false;
            if ((m == kObjectPos) && (config_.mode == EcuMode::lockstep)) {
                // Lockstep: the tick is complete only with this object's position since the previous sync.
                missing = ((static_cast<std::uint32_t>(s.pos_since_sync) >> k) & 1U) == 0U;
            } else if ((m != kObjectPos) && !valid) {
                missing = false;  // an empty slot: its motion and size are not used
            } else {
                missing = (age.received == 0U) || ((now - age.last_rx) > stale_after(cycle_ms[m]));
            }
            if ((m == kObjectPos) && !missing) {
                valid = (s.perception.pos[k].ObjValid != 0U);
            }
            if (missing) {
                stale = true;
                if (age.stale == 0U) {
                    // One timeout event per object message and outage; the message's counter check
                    // starts afresh (frames lost in the outage are the timeout, not counter errors).
                    age.stale = 1U;
                    ++counters_.timeouts;
                    fsmh_can::reset_counter(s.object_counter[m]);
                }
            }
        }
    }
    return stale;
}

std::size_t EcuCore::step_slot(std::size_t slot, std::uint32_t tick, std::int64_t now, Frame* out,
                               std::size_t capacity) noexcept {
    Slot& s = slots_[slot];
    ++counters_.steps;
    std::uint16_t wire = s.pending_wire_faults;
    s.pending_wire_faults = 0U;
    bool stale = objects_stale(s, now);
    for (std::uint8_t m = 0U; m < kEgoMsgs; ++m) {
        RxMessage& rx = s.rx[m];
        if ((rx.received == 0U) || ((now - rx.last_rx) > stale_after(std::int64_t{fsmh_can::msg::EgoLong::kCycleMs}))) {
            stale = true;
            if (rx.stale == 0U) {
                // One timeout event per message and outage; the counter check starts afresh
                // (frames lost in the outage are the timeout, not counter errors).
                rx.stale = 1U;
                ++counters_.timeouts;
                fsmh_can::reset_counter(rx.counter);
            }
        }
    }
    if (stale) {
        wire = static_cast<std::uint16_t>(wire | fsmh_can::wire_fault::kTimeout);
    }
    status_wire_faults_ = static_cast<std::uint16_t>(status_wire_faults_ | wire);
    stepped_ = 1U;
    fsmh::Command cmd{};
    const fsmh::Model model = s.state.model;
    const fsmh::Setup& setup = setups_[static_cast<std::uint8_t>(model) % fsmh::kModelCount];
    if (wire != 0U) {
        // Documented fail-safe: the library's own fail-safe command, controller not stepped.
        ++counters_.failsafe_steps;
        cmd.ax_mps2 = -setup.params.failsafe_decel_mps2;
        cmd.ay_mps2 = fsmh::R(0.0);
        cmd.phase = fsmh::Phase::fault;
        cmd.faults = wire;
    } else {
        s.perception.object_count = s.object_count;  // <= kMaxObjects here (objects_stale)
        const fsmh::Perception in = fsmh_can::perception_from_messages(s.perception);
        cmd = fsmh::step(setup, in, s.state);
    }
    if (cmd.phase == fsmh::Phase::fault) {
        status_failsafe_ = 1U;  // wire fault or a library fault bit: EcuState failsafe in the next status
    }

    // Frames: explanations on change (or at least every 1000 ms), then the command, always, last.
    fsmh_can::CommandMessages m{};
    fsmh_can::command_to_messages(cmd, tick, m);
    Frame frames[kMaxTxPerStep]{};
    const auto u8slot = static_cast<std::uint8_t>(slot);
    (void)fsmh_can::encode(m.pfs, s.tx[0].counter, u8slot, frames[0]);
    (void)fsmh_can::encode(m.cfs, s.tx[1].counter, u8slot, frames[1]);
    (void)fsmh_can::encode(m.pfs_lc, s.tx[2].counter, u8slot, frames[2]);
    (void)fsmh_can::encode(m.cfs_lc, s.tx[3].counter, u8slot, frames[3]);
    (void)fsmh_can::encode(m.lat, s.tx[4].counter, u8slot, frames[4]);
    (void)fsmh_can::encode(m.rule, s.tx[5].counter, u8slot, frames[5]);
    (void)fsmh_can::encode(m.command, s.tx[kMaxTxPerStep - 1U].counter, u8slot, frames[kMaxTxPerStep - 1U]);
    const double dt_ms = static_cast<double>(setup.params.dt_s) * 1000.0;
    const auto refresh_steps = static_cast<std::int32_t>(static_cast<double>(fsmh_can::msg::ExplainPfs::kCycleMs) / dt_ms + 0.5);
    std::size_t n = 0U;
    for (std::size_t k = 0U; k < kMaxTxPerStep; ++k) {
        TxMessage& tx = s.tx[k];
        const bool always = (k == kMaxTxPerStep - 1U);  // the Command
        const bool changed = (tx.sent == 0U) || !fsmh_can::payload_equal(tx.last, frames[k]);
        const bool due = (tx.since_sent + 1) >= refresh_steps;
        if ((always || changed || due) && (n < capacity)) {
            out[n] = frames[k];
            ++n;
            tx.last = frames[k];
            tx.sent = 1U;
            tx.counter = static_cast<std::uint8_t>((tx.counter + 1U) & 0x0FU);
            tx.since_sent = 0;
        } else {
            ++tx.since_sent;
        }
    }
    return n;
}

std::size_t EcuCore::emit_status(Frame* out, std::size_t capacity) noexcept {
    if (capacity == 0U) {
        return 0U;
    }
    using St = fsmh_can::msg::EcuStatus;
    St st{};
    // EcuState and WireFaults cover the interval since the previous status frame.
    if (stepped_ == 0U) {
        st.EcuState = St::kEcuState_init;
    } else {
        st.EcuState = (status_failsafe_ != 0U) ? St::kEcuState_failsafe : St::kEcuState_running;
    }
    st.Mode = (config_.mode == EcuMode::lockstep) ? St::kMode_lockstep : St::kMode_realtime;
    st.WireFaults = static_cast<std::uint8_t>((status_wire_faults_ & fsmh_can::wire_fault::kMask) >> 8U);
    // Totals since init(), each saturating at its signal's maximum.
    st.RxCrcErrors = saturate(counters_.rx_crc_errors, kMaxCrc);
    const std::uint32_t counter_errors = counters_.rx_counter_repeated + counters_.rx_counter_lost;
    const bool wrapped = counter_errors < counters_.rx_counter_repeated;
    st.RxCounterErrors = wrapped ? static_cast<std::uint8_t>(kMaxCounter) : saturate(counter_errors, kMaxCounter);
    st.RxDlcErrors = saturate(counters_.rx_dlc_errors, kMaxDlc);
    st.RxTimeouts = saturate(counters_.timeouts, kMaxTimeouts);
    st.Overruns = saturate(counters_.overruns, kMaxOverruns);
    st.RxUnknownIds = saturate(counters_.rx_unknown_id, kMaxUnknown);
    st.RxWrongDirection = saturate(counters_.rx_wrong_direction, kMaxWrongDirection);
    (void)fsmh_can::encode(st, status_counter_, 0U, out[0]);
    status_counter_ = fsmh_can::next_counter(status_counter_);
    status_wire_faults_ = 0U;
    status_failsafe_ = 0U;
    ++counters_.status_frames;
    return 1U;
}

}  // namespace fsmh_port
