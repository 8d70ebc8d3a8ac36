// fsmh — the "tiny main" of the freestanding link test (tests/freestanding).
//
// Linked with -nostdlib against the freestanding archive of lib/ and can_dbc/
// and nothing but libm (and libgcc's arithmetic helpers): no libstdc++, no C
// library, no start files. A link that needed malloc, free, operator
// new/delete or any exception support would fail with an undefined reference.
//
// A freestanding C++ implementation must provide memcpy, memmove, memset and
// memcmp (GCC may emit calls to them for struct copies); they are defined
// here, byte by byte. _start is the entry point (no crt1.o): it runs one
// prepare() and a few step() calls (FSM, then cc_driver, rss and reg157 through
// AnyState, then a fault) and exits with status 0 when the commands are what the
// models specify, through the Linux exit system call.
#include <cstddef>
#include <cstdint>

#include "fsmh/controllers.hpp"
#include "fsmh/params.hpp"

extern "C" {

void* memcpy(void* dst, const void* src, std::size_t n) noexcept {
    auto* d = static_cast<unsigned char*>(dst);
    const auto* s = static_cast<const unsigned char*>(src);
    for (std::size_t i = 0U; i < n; ++i) {
        d[i] = s[i];
    }
    return dst;
}

void* memmove(void* dst, const void* src, std::size_t n) noexcept {
    auto* d = static_cast<unsigned char*>(dst);
    const auto* s = static_cast<const unsigned char*>(src);
    if (d < s) {
        for (std::size_t i = 0U; i < n; ++i) {
            d[i] = s[i];
        }
    } else {
        for (std::size_t i = n; i > 0U; --i) {
            d[i - 1U] = s[i - 1U];
        }
    }
    return dst;
}

void* memset(void* dst, int c, std::size_t n) noexcept {
    auto* d = static_cast<unsigned char*>(dst);
    for (std::size_t i = 0U; i < n; ++i) {
        d[i] = static_cast<unsigned char>(c);
    }
    return dst;
}

int memcmp(const void* a, const void* b, std::size_t n) noexcept {
    const auto* x = static_cast<const unsigned char*>(a);
    const auto* y = static_cast<const unsigned char*>(b);
    for (std::size_t i = 0U; i < n; ++i) {
        if (x[i] != y[i]) {
            return (x[i] < y[i]) ? -1 : 1;
        }
    }
    return 0;
}

}  // extern "C"

namespace {

[[noreturn]] void sys_exit(long status) noexcept {
#if defined(__x86_64__)
    asm volatile("syscall" : : "a"(231L), "D"(status) : "rcx", "r11", "memory");  // exit_group
#elif defined(__aarch64__)
    register long x0 asm("x0") = status;
    register long x8 asm("x8") = 94L;  // exit_group
    asm volatile("svc 0" : : "r"(x0), "r"(x8) : "memory");
#endif
    for (;;) {
    }
}

long run() noexcept {
    fsmh::Setup setup{};
    if (fsmh::prepare(fsmh::params_paper(), setup).status != fsmh::Status::ok) {
        return 10;
    }
    // A slower lead close ahead in the ego lane: risk perceived at once.
    fsmh::Perception in{};
    in.ego_speed_mps = fsmh::R(25.0);
    in.objects[0].valid = 1U;
    in.objects[0].rel_x_m = fsmh::R(20.0);
    in.objects[0].speed_mps = fsmh::R(10.0);
    in.objects[0].length_m = fsmh::R(4.3);
    in.objects[0].width_m = fsmh::R(1.9);
    in.left_lane_free = 1U;
    in.right_lane_free = 1U;
    fsmh::fsm::State state{};
    fsmh::fsm::reset(state);
    fsmh::Command c = fsmh::fsm::step(setup, in, state);
    if (c.phase != fsmh::Phase::perceiving) {
        return 11;
    }
    for (int i = 0; i < 20; ++i) {
        c = fsmh::fsm::step(setup, in, state);
    }
    if ((c.phase != fsmh::Phase::braking) || !(c.ax_mps2 < fsmh::R(0.0))) {
        return 12;
    }
    // The regulation's reference models through AnyState, on the same scene: bumper gap
    // 20 - 4.3 = 15.7 m, 25 vs 10 m/s, in the ego lane. CC: TTC 15.7/15 = 1.05 <= 2; RSS: 15.7 <
    // d_long(25, 10) = 73.1 and lateral gap -1.9 < 0.8625; Reg157: 1.05 <= 15/12 + 0.45 = 1.7.
    // All perceive at once; after 21 ticks (delays 8, 8, 4 with the paper set's JRC counting)
    // CC and RSS brake at the 0.774 g cap, Reg157 at 6 m/s^2; CC's delay commands -0.4.
    const fsmh::Model refs[] = {fsmh::Model::cc_driver, fsmh::Model::rss, fsmh::Model::reg157};
    const fsmh::real_t first_ax[] = {-setup.params.cc_release_decel_mps2, fsmh::R(0.0), fsmh::R(0.0)};
    const fsmh::real_t last_ax[] = {-setup.params.decel_cap_mps2, -setup.params.decel_cap_mps2,
                                    -setup.params.reg157_decel_mps2};
    for (int m = 0; m < 3; ++m) {
        fsmh::AnyState ref{};
        fsmh::reset(ref, refs[m]);
        c = fsmh::step(setup, in, ref);
        if ((c.phase != fsmh::Phase::perceiving) || (c.ax_mps2 < first_ax[m]) || (c.ax_mps2 > first_ax[m]) ||
            (c.why.rule.branch != fsmh::Branch::unsafe)) {
            return 20 + m;
        }
        for (int i = 0; i < 20; ++i) {
            c = fsmh::step(setup, in, ref);
        }
        if ((c.phase != fsmh::Phase::braking) || (c.ax_mps2 < last_ax[m]) || (c.ax_mps2 > last_ax[m])) {
            return 30 + m;
        }
    }
    // NaN in: the fail-safe.
    in.ego_speed_mps = fsmh::kInf - fsmh::kInf;
    fsmh::AnyState any{};
    fsmh::reset(any, fsmh::Model::fsm_h);
    c = fsmh::step(setup, in, any);
    if ((c.phase != fsmh::Phase::fault) || ((c.faults & fsmh::fault::kEgoNonFinite) == 0U)) {
        return 13;
    }
    return 0;
}

}  // namespace

extern "C" [[noreturn]] __attribute__((force_align_arg_pointer)) void _start() noexcept {
    sys_exit(run());
}
