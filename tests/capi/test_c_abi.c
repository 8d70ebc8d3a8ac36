/* fsmh — the C ABI from C (c_api/include/fsmh_c.h).
 *
 * Compiled as C, twice: as C99 (the header's static asserts are off; the layout is checked here
 * at run time against the documented table) and as C11 (the header's _Static_asserts are on
 * too); linked by the C compiler, without the C++ runtime, against the static and the shared
 * library. Expected values come from fsmh_c.h's layout table, lib/'s documented parameter
 * table and hand calculation, never from running the library.
 *
 * usage: test_c_abi EXPECTED_VERSION   (the project version, e.g. 0.1.0)
 * Prints one line per failed check and a summary; exit 0 when every check passed.
 */
#ifdef __cplusplus
#error "test_c_abi.c must be compiled as C"
#endif
#define _POSIX_C_SOURCE 200112L /* posix_memalign in C99 */

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fsmh_c.h"

static int g_checks = 0;
static int g_failures = 0;

static void check(int ok, const char* what, int line) {
    ++g_checks;
    if (!ok) {
        ++g_failures;
        printf("FAIL line %d: %s\n", line, what);
    }
}
#define CHECK(cond) check((cond) ? 1 : 0, #cond, __LINE__)

/* Values the library holds in its scalar: exact with double (fsmh_scalar_bits() 64), within float
 * rounding with the float32 build (32). */
static double g_rel_tol = 0.0;
static int near(double a, double b, double abs_tol) { return fabs(a - b) <= abs_tol + g_rel_tol * fabs(b); }
static int same(double a, double b) { return near(a, b, 0.0); }

/* ------------------------------------------------------------------ layout */

struct field_offset {
    const char* name;
    size_t got;
    size_t want;
};

static void check_layouts(void) {
    /* The table of fsmh_c.h "Layouts". */
    const struct field_offset offsets[] = {
        {"object.rel_x_m", offsetof(fsmh_object, rel_x_m), 0},
        {"object.rel_y_m", offsetof(fsmh_object, rel_y_m), 8},
        {"object.speed_mps", offsetof(fsmh_object, speed_mps), 16},
        {"object.lat_speed_mps", offsetof(fsmh_object, lat_speed_mps), 24},
        {"object.length_m", offsetof(fsmh_object, length_m), 32},
        {"object.width_m", offsetof(fsmh_object, width_m), 40},
        {"object.valid", offsetof(fsmh_object, valid), 48},
        {"object.reserved", offsetof(fsmh_object, reserved), 49},
        {"perception.ego_speed_mps", offsetof(fsmh_perception, ego_speed_mps), 0},
        {"perception.ego_accel_mps2", offsetof(fsmh_perception, ego_accel_mps2), 8},
        {"perception.ego_lat_pos_m", offsetof(fsmh_perception, ego_lat_pos_m), 16},
        {"perception.ego_lat_speed_mps", offsetof(fsmh_perception, ego_lat_speed_mps), 24},
        {"perception.objects", offsetof(fsmh_perception, objects), 32},
        {"perception.objects[1]", offsetof(fsmh_perception, objects) + sizeof(fsmh_object), 88},
        {"perception.left_lane_free", offsetof(fsmh_perception, left_lane_free), 480},
        {"perception.right_lane_free", offsetof(fsmh_perception, right_lane_free), 481},
        {"perception.reserved", offsetof(fsmh_perception, reserved), 482},
        {"metric.value", offsetof(fsmh_metric, value), 0},
        {"metric.dist_m", offsetof(fsmh_metric, dist_m), 8},
        {"metric.safe_dist_m", offsetof(fsmh_metric, safe_dist_m), 16},
        {"metric.unsafe_dist_m", offsetof(fsmh_metric, unsafe_dist_m), 24},
        {"metric.branch", offsetof(fsmh_metric, branch), 32},
        {"metric.reserved", offsetof(fsmh_metric, reserved), 33},
        {"rule.value", offsetof(fsmh_rule_check, value), 0},
        {"rule.threshold", offsetof(fsmh_rule_check, threshold), 8},
        {"rule.quantity", offsetof(fsmh_rule_check, quantity), 16},
        {"rule.branch", offsetof(fsmh_rule_check, branch), 17},
        {"rule.large_ttc", offsetof(fsmh_rule_check, large_ttc), 18},
        {"rule.reserved0", offsetof(fsmh_rule_check, reserved0), 19},
        {"rule.reserved1", offsetof(fsmh_rule_check, reserved1), 20},
        {"why.pfs", offsetof(fsmh_explanation, pfs), 0},
        {"why.cfs", offsetof(fsmh_explanation, cfs), 40},
        {"why.pfs_lc", offsetof(fsmh_explanation, pfs_lc), 80},
        {"why.cfs_lc", offsetof(fsmh_explanation, cfs_lc), 120},
        {"why.rule", offsetof(fsmh_explanation, rule), 160},
        {"why.lat_remaining_m", offsetof(fsmh_explanation, lat_remaining_m), 184},
        {"why.lat_stop_comf_m", offsetof(fsmh_explanation, lat_stop_comf_m), 192},
        {"why.lat_stop_evasive_m", offsetof(fsmh_explanation, lat_stop_evasive_m), 200},
        {"why.brake_demand_mps2", offsetof(fsmh_explanation, brake_demand_mps2), 208},
        {"why.ticks_left", offsetof(fsmh_explanation, ticks_left), 216},
        {"why.escape_sign", offsetof(fsmh_explanation, escape_sign), 220},
        {"why.escape_blocked", offsetof(fsmh_explanation, escape_blocked), 221},
        {"why.overlap", offsetof(fsmh_explanation, overlap), 222},
        {"why.reacted", offsetof(fsmh_explanation, reacted), 223},
        {"why.pfs_object", offsetof(fsmh_explanation, pfs_object), 224},
        {"why.cfs_object", offsetof(fsmh_explanation, cfs_object), 225},
        {"why.lat_object", offsetof(fsmh_explanation, lat_object), 226},
        {"why.rule_object", offsetof(fsmh_explanation, rule_object), 227},
        {"why.blocking_object", offsetof(fsmh_explanation, blocking_object), 228},
        {"why.brake_committed", offsetof(fsmh_explanation, brake_committed), 229},
        {"why.reserved", offsetof(fsmh_explanation, reserved), 230},
        {"command.ax_mps2", offsetof(fsmh_command, ax_mps2), 0},
        {"command.ay_mps2", offsetof(fsmh_command, ay_mps2), 8},
        {"command.why", offsetof(fsmh_command, why), 16},
        {"command.faults", offsetof(fsmh_command, faults), 248},
        {"command.phase", offsetof(fsmh_command, phase), 250},
        {"command.reserved0", offsetof(fsmh_command, reserved0), 251},
        {"command.reserved1", offsetof(fsmh_command, reserved1), 252},
        {"params.dt_s", offsetof(fsmh_params, dt_s), 0},
        {"params.b_comf_mps2", offsetof(fsmh_params, b_comf_mps2), 40},
        {"params.reg157_ttc_margin_s", offsetof(fsmh_params, reg157_ttc_margin_s), 280},
        {"params.tau_counting", offsetof(fsmh_params, tau_counting), 288},
        {"params.lane_check_counting", offsetof(fsmh_params, lane_check_counting), 289},
        {"params.fsm_h_brake_rise_limited", offsetof(fsmh_params, fsm_h_brake_rise_limited), 290},
        {"params.lat_gate_relative", offsetof(fsmh_params, lat_gate_relative), 291},
        {"params.lat_completion_latched", offsetof(fsmh_params, lat_completion_latched), 292},
        {"params.escape_side_if_centred", offsetof(fsmh_params, escape_side_if_centred), 293},
        {"params.risk_rule", offsetof(fsmh_params, risk_rule), 294},
        {"params.lat_jerk_limited", offsetof(fsmh_params, lat_jerk_limited), 295},
    };
    size_t k;
    for (k = 0; k < sizeof(offsets) / sizeof(offsets[0]); ++k) {
        if (offsets[k].got != offsets[k].want) {
            printf("FAIL layout: %s at %u, documented %u\n", offsets[k].name, (unsigned)offsets[k].got,
                   (unsigned)offsets[k].want);
            ++g_failures;
        }
        ++g_checks;
    }
    CHECK(sizeof(fsmh_object) == 56);
    CHECK(sizeof(fsmh_perception) == 488);
    CHECK(sizeof(fsmh_metric) == 40);
    CHECK(sizeof(fsmh_rule_check) == 24);
    CHECK(sizeof(fsmh_explanation) == 232);
    CHECK(sizeof(fsmh_command) == 256);
    CHECK(sizeof(fsmh_params) == 296);
    CHECK(sizeof(fsmh_status) == 4 && sizeof(fsmh_model) == 1);
}

/* --------------------------------------------------------------- versions */

static void check_versions(const char* expected) {
    unsigned major = 0, minor = 0, patch = 0;
    CHECK(fsmh_abi_version() == FSMH_C_ABI_VERSION);
    CHECK(FSMH_C_ABI_VERSION == 1);
    CHECK(strcmp(fsmh_version_string(), expected) == 0);
    CHECK(sscanf(expected, "%u.%u.%u", &major, &minor, &patch) == 3);
    CHECK(fsmh_version() == ((major << 16) | (minor << 8) | patch));
    CHECK(fsmh_scalar_bits() == 64 || fsmh_scalar_bits() == 32);
    CHECK(strcmp(fsmh_model_name(FSMH_MODEL_FSM_H), "fsm-h") == 0);
    CHECK(strcmp(fsmh_model_name(FSMH_MODEL_REG157), "reg157") == 0);
    CHECK(strcmp(fsmh_model_name(6), "unknown") == 0);
    CHECK(strcmp(fsmh_status_text(FSMH_E_ALIGN), "memory block misaligned (fsmh_controller_align)") == 0);
    CHECK(strcmp(fsmh_status_text(99), "unknown status") == 0);
}

/* ------------------------------------------------------------- parameters */

/* Every real field of fsmh_params, by name and offset: NaN in exactly that field must be the
 * field validation names (so the adapter maps each C field onto the C++ field of that name). */
#define FIELD(f) {#f, offsetof(fsmh_params, f)}
static const struct {
    const char* name;
    size_t offset;
} kRealFields[] = {
    FIELD(dt_s), FIELD(tau_s), FIELD(tau_check_lane_s), FIELD(d_margin_m), FIELD(pfs_gap_margin_m),
    FIELD(b_comf_mps2), FIELD(b_max_mps2), FIELD(b_lead_max_mps2), FIELD(fsm_demand_b_max_mps2),
    FIELD(decel_rise_limit_mps3), FIELD(decel_cap_mps2), FIELD(a_y_comf_mps2), FIELD(a_y_evasive_mps2),
    FIELD(lat_jerk_mps3), FIELD(lane_width_m), FIELD(lat_clearance_m), FIELD(lat_stop_speed_mps),
    FIELD(ego_length_m), FIELD(ego_width_m), FIELD(gate_time_margin_s), FIELD(failsafe_decel_mps2),
    FIELD(corridor_margin_lat_m), FIELD(corridor_margin_lon_m), FIELD(cc_reaction_time_s),
    FIELD(cc_release_decel_mps2), FIELD(cc_critical_ttc_s), FIELD(rss_response_time_s), FIELD(rss_accel_max_mps2),
    FIELD(rss_brake_min_mps2), FIELD(rss_lead_brake_max_mps2), FIELD(rss_lat_accel_max_mps2),
    FIELD(rss_lat_margin_m), FIELD(reg157_reaction_time_s), FIELD(reg157_decel_mps2), FIELD(reg157_lat_safe_dist_m),
    FIELD(reg157_ttc_margin_s),
};
#undef FIELD

static void check_params(void) {
    fsmh_params jrc;
    fsmh_params paper;
    fsmh_params p;
    const char* bad = NULL;
    size_t k;
    CHECK(fsmh_params_jrc(&jrc) == FSMH_OK);
    CHECK(fsmh_params_paper(&paper) == FSMH_OK);
    CHECK(fsmh_params_jrc(NULL) == FSMH_E_NULL);
    /* lib/include/fsmh/params.hpp's table and params_jrc()/params_paper() */
    CHECK(same(jrc.dt_s, 0.1) && same(jrc.tau_s, 0.75) && same(jrc.tau_check_lane_s, 0.5));
    CHECK(jrc.b_comf_mps2 == 4.0 && jrc.b_max_mps2 == 6.0 && jrc.b_lead_max_mps2 == 7.0);
    CHECK(jrc.fsm_demand_b_max_mps2 == 6.0 && same(paper.fsm_demand_b_max_mps2, 0.774 * 9.81));
    CHECK(same(jrc.decel_rise_limit_mps3, 12.65) && same(jrc.decel_cap_mps2, 0.774 * 9.81));
    CHECK(jrc.a_y_comf_mps2 == 3.0 && jrc.a_y_evasive_mps2 == 5.0 && same(jrc.lat_clearance_m, 2.2));
    CHECK(jrc.tau_counting == FSMH_COUNTING_JRC_FLOAT && jrc.lane_check_counting == FSMH_COUNTING_EXACT);
    CHECK(jrc.escape_side_if_centred == 1 && jrc.lat_completion_latched == 1 && jrc.risk_rule == FSMH_RISK_CUT_IN);
    CHECK(same(jrc.reg157_reaction_time_s, 0.35) && jrc.failsafe_decel_mps2 == 4.0);
    CHECK(fsmh_params_check(&jrc, &bad) == FSMH_OK && bad != NULL && bad[0] == '\0');
    CHECK(fsmh_params_check(&paper, NULL) == FSMH_OK);
    CHECK(fsmh_params_check(NULL, &bad) == FSMH_E_NULL);

    /* FSM-LC and FSM-H count their delays exactly; FSM keeps the set's JRC counting. */
    CHECK(fsmh_params_for_model(&paper, FSMH_MODEL_FSM_H, &p) == FSMH_OK && p.tau_counting == FSMH_COUNTING_EXACT);
    CHECK(p.fsm_demand_b_max_mps2 == paper.fsm_demand_b_max_mps2);
    CHECK(fsmh_params_for_model(&paper, FSMH_MODEL_FSM, &p) == FSMH_OK && p.tau_counting == FSMH_COUNTING_JRC_FLOAT);
    CHECK(fsmh_params_for_model(&paper, 7, &p) == FSMH_E_MODEL);
    p = paper;
    CHECK(fsmh_params_for_model(&p, FSMH_MODEL_FSM_LC, &p) == FSMH_OK && p.tau_counting == FSMH_COUNTING_EXACT);

    for (k = 0; k < sizeof(kRealFields) / sizeof(kRealFields[0]); ++k) {
        p = jrc;
        *(double*)((char*)&p + kRealFields[k].offset) = nan("");
        bad = NULL;
        if (fsmh_params_check(&p, &bad) != FSMH_E_PARAMS || bad == NULL || strcmp(bad, kRealFields[k].name) != 0) {
            printf("FAIL params: NaN in %s named '%s'\n", kRealFields[k].name, bad ? bad : "(null)");
            ++g_failures;
        }
        ++g_checks;
    }
    CHECK(sizeof(kRealFields) / sizeof(kRealFields[0]) == 36);

    /* Cross-field and enumerated rules (params.hpp: b_comf < b_max; enums). */
    p = jrc;
    p.b_comf_mps2 = 6.5;
    CHECK(fsmh_params_check(&p, &bad) == FSMH_E_PARAMS && strcmp(bad, "b_comf_mps2") == 0);
    p = jrc;
    p.tau_counting = 2;
    CHECK(fsmh_params_check(&p, &bad) == FSMH_E_PARAMS && strcmp(bad, "tau_counting") == 0);
    p = jrc;
    p.escape_side_if_centred = 0;
    CHECK(fsmh_params_check(&p, &bad) == FSMH_E_PARAMS && strcmp(bad, "escape_side_if_centred") == 0);
    p = jrc;
    p.risk_rule = 2;
    CHECK(fsmh_params_check(&p, &bad) == FSMH_E_PARAMS && strcmp(bad, "risk_rule") == 0);
    p = jrc;
    p.dt_s = 0.0;
    CHECK(fsmh_params_check(&p, &bad) == FSMH_E_PARAMS && strcmp(bad, "dt_s") == 0);
}

/* ------------------------------------------------------------ controllers */

/* The caller's memory: a block of fsmh_controller_size() bytes (plus `extra`) at the alignment. */
static void* aligned_block(size_t extra) {
    void* p = NULL;
    if (posix_memalign(&p, fsmh_controller_align(), fsmh_controller_size() + extra) != 0) {
        printf("posix_memalign failed\n");
        exit(2);
    }
    return p;
}

static fsmh_perception clear_road(double ego_speed_mps) {
    fsmh_perception in;
    memset(&in, 0, sizeof in);
    in.ego_speed_mps = ego_speed_mps;
    in.left_lane_free = 1;
    in.right_lane_free = 1;
    return in;
}

/* A stopped-ish car 5.7 m ahead (bumper gap: 10 - (4.3 + 4.3)/2) in the ego lane, 20 m/s slower. */
static fsmh_perception close_slow_target(void) {
    fsmh_perception in = clear_road(30.0);
    in.objects[0].valid = 1;
    in.objects[0].rel_x_m = 10.0;
    in.objects[0].speed_mps = 10.0;
    in.objects[0].length_m = 4.3;
    in.objects[0].width_m = 1.9;
    return in;
}

static void check_init_errors(void) {
    fsmh_params p;
    fsmh_controller* c = (fsmh_controller*)1;
    const char* bad = NULL;
    const size_t size = fsmh_controller_size();
    const size_t align = fsmh_controller_align();
    unsigned char* block = (unsigned char*)aligned_block(align);
    fsmh_command cmd;
    fsmh_perception in = clear_road(20.0);

    CHECK(size > 0 && align >= 8 && (align & (align - 1)) == 0);
    fsmh_params_paper(&p);
    CHECK(fsmh_controller_init(NULL, size, FSMH_MODEL_FSM, &p, &c, &bad) == FSMH_E_NULL && c == NULL);
    CHECK(fsmh_controller_init(block, size, FSMH_MODEL_FSM, NULL, &c, &bad) == FSMH_E_NULL);
    CHECK(fsmh_controller_init(block, size, FSMH_MODEL_FSM, &p, NULL, &bad) == FSMH_E_NULL);
    CHECK(fsmh_controller_init(block, size - 1, FSMH_MODEL_FSM, &p, &c, &bad) == FSMH_E_SIZE && c == NULL);
    CHECK(fsmh_controller_init(block + 1, size, FSMH_MODEL_FSM, &p, &c, &bad) == FSMH_E_ALIGN);
    CHECK(fsmh_controller_init(block, size, 6, &p, &c, &bad) == FSMH_E_MODEL && c == NULL);
    /* the block holds no controller after a failed init */
    CHECK(fsmh_controller_step((fsmh_controller*)(void*)block, &in, &cmd) == FSMH_E_HANDLE);
    p.b_comf_mps2 = 7.0; /* b_comf >= b_max = 6 */
    CHECK(fsmh_controller_init(block, size, FSMH_MODEL_FSM, &p, &c, &bad) == FSMH_E_PARAMS);
    CHECK(c == NULL && bad != NULL && strcmp(bad, "b_comf_mps2") == 0);

    /* A step on memory that is not a controller: the library's fail-safe for an unusable Setup
     * (a_x = -4 m/s^2 fixed, a_y = 0, phase fault, the params bit), and an error status. */
    memset(block, 0, size);
    memset(&cmd, 0x55, sizeof cmd);
    CHECK(fsmh_controller_step((fsmh_controller*)(void*)block, &in, &cmd) == FSMH_E_HANDLE);
    CHECK(cmd.ax_mps2 == -4.0 && cmd.ay_mps2 == 0.0 && cmd.phase == FSMH_PHASE_FAULT);
    CHECK((cmd.faults & FSMH_FAULT_PARAMS) != 0);
    CHECK(fsmh_controller_step(NULL, &in, &cmd) == FSMH_E_NULL && cmd.phase == FSMH_PHASE_FAULT);
    CHECK(fsmh_controller_step(NULL, &in, NULL) == FSMH_E_NULL);
    CHECK(fsmh_controller_reset((fsmh_controller*)(void*)block) == FSMH_E_HANDLE);
    CHECK(fsmh_controller_reset(NULL) == FSMH_E_NULL);
    free(block);
}

static void check_steps(void) {
    fsmh_params set;
    fsmh_params p;
    fsmh_params back;
    fsmh_controller* c = NULL;
    fsmh_model model = 99;
    fsmh_command cmd;
    fsmh_perception in;
    void* mem = aligned_block(0);
    int k;
    /* FSM's braking ramp with the paper set: 8 unsafe ticks of tau (0.75 s in JRC float counting
     * at 10 Hz: 0.75 - 8 * 0.1 <= 0), then the deceleration rises by 12.65 m/s^3 * 0.1 s = 1.265
     * m/s^2 per tick towards the eq. 3 demand, CFS (b_max - b_comf) + b_comf with CFS = 1 and
     * b_max = 0.774 g = 7.59294, capped at 0.774 g. */
    const double rise = 1.265;
    const double cap = 0.774 * 9.81;

    fsmh_params_paper(&set);
    fsmh_params_for_model(&set, FSMH_MODEL_FSM, &p);
    CHECK(fsmh_controller_init(mem, fsmh_controller_size(), FSMH_MODEL_FSM, &p, &c, NULL) == FSMH_OK);
    CHECK(c == (fsmh_controller*)mem);
    CHECK(fsmh_controller_model(c, &model) == FSMH_OK && model == FSMH_MODEL_FSM);
    CHECK(fsmh_controller_params(c, &back) == FSMH_OK && memcmp(&back, &p, sizeof p) == 0);

    /* Nothing around: nominal, nothing commanded, no target for either metric. */
    in = clear_road(25.0);
    CHECK(fsmh_controller_step(c, &in, &cmd) == FSMH_OK);
    CHECK(cmd.ax_mps2 == 0.0 && cmd.ay_mps2 == 0.0 && cmd.phase == FSMH_PHASE_NOMINAL && cmd.faults == 0);
    CHECK(cmd.why.pfs.branch == FSMH_BRANCH_NO_TARGET && cmd.why.cfs.branch == FSMH_BRANCH_NO_TARGET);
    CHECK(cmd.why.pfs_object == FSMH_NO_OBJECT && cmd.why.reacted == 0);

    in = close_slow_target();
    for (k = 1; k <= 8; ++k) {
        CHECK(fsmh_controller_step(c, &in, &cmd) == FSMH_OK);
        CHECK(cmd.phase == FSMH_PHASE_PERCEIVING && cmd.ax_mps2 == 0.0);
        CHECK(cmd.why.ticks_left == 9 - k);
        CHECK(cmd.why.cfs.value == 1.0 && cmd.why.cfs.branch == FSMH_BRANCH_UNSAFE && cmd.why.cfs_object == 0);
    }
    for (k = 1; k <= 8; ++k) {
        const double want = (k * rise < cap) ? k * rise : cap;
        CHECK(fsmh_controller_step(c, &in, &cmd) == FSMH_OK);
        CHECK(cmd.phase == FSMH_PHASE_BRAKING && cmd.why.reacted == 1);
        CHECK(near(cmd.why.brake_demand_mps2, cap, 1e-12));
        if (!near(cmd.ax_mps2, -want, 1e-9)) {
            printf("FAIL braking tick %d: a_x %.17g, hand-computed %.17g\n", k, cmd.ax_mps2, -want);
            ++g_failures;
        }
        ++g_checks;
    }

    /* A snapshot: a byte copy of the block is an independent controller in the same state. */
    {
        void* copy = aligned_block(0);
        fsmh_command a;
        fsmh_command b;
        memcpy(copy, mem, fsmh_controller_size());
        CHECK(fsmh_controller_step((fsmh_controller*)copy, &in, &a) == FSMH_OK);
        CHECK(fsmh_controller_step(c, &in, &b) == FSMH_OK);
        CHECK(memcmp(&a, &b, sizeof a) == 0 && same(a.ax_mps2, -cap));
        CHECK(fsmh_controller_reset((fsmh_controller*)copy) == FSMH_OK);
        CHECK(fsmh_controller_step((fsmh_controller*)copy, &in, &a) == FSMH_OK && a.phase == FSMH_PHASE_PERCEIVING);
        CHECK(fsmh_controller_step(c, &in, &b) == FSMH_OK && b.phase == FSMH_PHASE_BRAKING);
        free(copy);
    }

    /* Bad perceptions: the fail-safe a_x = -failsafe_decel_mps2 (4), phase fault, one bit per class,
     * status ok (a perception is data, not a call error); the state is left as it was. */
    in = close_slow_target();
    in.ego_speed_mps = nan("");
    CHECK(fsmh_controller_step(c, &in, &cmd) == FSMH_OK);
    CHECK(cmd.ax_mps2 == -4.0 && cmd.ay_mps2 == 0.0 && cmd.phase == FSMH_PHASE_FAULT);
    CHECK(cmd.faults == FSMH_FAULT_EGO_NON_FINITE);
    in = close_slow_target();
    in.ego_speed_mps = 100.5; /* above the 100 m/s range */
    CHECK(fsmh_controller_step(c, &in, &cmd) == FSMH_OK && cmd.faults == FSMH_FAULT_EGO_RANGE);
    in = close_slow_target();
    in.objects[0].width_m = 0.0; /* (0, 5] */
    CHECK(fsmh_controller_step(c, &in, &cmd) == FSMH_OK && cmd.faults == FSMH_FAULT_TARGET_RANGE);
    in = close_slow_target();
    in.left_lane_free = 2;
    CHECK(fsmh_controller_step(c, &in, &cmd) == FSMH_OK && cmd.faults == FSMH_FAULT_FLAGS);
    CHECK(fsmh_controller_step(c, NULL, &cmd) == FSMH_E_NULL && (cmd.faults & FSMH_FAULT_PARAMS) != 0);
    /* the faulted ticks did not advance the ramp: still at the cap */
    in = close_slow_target();
    CHECK(fsmh_controller_step(c, &in, &cmd) == FSMH_OK && same(cmd.ax_mps2, -cap));

    /* Reset: tau again. */
    CHECK(fsmh_controller_reset(c) == FSMH_OK);
    CHECK(fsmh_controller_step(c, &in, &cmd) == FSMH_OK && cmd.phase == FSMH_PHASE_PERCEIVING);
    CHECK(cmd.why.ticks_left == 8);
    free(mem);
}

/* Two controllers of different models side by side share nothing. */
static void check_independent(void) {
    fsmh_params set;
    fsmh_params p;
    fsmh_controller* fsm = NULL;
    fsmh_controller* reg = NULL;
    void* m1 = aligned_block(0);
    void* m2 = aligned_block(0);
    fsmh_command a;
    fsmh_command b;
    fsmh_perception in = close_slow_target();
    int k;
    fsmh_params_paper(&set);
    fsmh_params_for_model(&set, FSMH_MODEL_FSM, &p);
    CHECK(fsmh_controller_init(m1, fsmh_controller_size(), FSMH_MODEL_FSM, &p, &fsm, NULL) == FSMH_OK);
    fsmh_params_for_model(&set, FSMH_MODEL_REG157, &p);
    CHECK(fsmh_controller_init(m2, fsmh_controller_size(), FSMH_MODEL_REG157, &p, &reg, NULL) == FSMH_OK);
    for (k = 0; k < 20; ++k) {
        CHECK(fsmh_controller_step(fsm, &in, &a) == FSMH_OK);
        CHECK(fsmh_controller_step(reg, &in, &b) == FSMH_OK);
    }
    /* Reg157 brakes at once with reg157_decel_mps2 (6) after its reaction time; FSM sits at the cap. */
    CHECK(same(a.ax_mps2, -0.774 * 9.81) && a.why.rule.branch == FSMH_BRANCH_NOT_EVALUATED);
    CHECK(b.ax_mps2 == -6.0 && b.phase == FSMH_PHASE_BRAKING && b.why.rule.branch == FSMH_BRANCH_UNSAFE);
    free(m1);
    free(m2);
}

int main(int argc, char** argv) {
    if (argc != 2) {
        printf("usage: test_c_abi EXPECTED_VERSION\n");
        return 2;
    }
    g_rel_tol = (fsmh_scalar_bits() == 32) ? 1e-6 : 0.0;
    check_layouts();
    check_versions(argv[1]);
    check_params();
    check_init_errors();
    check_steps();
    check_independent();
    printf("%s (%s): %d checks, %d failed\n", argv[0],
#if defined(__STDC_VERSION__) && (__STDC_VERSION__ >= 201112L)
           "C11, static asserts on",
#else
           "C99, static asserts off",
#endif
           g_checks, g_failures);
    return g_failures == 0 ? 0 : 1;
}
