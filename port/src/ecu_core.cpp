// fsmh — the ECU core (reactions documented in ecu_core.hpp and docs/design.md).
#include "fsmh_port/ecu_core.hpp"

#include "fsmh_can/mapping.hpp"

namespace fsmh_port {

namespace {

using fsmh_can::DecodeStatus;
using fsmh_can::Frame;
using fsmh_can::MessageKind;

std::uint16_t wire_fault_for(DecodeStatus s) noexcept {
    if (s == DecodeStatus::bad_crc) {
        return fsmh_can::wire_fault::kCrc;
    }
    if (s == DecodeStatus::wrong_dlc) {
        return fsmh_can::wire_fault::kDlc;
    }
    return 0U;
}

std::uint8_t saturate8(std::uint32_t v) noexcept { return (v > 255U) ? std::uint8_t{255U} : static_cast<std::uint8_t>(v); }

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
    status_counter_ = 0U;
    failsafe_active_ = 0U;
    initialised_ = 1U;
    return true;
}

void EcuCore::reject(std::size_t slot, std::uint16_t wire_fault) noexcept {
    if (slot < kMaxSlots) {
        slots_[slot].pending_wire_faults = static_cast<std::uint16_t>(slots_[slot].pending_wire_faults | wire_fault);
    }
}

std::int64_t EcuCore::stale_after(DataMsg msg) const noexcept {
    // Cycle times from the DBC: TargetPos 100 ms, the on-change messages at least every 1000 ms.
    const std::int64_t cycle_ms = (msg == kTargetPos) ? std::int64_t{fsmh_can::msg::TargetPos::kCycleMs}
                                                      : std::int64_t{fsmh_can::msg::EgoLong::kCycleMs};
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
    if (slot >= config_.slots) {
        ++counters_.rx_unknown_id;  // a slot this ECU does not serve
        return 0U;
    }
    Slot& s = slots_[slot];
    std::uint8_t counter = 0U;
    std::uint8_t decoded_slot = 0U;
    DecodeStatus status = DecodeStatus::ok;
    fsmh_can::CounterState* counter_state = nullptr;
    DataMsg data = kDataMsgs;
    fsmh_can::msg::Sync sync{};
    fsmh_can::msg::EgoLong ego_long{};
    fsmh_can::msg::EgoLat ego_lat{};
    fsmh_can::msg::TargetPos target_pos{};
    fsmh_can::msg::TargetMotion target_motion{};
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
        case MessageKind::TargetPos:
            status = fsmh_can::decode(frame, target_pos, counter, decoded_slot);
            data = kTargetPos;
            break;
        case MessageKind::TargetMotion:
            status = fsmh_can::decode(frame, target_motion, counter, decoded_slot);
            data = kTargetMotion;
            break;
        default:
            ++counters_.rx_wrong_direction;
            return 0U;
    }
    if (status != DecodeStatus::ok) {
        if (status == DecodeStatus::bad_crc) {
            ++counters_.rx_crc_errors;
        } else if (status == DecodeStatus::wrong_dlc) {
            ++counters_.rx_dlc_errors;
        } else {
            ++counters_.rx_unknown_id;
        }
        reject(slot, wire_fault_for(status));
        return 0U;
    }
    if (data != kDataMsgs) {
        counter_state = &s.rx[data].counter;
    }
    const fsmh_can::CounterResult cr = fsmh_can::check_counter(*counter_state, counter);
    if (cr == fsmh_can::CounterResult::repeated) {
        ++counters_.rx_counter_repeated;
        reject(slot, fsmh_can::wire_fault::kCounter);
        return 0U;
    }
    if (cr == fsmh_can::CounterResult::skipped) {
        ++counters_.rx_counter_skipped;
        reject(slot, fsmh_can::wire_fault::kCounter);  // frames were lost: flag this step, keep the data
    }
    if (data != kDataMsgs) {
        RxMessage& rx = s.rx[data];
        const std::int64_t now = (config_.mode == EcuMode::lockstep) ? s.sync_ticks : now_ns;
        if ((config_.mode == EcuMode::realtime) && (rx.received != 0U) && (data == kTargetPos)) {
            // Early/late apply to the cyclic message (the others are sent on change),
            // against the ECU's own period: at 100 Hz the simulator sends every 10 ms.
            const auto cycle_ns = static_cast<std::int64_t>(static_cast<double>(config_.params.dt_s) * 1e9);
            const std::int64_t gap = now_ns - rx.last_rx;
            if (gap * 2 < cycle_ns) {
                ++counters_.rx_early;
            } else if (gap * 2 > cycle_ns * 3) {
                ++counters_.rx_late;
            } else {
                // on time
            }
        }
        rx.last_rx = now;
        rx.received = 1U;
        switch (data) {
            case kEgoLong:
                s.ego_long = ego_long;
                break;
            case kEgoLat:
                s.ego_lat = ego_lat;
                break;
            case kTargetPos:
                s.target_pos = target_pos;
                break;
            default:
                s.target_motion = target_motion;
                break;
        }
        return 0U;
    }
    // A sync frame.
    if (sync.CaseStart != 0U) {
        const fsmh::Model model = (sync.Model < fsmh::kModelCount) ? static_cast<fsmh::Model>(sync.Model) : fsmh::Model::fsm_h;
        fsmh::reset(s.state, model);
        s.sync_ticks = 0;
        s.started = 1U;
        // Data received just before the case start belongs to the new case.
        for (RxMessage& rx : s.rx) {
            if (rx.received != 0U) {
                rx.last_rx = 0;
            }
        }
    } else if ((s.has_tick != 0U) && (sync.Tick != s.last_tick + 1U)) {
        ++counters_.sync_out_of_sequence;
    } else {
        // in sequence
    }
    s.last_tick = sync.Tick;
    s.has_tick = 1U;
    if (config_.mode != EcuMode::lockstep) {
        return 0U;  // real time steps on its own clock; the sync only selects the model
    }
    std::size_t n = step_slot(slot, sync.Tick, s.sync_ticks, out, capacity);
    ++s.sync_ticks;
    if (slot == 0U) {
        n += emit_status(out + n, capacity - n);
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
        if (!any) {
            continue;
        }
        n += step_slot(k, s.last_tick, now_ns, out + n, capacity - n);
        s.last_tick = s.last_tick + 1U;
    }
    n += emit_status(out + n, capacity - n);
    return n;
}

std::size_t EcuCore::step_slot(std::size_t slot, std::uint32_t tick, std::int64_t now, Frame* out,
                               std::size_t capacity) noexcept {
    Slot& s = slots_[slot];
    ++counters_.steps;
    std::uint16_t wire = s.pending_wire_faults;
    s.pending_wire_faults = 0U;
    bool stale = false;
    for (std::uint8_t m = 0U; m < kDataMsgs; ++m) {
        const RxMessage& rx = s.rx[m];
        if ((rx.received == 0U) || ((now - rx.last_rx) > stale_after(static_cast<DataMsg>(m)))) {
            stale = true;
        }
    }
    if (stale) {
        ++counters_.timeouts;
        wire = static_cast<std::uint16_t>(wire | fsmh_can::wire_fault::kTimeout);
    }
    s.last_wire_faults = wire;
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
        failsafe_active_ = 1U;
    } else {
        const fsmh::Perception in =
            fsmh_can::perception_from_messages(s.ego_long, s.ego_lat, s.target_pos, s.target_motion);
        cmd = fsmh::step(setup, in, s.state);
        failsafe_active_ = (cmd.phase == fsmh::Phase::fault) ? 1U : 0U;
    }

    // Frames: explanations on change (or at least every 1000 ms), then the command, always, last.
    fsmh_can::msg::Command c{};
    fsmh_can::msg::ExplainPfs pfs{};
    fsmh_can::msg::ExplainCfs cfs{};
    fsmh_can::msg::ExplainPfsLc pfs_lc{};
    fsmh_can::msg::ExplainCfsLc cfs_lc{};
    fsmh_can::msg::ExplainLat lat{};
    fsmh_can::command_to_messages(cmd, tick, c, pfs, cfs, pfs_lc, cfs_lc, lat);
    Frame frames[kMaxTxPerStep]{};
    const auto u8slot = static_cast<std::uint8_t>(slot);
    (void)fsmh_can::encode(pfs, s.tx[0].counter, u8slot, frames[0]);
    (void)fsmh_can::encode(cfs, s.tx[1].counter, u8slot, frames[1]);
    (void)fsmh_can::encode(pfs_lc, s.tx[2].counter, u8slot, frames[2]);
    (void)fsmh_can::encode(cfs_lc, s.tx[3].counter, u8slot, frames[3]);
    (void)fsmh_can::encode(lat, s.tx[4].counter, u8slot, frames[4]);
    (void)fsmh_can::encode(c, s.tx[5].counter, u8slot, frames[5]);
    const double dt_ms = static_cast<double>(setup.params.dt_s) * 1000.0;
    const auto refresh_steps = static_cast<std::int32_t>(static_cast<double>(fsmh_can::msg::ExplainPfs::kCycleMs) / dt_ms + 0.5);
    std::size_t n = 0U;
    for (std::size_t k = 0U; k < kMaxTxPerStep; ++k) {
        TxMessage& tx = s.tx[k];
        const bool always = (k == 5U);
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
    fsmh_can::msg::EcuStatus st{};
    st.EcuState = failsafe_active_ != 0U ? fsmh_can::msg::EcuStatus::kEcuState_failsafe
                                         : fsmh_can::msg::EcuStatus::kEcuState_running;
    st.Mode = (config_.mode == EcuMode::lockstep) ? 0U : 1U;
    std::uint16_t wire = 0U;
    for (std::size_t k = 0U; k < config_.slots; ++k) {
        wire = static_cast<std::uint16_t>(wire | slots_[k].last_wire_faults | slots_[k].pending_wire_faults);
    }
    st.WireFaults = static_cast<std::uint8_t>((wire >> 8U) & 0xFFU);
    st.RxCrcErrors = saturate8(counters_.rx_crc_errors);
    st.RxCounterErrors = saturate8(counters_.rx_counter_repeated + counters_.rx_counter_skipped);
    st.RxDlcErrors = saturate8(counters_.rx_dlc_errors);
    st.RxTimeouts = saturate8(counters_.timeouts);
    st.Overruns = saturate8(counters_.overruns);
    (void)fsmh_can::encode(st, status_counter_, 0U, out[0]);
    status_counter_ = static_cast<std::uint8_t>((status_counter_ + 1U) & 0x0FU);
    return 1U;
}

}  // namespace fsmh_port
