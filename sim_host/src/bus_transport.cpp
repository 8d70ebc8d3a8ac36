// fsmh-sim — codec, loopback and SocketCAN transports (see bus_transport.hpp).
#include "fsmh_sim/bus_transport.hpp"

#include <cstdio>
#include <cstring>

#include "fsmh_can/mapping.hpp"
#include "fsmh_port/clock.hpp"
#include "fsmh_port/ecu_core.hpp"
#include "fsmh_port/ecu_loop.hpp"
#include "fsmh_port/loopback_bus.hpp"
#include "fsmh_port/socketcan_bus.hpp"

namespace fsmh_sim {

const char* transport_name(TransportKind kind) {
    switch (kind) {
        case TransportKind::ideal:
            return "ideal";
        case TransportKind::codec:
            return "codec";
        case TransportKind::loopback:
            return "loopback";
        case TransportKind::socketcan:
            return "socketcan";
    }
    return "?";
}

bool parse_transport(const std::string& text, TransportKind& kind) {
    for (TransportKind k : {TransportKind::ideal, TransportKind::codec, TransportKind::loopback,
                            TransportKind::socketcan}) {
        if (text == transport_name(k)) {
            kind = k;
            return true;
        }
    }
    return false;
}

// ------------------------------------------------------------------ codec --

CodecTransport::CodecTransport(const SimConfig& config, std::size_t slots) : setups_(config), states_(slots) {
    for (auto& st : states_) {
        fsmh::reset(st, fsmh::Model::fsm);
    }
}

void CodecTransport::begin_case(std::size_t slot, fsmh::Model model) { fsmh::reset(states_[slot], model); }

bool CodecTransport::exchange(std::size_t count, const std::uint8_t* active, const std::int32_t* tick,
                              const fsmh::Perception* in, fsmh::Command* out) {
    for (std::size_t k = 0; k < count; ++k) {
        if (active[k] == 0U) {
            continue;
        }
        const fsmh::Perception seen = fsmh_can::quantize(in[k]);
        const fsmh::Command cmd = fsmh::step(setups_[states_[k].model], seen, states_[k]);
        out[k] = fsmh_can::quantize(cmd, static_cast<std::uint32_t>(tick[k]));
    }
    return true;
}

// ---------------------------------------------------------------- SimWire --

SimWire::SimWire(std::size_t slots, std::int32_t rate_hz) : slots_(slots) {
    // On-change messages are refreshed at least every GenMsgCycleTime (1000 ms).
    refresh_ticks_ = static_cast<std::int32_t>(fsmh_can::msg::EgoLong::kCycleMs) * rate_hz / 1000;
    if (refresh_ticks_ < 1) {
        refresh_ticks_ = 1;
    }
}

void SimWire::begin_case(std::size_t slot, fsmh::Model model) {
    slots_[slot].case_start = true;
    slots_[slot].model = model;
}

void SimWire::build(std::size_t count, const std::uint8_t* active, const std::int32_t* tick,
                    const fsmh::Perception* in, std::vector<fsmh_can::Frame>& out) {
    for (std::size_t k = 0; k < count; ++k) {
        if (active[k] == 0U) {
            continue;
        }
        SlotState& s = slots_[k];
        const auto slot = static_cast<std::uint8_t>(k);
        fsmh_can::PerceptionMessages pm{};
        fsmh_can::perception_to_messages(in[k], pm);
        fsmh_can::Frame f{};
        (void)fsmh_can::encode(pm.ego_long, s.ego[0].counter, slot, f);
        send_on_change(s.ego[0], f, s.case_start, s.ego[0].counter, out);
        (void)fsmh_can::encode(pm.ego_lat, s.ego[1].counter, slot, f);
        send_on_change(s.ego[1], f, s.case_start, s.ego[1].counter, out);
        // The objects the sync names (0..count-1): the position every tick, motion and size on
        // change (docs: can_dbc/README.md "The object list").
        for (std::size_t j = 0; j < fsmh::kMaxObjects; ++j) {
            if (j >= pm.object_count) {
                // Not on the wire this tick: when it comes back, its motion and size go again at once.
                s.motion[j].sent = false;
                s.size[j].sent = false;
                continue;
            }
            (void)fsmh_can::encode(pm.pos[j], s.pos_counter, slot, f);
            out.push_back(f);
            s.pos_counter = fsmh_can::next_counter(s.pos_counter);
            (void)fsmh_can::encode(pm.motion[j], s.motion_counter, slot, f);
            send_on_change(s.motion[j], f, s.case_start, s.motion_counter, out);
            (void)fsmh_can::encode(pm.size[j], s.size_counter, slot, f);
            send_on_change(s.size[j], f, s.case_start, s.size_counter, out);
        }
        fsmh_can::msg::Sync sync{};
        sync.Tick = static_cast<std::uint32_t>(tick[k]);
        sync.Model = static_cast<std::uint8_t>(s.model);
        sync.CaseStart = s.case_start ? 1U : 0U;
        sync.ObjectCount = pm.object_count;
        (void)fsmh_can::encode(sync, s.sync_counter, slot, f);
        s.sync_counter = fsmh_can::next_counter(s.sync_counter);
        out.push_back(f);
        s.case_start = false;
        s.expected_tick = static_cast<std::uint32_t>(tick[k]);
        s.answered = false;
    }
}

void SimWire::send_on_change(TxState& tx, const fsmh_can::Frame& frame, bool always, std::uint8_t& counter,
                             std::vector<fsmh_can::Frame>& out) const {
    const bool changed = !tx.sent || !fsmh_can::payload_equal(tx.last, frame);
    const bool due = (tx.since_sent + 1) >= refresh_ticks_;
    if (always || changed || due) {
        out.push_back(frame);
        tx.last = frame;
        tx.sent = true;
        counter = fsmh_can::next_counter(counter);
        tx.since_sent = 0;
    } else {
        ++tx.since_sent;
    }
}

bool SimWire::on_frame(const fsmh_can::Frame& frame, std::string& error) {
    std::uint8_t slot = 0U;
    const fsmh_can::MessageKind kind = fsmh_can::identify(frame.id, slot);
    if (kind == fsmh_can::MessageKind::EcuStatus || kind == fsmh_can::MessageKind::unknown) {
        return true;  // heartbeat (and foreign traffic) is not part of the lockstep answer
    }
    if (slot >= slots_.size()) {
        return true;
    }
    SlotState& s = slots_[slot];
    std::uint8_t counter = 0U;
    std::uint8_t decoded_slot = 0U;
    fsmh_can::DecodeStatus st = fsmh_can::DecodeStatus::ok;
    int rx_index = -1;
    switch (kind) {
        case fsmh_can::MessageKind::ExplainPfs:
            st = fsmh_can::decode(frame, s.rx.pfs, counter, decoded_slot);
            rx_index = 0;
            break;
        case fsmh_can::MessageKind::ExplainCfs:
            st = fsmh_can::decode(frame, s.rx.cfs, counter, decoded_slot);
            rx_index = 1;
            break;
        case fsmh_can::MessageKind::ExplainPfsLc:
            st = fsmh_can::decode(frame, s.rx.pfs_lc, counter, decoded_slot);
            rx_index = 2;
            break;
        case fsmh_can::MessageKind::ExplainCfsLc:
            st = fsmh_can::decode(frame, s.rx.cfs_lc, counter, decoded_slot);
            rx_index = 3;
            break;
        case fsmh_can::MessageKind::ExplainLat:
            st = fsmh_can::decode(frame, s.rx.lat, counter, decoded_slot);
            rx_index = 4;
            break;
        case fsmh_can::MessageKind::ExplainRule:
            st = fsmh_can::decode(frame, s.rx.rule, counter, decoded_slot);
            rx_index = 5;
            break;
        case fsmh_can::MessageKind::Command:
            st = fsmh_can::decode(frame, s.rx.command, counter, decoded_slot);
            rx_index = 6;
            break;
        default:
            return true;  // our own direction echoed by another node: ignore
    }
    if (st != fsmh_can::DecodeStatus::ok) {
        error = std::string("ECU frame 0x") + std::to_string(frame.id) + " rejected: " +
                fsmh_can::decode_status_name(st);
        return false;
    }
    const fsmh_can::CounterResult cr = fsmh_can::check_counter(s.rx_counter[rx_index], counter);
    if (cr == fsmh_can::CounterResult::repeated || cr == fsmh_can::CounterResult::skipped) {
        error = "ECU frames lost or repeated (alive counter of id " + std::to_string(frame.id) + ")";
        return false;
    }
    if (kind == fsmh_can::MessageKind::Command) {
        if (s.rx.command.TickEcho != (s.expected_tick & 31U)) {
            error = "ECU answered tick " + std::to_string(s.rx.command.TickEcho) + " (mod 32) for slot " +
                    std::to_string(slot) + ", expected " + std::to_string(s.expected_tick & 31U);
            return false;
        }
        s.answered = true;
    }
    return true;
}

bool SimWire::complete(std::size_t count, const std::uint8_t* active) const {
    for (std::size_t k = 0; k < count; ++k) {
        if (active[k] != 0U && !slots_[k].answered) {
            return false;
        }
    }
    return true;
}

fsmh::Command SimWire::command(std::size_t slot) const {
    const SlotState& s = slots_[slot];
    return fsmh_can::command_from_messages(s.rx);
}

void SimWire::commands(std::size_t count, const std::uint8_t* active, fsmh::Command* out) const {
    for (std::size_t k = 0; k < count; ++k) {
        if (active[k] != 0U) {
            out[k] = command(k);
        }
    }
}

namespace {
/// A transport's finish(): closes its candump log if one is open. False when closing fails, with
/// `error` set and said on stderr (the transports' destructors call this and cannot report it).
bool close_log(fsmh_port::CandumpWriter& log, std::string& error) {
    if (!log.is_open()) {
        return true;
    }
    std::string err;
    if (!log.close(err)) {
        error = err;
        std::fprintf(stderr, "fsmh-sim: %s\n", err.c_str());
        return false;
    }
    return true;
}
}  // namespace

// --------------------------------------------------------------- loopback --

namespace {
constexpr std::size_t kLoopbackCapacity = 4096U;

fsmh_port::EcuConfig ecu_config_for(const SimConfig& config, std::size_t slots) {
    fsmh_port::EcuConfig ec;
    // The set's parameters with the scenario's risk rule; the ECU applies the per-model counting itself.
    ec.params = params_for_set(config);
    ec.slots = static_cast<std::uint8_t>(slots);
    ec.mode = fsmh_port::EcuMode::lockstep;
    return ec;
}
}  // namespace

struct LoopbackTransport::Impl {
    explicit Impl(const SimConfig& config, std::size_t n_slots)
        : wire(n_slots, config.rate_hz), loop(link.b(), core), slots(n_slots) {
        const char* bad = "";
        core_ok = core.init(ecu_config_for(config, n_slots), bad);
        dt_us = 1000000 / config.rate_hz;
    }
    fsmh_port::LoopbackLink<kLoopbackCapacity> link;
    fsmh_port::EcuCore core;
    SimWire wire;
    fsmh_port::EcuLoop loop;
    fsmh_port::CandumpWriter log;
    std::vector<fsmh_can::Frame> frames;
    std::size_t slots;
    bool core_ok = false;
    std::int64_t batch = 0;
    std::int64_t dt_us = 100000;
};

LoopbackTransport::LoopbackTransport(const SimConfig& config, std::size_t slots, const std::string& log_path)
    : impl_(std::make_unique<Impl>(config, slots)) {
    if (!impl_->core_ok) {
        error_ = "loopback ECU: invalid configuration";
    }
    if (!log_path.empty() && !impl_->log.open(log_path, error_)) {
        return;
    }
}

LoopbackTransport::~LoopbackTransport() { (void)finish(); }

bool LoopbackTransport::finish() { return !impl_ || close_log(impl_->log, error_); }

std::size_t LoopbackTransport::slots() const { return impl_->slots; }

void LoopbackTransport::begin_case(std::size_t slot, fsmh::Model model) { impl_->wire.begin_case(slot, model); }

bool LoopbackTransport::exchange(std::size_t count, const std::uint8_t* active, const std::int32_t* tick,
                                 const fsmh::Perception* in, fsmh::Command* out) {
    Impl& im = *impl_;
    if (!error_.empty()) {
        return false;
    }
    im.frames.clear();
    im.wire.build(count, active, tick, in, im.frames);
    const std::int64_t t_us = im.batch * im.dt_us;  // deterministic log time: lockstep batches
    ++im.batch;
    std::size_t sent = 0U;
    if (im.link.a().send_batch(im.frames.data(), im.frames.size(), sent) != fsmh_port::BusStatus::ok ||
        sent != im.frames.size()) {
        error_ = "loopback bus full";
        return false;
    }
    if (im.log.is_open()) {
        for (const auto& f : im.frames) {
            (void)im.log.write(t_us, "vcan0", f);
        }
    }
    bool failed = false;
    (void)im.loop.poll(0, failed);
    if (failed) {
        error_ = "loopback ECU loop failed";
        return false;
    }
    fsmh_port::TimedFrame tf{};
    while (im.link.a().try_receive(tf) == fsmh_port::BusStatus::ok) {
        if (im.log.is_open()) {
            (void)im.log.write(t_us, "vcan0", tf.frame);
        }
        if (!im.wire.on_frame(tf.frame, error_)) {
            return false;
        }
    }
    if (!im.wire.complete(count, active)) {
        error_ = "loopback ECU did not answer every slot";
        return false;
    }
    im.wire.commands(count, active, out);
    return true;
}

// -------------------------------------------------------------- socketcan --

struct SocketCanTransport::Impl {
    Impl(const SimConfig& config, std::size_t n_slots) : wire(n_slots, config.rate_hz), slots(n_slots) {}
    fsmh_port::SocketCanBus bus;
    SimWire wire;
    fsmh_port::CandumpWriter log;
    std::vector<fsmh_can::Frame> frames;
    std::string iface;
    std::size_t slots;
};

SocketCanTransport::SocketCanTransport(const SimConfig& config, std::size_t slots, const std::string& iface,
                                       const std::string& log_path)
    : impl_(std::make_unique<Impl>(config, slots)) {
    impl_->iface = iface;
    // The ECU's answers: 0x200..0x2FF (command and explanations, 16 slots each) and the status 0x300.
    const fsmh_port::SocketCanBus::Filter filters[2] = {{0x200U, 0x700U}, {0x300U, 0x7FFU}};
    if (!impl_->bus.open(iface.c_str(), filters, 2U, error_)) {
        return;
    }
    // This thread runs the lockstep exchange: SCHED_BATCH, so the ECU's answers do not
    // wake it frame by frame (fsmh_port::try_batch_scheduling; refused: just slower).
    int sched_err = 0;
    (void)fsmh_port::try_batch_scheduling(sched_err);
    if (!log_path.empty()) {
        (void)impl_->log.open(log_path, error_);
    }
}

SocketCanTransport::~SocketCanTransport() { (void)finish(); }

bool SocketCanTransport::finish() { return !impl_ || close_log(impl_->log, error_); }

std::size_t SocketCanTransport::slots() const { return impl_->slots; }

void SocketCanTransport::begin_case(std::size_t slot, fsmh::Model model) { impl_->wire.begin_case(slot, model); }

bool SocketCanTransport::exchange(std::size_t count, const std::uint8_t* active, const std::int32_t* tick,
                                  const fsmh::Perception* in, fsmh::Command* out) {
    Impl& im = *impl_;
    if (!error_.empty()) {
        return false;
    }
    im.frames.clear();
    im.wire.build(count, active, tick, in, im.frames);
    std::size_t done = 0U;
    // The 2 s deadline of one lockstep answer is read from the clock only when it is
    // needed (a refused send, a second wait): every clock call is a system call inside
    // User-Mode Linux, and the ordinary tick needs none (sendmmsg, ppoll, recvmmsg).
    constexpr std::int64_t kAnswerTimeoutNs = 2000000000;
    std::int64_t deadline = 0;
    const auto deadline_ns = [&deadline]() {
        if (deadline == 0) {
            deadline = fsmh_port::monotonic_ns() + kAnswerTimeoutNs;
        }
        return deadline;
    };
    // The exchange's failures, each one line in error_.
    const auto bus_failed = [&](const char* doing) {
        error_ = std::string(doing) + " on " + im.iface + ": " + std::strerror(im.bus.last_error());
        return false;
    };
    const auto no_answer = [&]() {
        char text[160];
        (void)std::snprintf(text, sizeof(text), "no answer from fsmh-ecu on %s within 2 s (is it running with --lockstep?)",
                            im.iface.c_str());
        error_ = text;
        return false;
    };
    while (done < im.frames.size()) {
        std::size_t sent = 0U;
        const fsmh_port::BusStatus s = im.bus.send_batch(im.frames.data() + done, im.frames.size() - done, sent);
        done += sent;
        if (s == fsmh_port::BusStatus::error || (sent == 0U && fsmh_port::monotonic_ns() > deadline_ns())) {
            return bus_failed("cannot send");
        }
    }
    if (im.log.is_open()) {
        const std::int64_t t_us = fsmh_port::realtime_ns() / 1000;
        for (const auto& f : im.frames) {
            (void)im.log.write(t_us, im.iface.c_str(), f);
        }
    }
    bool waited = false;
    while (!im.wire.complete(count, active)) {
        if (!waited) {
            // Block first: the ECU cannot have answered before it ran (each system
            // call is expensive inside User-Mode Linux); no clock read for this wait.
            waited = true;
            const fsmh_port::BusStatus w =
                (deadline == 0) ? im.bus.wait_for_ns(kAnswerTimeoutNs) : im.bus.wait_until(deadline);
            if (w == fsmh_port::BusStatus::error) {
                return bus_failed("cannot receive");
            }
            if (w == fsmh_port::BusStatus::timeout) {
                return no_answer();
            }
        }
        fsmh_port::TimedFrame tf{};
        const fsmh_port::BusStatus s = im.bus.try_receive(tf);
        if (s == fsmh_port::BusStatus::ok) {
            if (im.log.is_open()) {
                (void)im.log.write(tf, im.iface.c_str());
            }
            if (!im.wire.on_frame(tf.frame, error_)) {
                return false;
            }
            continue;
        }
        if (s == fsmh_port::BusStatus::error) {
            return bus_failed("cannot receive");
        }
        if (fsmh_port::monotonic_ns() > deadline_ns() ||
            im.bus.wait_until(deadline_ns()) == fsmh_port::BusStatus::error) {
            return no_answer();
        }
    }
    im.wire.commands(count, active, out);
    return true;
}

TransportFactory make_transport_factory(TransportKind kind, std::size_t slots, const std::string& iface,
                                        const std::string& log_path) {
    return [=](const SimConfig& config) -> std::unique_ptr<Transport> {
        switch (kind) {
            case TransportKind::ideal:
                return std::make_unique<IdealTransport>(config, slots);
            case TransportKind::codec:
                return std::make_unique<CodecTransport>(config, slots);
            case TransportKind::loopback:
                return std::make_unique<LoopbackTransport>(config, slots, log_path);
            case TransportKind::socketcan:
                return std::make_unique<SocketCanTransport>(config, slots, iface, log_path);
        }
        return nullptr;
    };
}

}  // namespace fsmh_sim
