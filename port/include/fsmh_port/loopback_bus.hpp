// fsmh — in-memory loopback bus: two endpoints joined by two fixed-capacity
// rings, for running the ECU loop and the simulator in one process
// (docs/design.md "The data path": transport = loopback).
//
//   fsmh_port::LoopbackLink<64> link;
//   Bus& sim = link.a();   Bus& ecu = link.b();
//   sim.send(f);           // -> ecu.try_receive(tf) == ok, tf.frame == f
//
// Properties:
// - Capacity (frames per direction) is a template argument; the rings live
//   inside the link object. Nothing allocates, ever.
// - A frame sent on a() is received on b() and vice versa, in send order.
//   Own frames are not received (like SocketCAN without RECV_OWN_MSGS).
// - send() on a full ring returns would_block and drops nothing that was
//   already queued; send_batch() queues as many as fit, reports them in
//   `sent`, and returns would_block if not all fitted.
// - rx_time_ns is always 0 ("unknown", see TimedFrame): results over the
//   loopback are deterministic and independent of any clock.
// - Single-threaded, in-process use only: there is no locking, and
//   wait_until() never sleeps. It returns ok at once if a frame is waiting,
//   otherwise timeout at once (nobody else could send while we wait). A
//   caller that runs both ends from one loop therefore never blocks.
// - The link must outlive every use of its endpoints; it is neither copyable
//   nor movable (the endpoints point into it).
#pragma once

#include <cstddef>
#include <cstdint>

#include "fsmh_can/frame.hpp"
#include "fsmh_port/bus.hpp"

namespace fsmh_port {

namespace detail {

/// Fixed-capacity FIFO of frames (all Capacity slots usable).
template <std::size_t Capacity>
class FrameRing {
    static_assert(Capacity > 0U, "LoopbackLink capacity must be at least one frame");

public:
    bool push(const fsmh_can::Frame& f) noexcept {
        if (count_ == Capacity) {
            return false;
        }
        std::size_t tail = head_ + count_;
        if (tail >= Capacity) {
            tail -= Capacity;
        }
        slots_[tail] = f;
        ++count_;
        return true;
    }
    bool pop(fsmh_can::Frame& f) noexcept {
        if (count_ == 0U) {
            return false;
        }
        f = slots_[head_];
        ++head_;
        if (head_ == Capacity) {
            head_ = 0U;
        }
        --count_;
        return true;
    }
    std::size_t size() const noexcept { return count_; }
    void clear() noexcept {
        head_ = 0U;
        count_ = 0U;
    }

private:
    fsmh_can::Frame slots_[Capacity]{};
    std::size_t head_{0U};
    std::size_t count_{0U};
};

}  // namespace detail

template <std::size_t Capacity>
class LoopbackLink {
public:
    static constexpr std::size_t capacity = Capacity;

    /// One end of the link. Sends into the peer's receive ring.
    class Endpoint final : public Bus {
    public:
        BusStatus send(const fsmh_can::Frame& frame) override {
            if (!tx_->push(frame)) {
                ++tx_full_;
                return BusStatus::would_block;
            }
            ++sent_;
            return BusStatus::ok;
        }
        BusStatus send_batch(const fsmh_can::Frame* frames, std::size_t count, std::size_t& sent) override {
            sent = 0U;
            while (sent < count) {
                if (!tx_->push(frames[sent])) {
                    ++tx_full_;
                    return BusStatus::would_block;
                }
                ++sent;
                ++sent_;
            }
            return BusStatus::ok;
        }
        BusStatus try_receive(TimedFrame& out) override {
            if (!rx_->pop(out.frame)) {
                return BusStatus::would_block;
            }
            out.rx_time_ns = 0;
            ++received_;
            return BusStatus::ok;
        }
        /// Single-threaded: never sleeps (see the file comment).
        BusStatus wait_until(std::int64_t /*deadline_ns*/) override {
            return (rx_->size() != 0U) ? BusStatus::ok : BusStatus::timeout;
        }
        int last_error() const override { return 0; }

        /// Frames waiting to be received on this endpoint.
        std::size_t pending() const noexcept { return rx_->size(); }
        /// Frames successfully queued by this endpoint / taken by it.
        std::uint64_t sent_count() const noexcept { return sent_; }
        std::uint64_t received_count() const noexcept { return received_; }
        /// Sends refused because the peer's ring was full.
        std::uint64_t full_count() const noexcept { return tx_full_; }

        Endpoint(const Endpoint&) = delete;
        Endpoint& operator=(const Endpoint&) = delete;
        ~Endpoint() override = default;

    private:
        friend class LoopbackLink;
        Endpoint(detail::FrameRing<Capacity>* tx, detail::FrameRing<Capacity>* rx) noexcept : tx_(tx), rx_(rx) {}

        detail::FrameRing<Capacity>* tx_;
        detail::FrameRing<Capacity>* rx_;
        std::uint64_t sent_{0U};
        std::uint64_t received_{0U};
        std::uint64_t tx_full_{0U};
    };

    LoopbackLink() noexcept : a_(&a_to_b_, &b_to_a_), b_(&b_to_a_, &a_to_b_) {}
    LoopbackLink(const LoopbackLink&) = delete;
    LoopbackLink& operator=(const LoopbackLink&) = delete;
    LoopbackLink(LoopbackLink&&) = delete;
    LoopbackLink& operator=(LoopbackLink&&) = delete;
    ~LoopbackLink() = default;

    Endpoint& a() noexcept { return a_; }
    Endpoint& b() noexcept { return b_; }

    /// Drop every queued frame in both directions (counters are kept).
    void clear() noexcept {
        a_to_b_.clear();
        b_to_a_.clear();
    }

private:
    detail::FrameRing<Capacity> a_to_b_;
    detail::FrameRing<Capacity> b_to_a_;
    Endpoint a_;
    Endpoint b_;
};

}  // namespace fsmh_port
