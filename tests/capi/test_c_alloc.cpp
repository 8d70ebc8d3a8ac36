// The C ABI allocates nothing: init, reset and 100,000 steps of every model with every
// allocation function counted (tests/alloc/counting_alloc.cpp: global operator new/delete
// replaced, the C allocator wrapped by the linker in every object, libfsmh_c.a's included).
// No Catch macro inside the armed region (Catch may allocate).
#include <catch2/catch.hpp>

#include <array>
#include <cstdint>

#include "counting_alloc.hpp"
#include "fsmh_c.h"

TEST_CASE("init, reset and 100,000 steps of every model allocate nothing", "[capi]") {
    alignas(64) static std::array<unsigned char, 4096> memory{};
    REQUIRE(fsmh_controller_size() <= memory.size());
    REQUIRE(fsmh_controller_align() <= 64U);
    fsmh_params set{};
    REQUIRE(fsmh_params_paper(&set) == FSMH_OK);
    std::array<std::uint32_t, 6> phases{};
    std::uint32_t bad_status = 0U;
    fsmh_alloc::clear();
    {
        const fsmh_alloc::ArmedScope armed;
        for (std::uint8_t m = 0; m < FSMH_MODEL_COUNT; ++m) {
            fsmh_params p{};
            fsmh_controller* c = nullptr;
            bad_status += (fsmh_params_for_model(&set, m, &p) != FSMH_OK) ? 1U : 0U;
            bad_status += (fsmh_controller_init(memory.data(), memory.size(), m, &p, &c, nullptr) != FSMH_OK) ? 1U : 0U;
            for (std::uint32_t k = 0; k < 100000U / FSMH_MODEL_COUNT; ++k) {
                // a target closing from 60 m to 5 m ahead, repeated; every 1000th tick a NaN speed
                fsmh_perception in{};
                in.ego_speed_mps = (k % 1000U == 999U) ? -1.0 : 30.0;
                in.left_lane_free = 1U;
                in.right_lane_free = 1U;
                in.objects[0].valid = 1U;
                in.objects[0].rel_x_m = 64.3 - static_cast<double>(k % 110U) * 0.5;
                in.objects[0].rel_y_m = 3.5 - static_cast<double>(k % 110U) * 0.03;
                in.objects[0].speed_mps = 15.0;
                in.objects[0].lat_speed_mps = -0.3;
                in.objects[0].length_m = 4.3;
                in.objects[0].width_m = 1.9;
                fsmh_command cmd{};
                bad_status += (fsmh_controller_step(c, &in, &cmd) != FSMH_OK) ? 1U : 0U;
                ++phases[cmd.phase % 6U];
                if (k % 110U == 109U) {
                    bad_status += (fsmh_controller_reset(c) != FSMH_OK) ? 1U : 0U;
                }
            }
        }
    }
    const fsmh_alloc::Counts n = fsmh_alloc::counts();
    CHECK(bad_status == 0U);
    CHECK(n.news == 0U);
    CHECK(n.deletes == 0U);
    CHECK(n.mallocs == 0U);
    CHECK(n.frees == 0U);
    // The loop reached the reactions and the fail-safe, not only nominal ticks.
    CHECK(phases[FSMH_PHASE_NOMINAL] > 0U);
    CHECK(phases[FSMH_PHASE_BRAKING] > 0U);
    CHECK(phases[FSMH_PHASE_EVASIVE] > 0U);
    CHECK(phases[FSMH_PHASE_FAULT] > 0U);
}
