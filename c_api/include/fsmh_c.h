/* fsmh_c.h — the C ABI of fsmh's controllers (ABI version 1).
 *
 * Plain C (C99 or later; also valid C++). Everything a caller needs is here: the
 * parameter, perception and command structs, opaque controller handles over
 * caller-provided memory, a version query and status codes. The library behind it is
 * lib/ (docs/design.md "Step API"): no heap, no exceptions, no OS, no clock, no
 * global state; every function is re-entrant, and controllers in different memory
 * blocks are independent (any number, any threads, one thread per controller at a
 * time).
 *
 * Usage:
 *     fsmh_params p;
 *     fsmh_params_paper(&p);                       // or fsmh_params_jrc(); then edit fields
 *     fsmh_params_for_model(&p, FSMH_MODEL_FSM_H, &p);  // the set's delay counting per model
 *     void* mem = ...;   // the caller's memory: fsmh_controller_size() bytes at fsmh_controller_align()
 *     fsmh_controller* c = NULL;
 *     const char* bad = NULL;
 *     if (fsmh_controller_init(mem, fsmh_controller_size(), FSMH_MODEL_FSM_H, &p, &c, &bad) != FSMH_OK) {
 *         ... bad names the first bad parameter field (FSMH_E_PARAMS) ...
 *     }
 *     fsmh_perception in;  ... fill it every tick ...
 *     fsmh_command cmd;
 *     fsmh_controller_step(c, &in, &cmd);             // cmd.ax_mps2, cmd.ay_mps2, cmd.phase, cmd.why
 *
 * The ABI (what never changes within ABI version 1; a change is a new FSMH_C_ABI_VERSION and a new
 * shared-library SONAME, libfsmh_c.so.<ABI version>):
 *   - every struct's size and field offsets as tabulated below (static asserts in this header, when
 *     compiled as C11 or C++, and the C test program tests/capi/test_c_abi.c check them); reals are
 *     IEEE-754 binary64 (double) whatever scalar the library computes in (fsmh_scalar_bits());
 *     the integer fields have fixed widths; an enumerated field is a fixed-width integer (its
 *     values are the constants of an anonymous enum); no padding anywhere (explicit reserved
 *     bytes, to be written 0);
 *   - the functions' names, parameters and return types; they are exported with C linkage and
 *     default visibility, and nothing else is (the shared and the static library export exactly the
 *     functions declared here: ctest -L capi checks it with nm);
 *   - the status codes, model numbers, phase, branch, rule-quantity and fault-bit values (the same
 *     numbers as the C++ enums in lib/include/fsmh/types.hpp and as the CAN wire).
 *
 * Layouts (bytes; x86-64, AArch64 and every ABI with 8-byte-aligned double):
 *   fsmh_object        56: rel_x_m 0, rel_y_m 8, speed_mps 16, lat_speed_mps 24, length_m 32,
 *                          width_m 40, valid 48, reserved[7] 49
 *   fsmh_perception   488: ego_speed_mps 0, ego_accel_mps2 8, ego_lat_pos_m 16, ego_lat_speed_mps 24,
 *                          objects[8] 32 (56 each), left_lane_free 480, right_lane_free 481, reserved[6] 482
 *   fsmh_metric        40: value 0, dist_m 8, safe_dist_m 16, unsafe_dist_m 24, branch 32, reserved[7] 33
 *   fsmh_rule_check    24: value 0, threshold 8, quantity 16, branch 17, large_ttc 18, reserved0 19,
 *                          reserved1 20 (uint32)
 *   fsmh_explanation  232: pfs 0, cfs 40, pfs_lc 80, cfs_lc 120, rule 160, lat_remaining_m 184,
 *                          lat_stop_comf_m 192, lat_stop_evasive_m 200, brake_demand_mps2 208,
 *                          ticks_left 216 (int32), escape_sign 220 (int8), escape_blocked 221, overlap 222,
 *                          reacted 223, pfs_object 224, cfs_object 225, lat_object 226, rule_object 227,
 *                          blocking_object 228, brake_committed 229, reserved[2] 230
 *   fsmh_command      256: ax_mps2 0, ay_mps2 8, why 16, faults 248 (uint16), phase 250, reserved0 251,
 *                          reserved1 252 (uint32)
 *   fsmh_params       296: 36 doubles at 0, 8, ..., 280 in the order declared below, then tau_counting 288,
 *                          lane_check_counting 289, fsm_h_brake_rise_limited 290, lat_gate_relative 291,
 *                          lat_completion_latched 292, escape_side_if_centred 293 (int8), risk_rule 294,
 *                          lat_jerk_limited 295
 *
 * Errors: every function that can fail returns an fsmh_status (FSMH_OK = 0). A NULL pointer
 * argument is FSMH_E_NULL, never a crash. Stepping is total, as in the C++ library: a perception
 * outside its valid range (lib/include/fsmh/types.hpp's table; NaN and inf included) is not an
 * error of the call but gives the documented fail-safe command (a_x = -failsafe_decel_mps2,
 * a_y = 0, phase FSMH_PHASE_FAULT, a fault bit per class) with status FSMH_OK; a handle that is not
 * an initialised controller gives the same fail-safe with FSMH_FAULT_PARAMS and FSMH_E_HANDLE.
 */
#ifndef FSMH_C_H
#define FSMH_C_H

#include <stddef.h>
#include <stdint.h>

#if defined(FSMH_C_BUILDING) && defined(__GNUC__)
#define FSMH_C_API __attribute__((visibility("default")))
#else
#define FSMH_C_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------ versions */

/** The ABI version this header describes; fsmh_abi_version() returns the library's. */
#define FSMH_C_ABI_VERSION 1
/** Capacity of the object list (lib/'s kMaxObjects). */
#define FSMH_MAX_OBJECTS 8
/** "No object" in the explanation's object indices. */
#define FSMH_NO_OBJECT 0xFF

/** The library's ABI version: a program checks fsmh_abi_version() == FSMH_C_ABI_VERSION at start-up. */
FSMH_C_API uint32_t fsmh_abi_version(void);
/** The project version (major << 16 | minor << 8 | patch). */
FSMH_C_API uint32_t fsmh_version(void);
/** The project version as text, "major.minor.patch" (static storage). */
FSMH_C_API const char* fsmh_version_string(void);
/** The scalar the library computes in: 64 (double, default build) or 32 (float32 build). */
FSMH_C_API uint32_t fsmh_scalar_bits(void);

/* ------------------------------------------------------------ status codes */

typedef int32_t fsmh_status;
enum {
    FSMH_OK = 0,
    FSMH_E_NULL = 1,      /**< a required pointer argument is NULL */
    FSMH_E_SIZE = 2,      /**< the memory block is smaller than fsmh_controller_size() */
    FSMH_E_ALIGN = 3,     /**< the memory block is not aligned to fsmh_controller_align() */
    FSMH_E_MODEL = 4,     /**< the model number is not one of FSMH_MODEL_* */
    FSMH_E_PARAMS = 5,    /**< the parameters fail validation (out of range, inconsistent, too many ticks) */
    FSMH_E_HANDLE = 6     /**< the handle is not an initialised controller */
};
/** "ok", "null pointer", ... (static storage; "unknown status" for other values). */
FSMH_C_API const char* fsmh_status_text(fsmh_status status);

/* -------------------------------------------------------- enumerated values */

typedef uint8_t fsmh_model;
enum {
    FSMH_MODEL_FSM = 0,       /**< FSM, braking (the performance model of UN R157) */
    FSMH_MODEL_FSM_LC = 1,    /**< FSM-LC, evasive lane change */
    FSMH_MODEL_FSM_H = 2,     /**< FSM-H, hybrid braking/evasive */
    FSMH_MODEL_CC_DRIVER = 3, /**< UN R157 Annex 3 competent and careful driver */
    FSMH_MODEL_RSS = 4,       /**< Responsibility-Sensitive Safety */
    FSMH_MODEL_REG157 = 5     /**< the ALKS minimum performance of UN R157 5.2.5.2 */
};
#define FSMH_MODEL_COUNT 6
/** "fsm", "fsm-lc", "fsm-h", "cc-driver", "rss", "reg157"; "unknown" otherwise (static storage). */
FSMH_C_API const char* fsmh_model_name(fsmh_model model);

/** fsmh_command.phase */
enum {
    FSMH_PHASE_NOMINAL = 0,    /**< no reaction commanded */
    FSMH_PHASE_PERCEIVING = 1, /**< risk perceived, reaction time elapsing */
    FSMH_PHASE_BRAKING = 2,
    FSMH_PHASE_LANE_CHECK = 3,
    FSMH_PHASE_EVASIVE = 4,
    FSMH_PHASE_FAULT = 5       /**< input or parameters invalid: fail-safe commanded */
};

/** fsmh_metric.branch, fsmh_rule_check.branch: how a value was decided. */
enum {
    FSMH_BRANCH_NOT_EVALUATED = 0,
    FSMH_BRANCH_NO_TARGET = 1,
    FSMH_BRANCH_GATE_AHEAD = 2,
    FSMH_BRANCH_GATE_LATERAL = 3,
    FSMH_BRANCH_NOT_CLOSING = 4,
    FSMH_BRANCH_SAFE = 5,
    FSMH_BRANCH_RAMP = 6,
    FSMH_BRANCH_UNSAFE = 7,
    FSMH_BRANCH_CRISP = 8,
    FSMH_BRANCH_COMPLETION = 9
};

/** fsmh_rule_check.quantity */
enum { FSMH_RULE_NONE = 0, FSMH_RULE_GAP_M = 1, FSMH_RULE_LAT_GAP_M = 2, FSMH_RULE_TTC_S = 3 };

/** fsmh_command.faults (library bits; bits 8..15 are the ECU's wire faults, never set here). */
enum {
    FSMH_FAULT_PARAMS = 0x0001,            /**< parameters invalid, or the handle is not a controller */
    FSMH_FAULT_EGO_NON_FINITE = 0x0002,
    FSMH_FAULT_EGO_RANGE = 0x0004,
    FSMH_FAULT_TARGET_NON_FINITE = 0x0008,
    FSMH_FAULT_TARGET_RANGE = 0x0010,
    FSMH_FAULT_FLAGS = 0x0020              /**< a 0/1 flag holds another value */
};

/** fsmh_params.tau_counting, .lane_check_counting */
enum { FSMH_COUNTING_EXACT = 0, FSMH_COUNTING_JRC_FLOAT = 1 };
/** fsmh_params.risk_rule */
enum { FSMH_RISK_CUT_IN = 0, FSMH_RISK_IMMEDIATE = 1 };

/* ---------------------------------------------------------------- parameters */

/** Every parameter of lib/include/fsmh/params.hpp (the table of defaults and valid ranges is
 *  there), under the same names and in the same units. */
typedef struct fsmh_params {
    double dt_s;
    double tau_s;
    double tau_check_lane_s;
    double d_margin_m;
    double pfs_gap_margin_m;
    double b_comf_mps2;
    double b_max_mps2;
    double b_lead_max_mps2;
    double fsm_demand_b_max_mps2;
    double decel_rise_limit_mps3;
    double decel_cap_mps2;
    double a_y_comf_mps2;
    double a_y_evasive_mps2;
    double lat_jerk_mps3;
    double lane_width_m;
    double lat_clearance_m;
    double lat_stop_speed_mps;
    double ego_length_m;
    double ego_width_m;
    double gate_time_margin_s;
    double failsafe_decel_mps2;
    double corridor_margin_lat_m;
    double corridor_margin_lon_m;
    double cc_reaction_time_s;
    double cc_release_decel_mps2;
    double cc_critical_ttc_s;
    double rss_response_time_s;
    double rss_accel_max_mps2;
    double rss_brake_min_mps2;
    double rss_lead_brake_max_mps2;
    double rss_lat_accel_max_mps2;
    double rss_lat_margin_m;
    double reg157_reaction_time_s;
    double reg157_decel_mps2;
    double reg157_lat_safe_dist_m;
    double reg157_ttc_margin_s;
    uint8_t tau_counting;             /**< FSMH_COUNTING_* */
    uint8_t lane_check_counting;      /**< FSMH_COUNTING_* */
    uint8_t fsm_h_brake_rise_limited; /**< 0 or 1 */
    uint8_t lat_gate_relative;        /**< 0 or 1 */
    uint8_t lat_completion_latched;   /**< 0 or 1 */
    int8_t escape_side_if_centred;    /**< +1 left, -1 right */
    uint8_t risk_rule;                /**< FSMH_RISK_* */
    uint8_t lat_jerk_limited;         /**< 0 or 1: FSM-LC/FSM-H's jerk-limited lateral command (1 needs lat_completion_latched = 1) */
} fsmh_params;

/** The public reference's set `jrc` (Table I plus the JRC extras, JRC float counting of tau). */
FSMH_C_API fsmh_status fsmh_params_jrc(fsmh_params* out);
/** `paper`: `jrc` with b_max = 0.774 g inside the braking FSM's reaction demand. */
FSMH_C_API fsmh_status fsmh_params_paper(fsmh_params* out);
/** The parameters a model runs with from a set (FSM-LC and FSM-H count their delays exactly;
 *  the others keep the set's counting), as the simulator configures them. `out` may equal `set`. */
FSMH_C_API fsmh_status fsmh_params_for_model(const fsmh_params* set, fsmh_model model, fsmh_params* out);
/** Validate: FSMH_OK, or FSMH_E_PARAMS with *bad_field (if bad_field is not NULL) set to the
 *  name of the first bad field (static storage, e.g. "b_comf_mps2"); "" when ok. An enumerated
 *  field outside its values is FSMH_E_PARAMS too. */
FSMH_C_API fsmh_status fsmh_params_check(const fsmh_params* params, const char** bad_field);

/* -------------------------------------------------------- perception, command */

typedef struct fsmh_object {
    double rel_x_m;       /**< centre to centre, along the ego lane (+ ahead) */
    double rel_y_m;       /**< centre to centre, across (+ left) */
    double speed_mps;     /**< longitudinal speed */
    double lat_speed_mps; /**< its own lateral speed (+ left) */
    double length_m;
    double width_m;
    uint8_t valid;        /**< 1: present; 0: empty slot (the other fields are then ignored) */
    uint8_t reserved[7];  /**< write 0 */
} fsmh_object;

typedef struct fsmh_perception {
    double ego_speed_mps;
    double ego_accel_mps2;
    double ego_lat_pos_m;     /**< from the ego's lane centre (+ left) */
    double ego_lat_speed_mps;
    fsmh_object objects[FSMH_MAX_OBJECTS];
    uint8_t left_lane_free;   /**< 1: the adjacent lane is available for an escape */
    uint8_t right_lane_free;
    uint8_t reserved[6];      /**< write 0 */
} fsmh_perception;

typedef struct fsmh_metric {
    double value;         /**< PFS, CFS, PFS-LC in [0, 1]; CFS-LC in [-1, 1] */
    double dist_m;        /**< the distance compared */
    double safe_dist_m;   /**< S */
    double unsafe_dist_m; /**< U */
    uint8_t branch;       /**< FSMH_BRANCH_* */
    uint8_t reserved[7];
} fsmh_metric;

typedef struct fsmh_rule_check {
    double value;       /**< the quantity compared, in the unit `quantity` names */
    double threshold;
    uint8_t quantity;   /**< FSMH_RULE_* */
    uint8_t branch;     /**< FSMH_BRANCH_* */
    uint8_t large_ttc;  /**< CC driver: the TTC exceeded the critical TTC */
    uint8_t reserved0;
    uint32_t reserved1;
} fsmh_rule_check;

typedef struct fsmh_explanation {
    fsmh_metric pfs;
    fsmh_metric cfs;
    fsmh_metric pfs_lc;
    fsmh_metric cfs_lc;
    fsmh_rule_check rule;      /**< cc-driver, rss, reg157 (branch NOT_EVALUATED for the fuzzy models) */
    double lat_remaining_m;    /**< D_rem = max(0, dy_clear - y_escape) */
    double lat_stop_comf_m;
    double lat_stop_evasive_m;
    double brake_demand_mps2;  /**< eq. 3 / eq. 7 demand before ramp and cap */
    int32_t ticks_left;        /**< ticks left in the current delay, else 0 */
    int8_t escape_sign;        /**< +1 left, -1 right, 0 none */
    uint8_t escape_blocked;
    uint8_t overlap;           /**< footprints overlap (a collision) with some object */
    uint8_t reacted;           /**< a reaction has been commanded since reset */
    uint8_t pfs_object;        /**< index into objects[] of the object that decided, FSMH_NO_OBJECT: none */
    uint8_t cfs_object;
    uint8_t lat_object;
    uint8_t rule_object;
    uint8_t blocking_object;
    uint8_t brake_committed; /**< 1: FSM-H brakes like the FSM and keeps braking though a side reopened */
    uint8_t reserved[2];
} fsmh_explanation;

typedef struct fsmh_command {
    double ax_mps2;        /**< longitudinal acceleration command (negative: braking) */
    double ay_mps2;        /**< lateral acceleration command (+ left) */
    fsmh_explanation why;
    uint16_t faults;       /**< FSMH_FAULT_* bits */
    uint8_t phase;         /**< FSMH_PHASE_* */
    uint8_t reserved0;
    uint32_t reserved1;
} fsmh_command;

/* ---------------------------------------------------------------- controllers */

/** A controller: the prepared parameters and the model's state, living in the caller's memory.
 *  Opaque; the handle is the address of the memory block. The block holds plain data only: a
 *  byte copy into another block of the same size and alignment is an independent controller in
 *  the same state (a snapshot). Nothing is allocated; there is nothing to free. */
typedef struct fsmh_controller fsmh_controller;

/** Bytes a controller needs. */
FSMH_C_API size_t fsmh_controller_size(void);
/** The alignment its memory block needs (a power of two). */
FSMH_C_API size_t fsmh_controller_align(void);

/** Make a controller of `model` with `params` (validated and converted once) in `memory`, reset
 *  it and return its handle in *out. Errors: FSMH_E_NULL (memory, params or out NULL),
 *  FSMH_E_SIZE, FSMH_E_ALIGN, FSMH_E_MODEL, FSMH_E_PARAMS (then *bad_field, if bad_field is not
 *  NULL, names the field). On an error *out (if not NULL) is NULL; after FSMH_E_MODEL or
 *  FSMH_E_PARAMS the block holds no controller (a step on it gives FSMH_E_HANDLE); after
 *  FSMH_E_NULL, FSMH_E_SIZE or FSMH_E_ALIGN it is not written at all. */
FSMH_C_API fsmh_status fsmh_controller_init(void* memory, size_t memory_size, fsmh_model model,
                                            const fsmh_params* params, fsmh_controller** out,
                                            const char** bad_field);
/** Back to the initial state (the parameters stay). */
FSMH_C_API fsmh_status fsmh_controller_reset(fsmh_controller* controller);
/** One tick: the command for the perception (see Errors above). With FSMH_E_NULL for `in`, or
 *  FSMH_E_HANDLE, *out (if not NULL) is the fail-safe command with FSMH_FAULT_PARAMS and the
 *  state is untouched. */
FSMH_C_API fsmh_status fsmh_controller_step(fsmh_controller* controller, const fsmh_perception* in,
                                            fsmh_command* out);
/** The controller's model, or FSMH_E_HANDLE / FSMH_E_NULL. */
FSMH_C_API fsmh_status fsmh_controller_model(const fsmh_controller* controller, fsmh_model* out);
/** The parameters it was made with (after validation, as given). */
FSMH_C_API fsmh_status fsmh_controller_params(const fsmh_controller* controller, fsmh_params* out);

#ifdef __cplusplus
}
#endif

/* ------------------------------------------------- layout checks (C11, C++11) */

#if defined(__cplusplus)
#define FSMH_C_STATIC_ASSERT(cond, msg) static_assert(cond, msg)
#elif defined(__STDC_VERSION__) && (__STDC_VERSION__ >= 201112L)
#define FSMH_C_STATIC_ASSERT(cond, msg) _Static_assert(cond, msg)
#endif
#if defined(FSMH_C_STATIC_ASSERT)
FSMH_C_STATIC_ASSERT(sizeof(double) == 8, "fsmh_c.h: double must be IEEE-754 binary64");
FSMH_C_STATIC_ASSERT(sizeof(fsmh_object) == 56, "fsmh_object: 56 bytes");
FSMH_C_STATIC_ASSERT(offsetof(fsmh_object, valid) == 48, "fsmh_object.valid at 48");
FSMH_C_STATIC_ASSERT(sizeof(fsmh_perception) == 488, "fsmh_perception: 488 bytes");
FSMH_C_STATIC_ASSERT(offsetof(fsmh_perception, objects) == 32, "fsmh_perception.objects at 32");
FSMH_C_STATIC_ASSERT(offsetof(fsmh_perception, left_lane_free) == 480, "fsmh_perception.left_lane_free at 480");
FSMH_C_STATIC_ASSERT(sizeof(fsmh_metric) == 40, "fsmh_metric: 40 bytes");
FSMH_C_STATIC_ASSERT(offsetof(fsmh_metric, branch) == 32, "fsmh_metric.branch at 32");
FSMH_C_STATIC_ASSERT(sizeof(fsmh_rule_check) == 24, "fsmh_rule_check: 24 bytes");
FSMH_C_STATIC_ASSERT(offsetof(fsmh_rule_check, reserved1) == 20, "fsmh_rule_check.reserved1 at 20");
FSMH_C_STATIC_ASSERT(sizeof(fsmh_explanation) == 232, "fsmh_explanation: 232 bytes");
FSMH_C_STATIC_ASSERT(offsetof(fsmh_explanation, rule) == 160, "fsmh_explanation.rule at 160");
FSMH_C_STATIC_ASSERT(offsetof(fsmh_explanation, ticks_left) == 216, "fsmh_explanation.ticks_left at 216");
FSMH_C_STATIC_ASSERT(offsetof(fsmh_explanation, blocking_object) == 228, "fsmh_explanation.blocking_object at 228");
FSMH_C_STATIC_ASSERT(sizeof(fsmh_command) == 256, "fsmh_command: 256 bytes");
FSMH_C_STATIC_ASSERT(offsetof(fsmh_command, why) == 16, "fsmh_command.why at 16");
FSMH_C_STATIC_ASSERT(offsetof(fsmh_command, faults) == 248, "fsmh_command.faults at 248");
FSMH_C_STATIC_ASSERT(offsetof(fsmh_command, phase) == 250, "fsmh_command.phase at 250");
FSMH_C_STATIC_ASSERT(sizeof(fsmh_params) == 296, "fsmh_params: 296 bytes");
FSMH_C_STATIC_ASSERT(offsetof(fsmh_params, reg157_ttc_margin_s) == 280, "fsmh_params.reg157_ttc_margin_s at 280");
FSMH_C_STATIC_ASSERT(offsetof(fsmh_params, tau_counting) == 288, "fsmh_params.tau_counting at 288");
FSMH_C_STATIC_ASSERT(offsetof(fsmh_params, risk_rule) == 294, "fsmh_params.risk_rule at 294");
#endif

#endif /* FSMH_C_H */
