// fsmh — what a controller reads each tick (Perception) and what it answers
// (Command, with the explanation of why).
//
// Frames: x along the ego lane (+ ahead), y across it (+ left). Positions of
// the target are relative to the ego's centre; the ego's lateral position is
// relative to its own lane centre.
//
// Perception valid ranges (anything else, including NaN/inf, is a fault:
// the controller commands its fail-safe and sets a fault bit; see faults below).
//
// | field                  | range          | unit  | notes                                   |
// |------------------------|----------------|-------|-----------------------------------------|
// | ego_speed_mps          | [0, 100]       | m/s   | u_e                                     |
// | ego_accel_mps2         | [-50, 50]      | m/s^2 | a_e, last longitudinal acceleration     |
// | ego_lat_pos_m          | [-20, 20]      | m     | y, from the ego's lane centre           |
// | ego_lat_speed_mps      | [-20, 20]      | m/s   | v_y                                     |
// | objects[k].valid       | 0 or 1         | -     | 0: slot empty, its other fields ignored |
// | objects[k].rel_x_m     | [-1000, 1000]  | m     | centre to centre (object - ego)         |
// | objects[k].rel_y_m     | [-100, 100]    | m     | centre to centre (object - ego)         |
// | objects[k].speed_mps   | [0, 100]       | m/s   | u_L (same-direction traffic)            |
// | objects[k].lat_speed_mps | [-20, 20]    | m/s   | the object's own lateral speed          |
// | objects[k].length_m    | (0, 30]        | m     |                                         |
// | objects[k].width_m     | (0, 5]         | m     |                                         |
// | left_lane_free         | 0 or 1         | -     | adjacent lane available for an escape   |
// | right_lane_free        | 0 or 1         | -     |                                         |
//
// Up to kMaxObjects objects, in any slots; which of them each metric evaluates
// is decided by the library (docs/models.md "Traffic: objects and target
// selection"). A perception with only objects[0] valid is the single-target
// perception of the reference scenarios, and every model then behaves as it
// did with one target.
//
// Overlapping footprints (a collision) are a physical state, not a fault:
// the metrics are computed through it as the JRC reference does, and the
// explanation's `overlap` flag is set.
#pragma once

#include <array>
#include <cstddef>

#include "fsmh/scalar.hpp"

namespace fsmh {

/// Capacity of the object list (compile time; no allocator anywhere).
constexpr std::size_t kMaxObjects = 8U;
/// "No object" in the explanation's object indices.
constexpr std::uint8_t kNoObject = 0xFFU;

/// One object around the ego (another vehicle), relative to the ego's centre.
struct Object {
    real_t rel_x_m;        ///< centre to centre, along the ego lane (+ ahead)
    real_t rel_y_m;        ///< centre to centre, across (+ left)
    real_t speed_mps;      ///< longitudinal speed
    real_t lat_speed_mps;  ///< its own lateral speed (+ left)
    real_t length_m;
    real_t width_m;
    std::uint8_t valid;    ///< 1: present; 0: empty slot
    std::array<std::uint8_t, sizeof(real_t) - 1U> reserved;  ///< zero; keeps Object free of padding
};

struct Perception {
    real_t ego_speed_mps;
    real_t ego_accel_mps2;
    real_t ego_lat_pos_m;
    real_t ego_lat_speed_mps;
    std::array<Object, kMaxObjects> objects;
    std::uint8_t left_lane_free;
    std::uint8_t right_lane_free;
    std::array<std::uint8_t, 6> reserved;  ///< keep 0; present so the struct has no padding
};

/// Documented ranges, used by the input check and by the tests that probe each bound.
struct InputRanges {
    static constexpr real_t ego_speed_max_mps = R(100.0);
    static constexpr real_t ego_accel_abs_max_mps2 = R(50.0);
    static constexpr real_t ego_lat_pos_abs_max_m = R(20.0);
    static constexpr real_t lat_speed_abs_max_mps = R(20.0);
    static constexpr real_t rel_x_abs_max_m = R(1000.0);
    static constexpr real_t rel_y_abs_max_m = R(100.0);
    static constexpr real_t target_speed_max_mps = R(100.0);
    static constexpr real_t length_max_m = R(30.0);
    static constexpr real_t width_max_m = R(5.0);
};

enum class Phase : std::uint8_t {
    nominal = 0,     ///< no reaction commanded
    perceiving = 1,  ///< risk perceived, reaction time tau elapsing: no reaction yet
    braking = 2,     ///< longitudinal reaction
    lane_check = 3,  ///< tau_check_lane elapsing (FSM-H brakes meanwhile; FSM-LC waits)
    evasive = 4,     ///< lateral reaction (and its completion to v_y = 0)
    fault = 5,       ///< input or parameters invalid: fail-safe commanded
};

/// Fault bits (Command::faults). Library bits are the low byte; the ECU port
/// uses the high byte for wire faults (timeout, CRC, counter).
namespace fault {
constexpr std::uint16_t kParams = 0x0001U;        ///< Setup not prepared or invalid
constexpr std::uint16_t kEgoNonFinite = 0x0002U;
constexpr std::uint16_t kEgoRange = 0x0004U;
constexpr std::uint16_t kTargetNonFinite = 0x0008U;
constexpr std::uint16_t kTargetRange = 0x0010U;
constexpr std::uint16_t kFlags = 0x0020U;         ///< a 0/1 flag holds another value
constexpr std::uint16_t kLibMask = 0x00FFU;
}  // namespace fault

/// How a metric's value was decided.
enum class Branch : std::uint8_t {
    not_evaluated = 0,  ///< metric not used by this model, or input fault
    no_target = 1,
    gate_ahead = 2,     ///< ego already ahead of the target (JRC early-out 1)
    gate_lateral = 3,   ///< lateral gap closes later than the ego passes (JRC early-out 2)
    not_closing = 4,    ///< du <= 0 (CFS, CFS-LC) or nothing left to clear (CFS-LC)
    safe = 5,           ///< d > safe distance: 0
    ramp = 6,           ///< between: linear fuzzy value
    unsafe = 7,         ///< d < unsafe distance: 1
    crisp = 8,          ///< empty band or CFS's u1 < u_L rule: 0 or 1
    completion = 9,     ///< CFS-LC negative branch (finishing the lateral move)
};

struct Metric {
    real_t value;          ///< PFS, CFS, PFS-LC in [0,1]; CFS-LC in [-1,1]
    real_t dist_m;         ///< distance compared (gap, gap - margin, or D_rem for completion)
    real_t safe_dist_m;    ///< S
    real_t unsafe_dist_m;  ///< U
    Branch branch;
    std::array<std::uint8_t, sizeof(real_t) - 1U> reserved;  ///< zero; keeps Metric free of padding
};

/// Which quantity a regulation reference model's check compared (RuleCheck).
enum class RuleQuantity : std::uint8_t {
    none = 0,       ///< nothing compared (no target, ego ahead, or the immediate risk rule)
    gap_m = 1,      ///< longitudinal bumper gap against a safe distance (RSS), m
    lat_gap_m = 2,  ///< lateral gap against a lateral safe distance (RSS, Reg157, CC), m
    ttc_s = 3,      ///< |gap / du| against a time threshold (CC, Reg157), s
};

/// What the check of cc_driver, rss or reg157 compared this tick and how it
/// decided (docs/models.md "The regulation's other reference models"). The check is
/// unsafe exactly when branch == Branch::unsafe.
struct RuleCheck {
    real_t value;           ///< the quantity compared, in the unit RuleQuantity names
    real_t threshold;       ///< the limit it was compared with (same unit)
    RuleQuantity quantity;
    Branch branch;          ///< no_target, gate_ahead, gate_lateral (laterally clear), safe, unsafe
    std::uint8_t large_ttc; ///< CC driver: the TTC exceeded the critical TTC (the JRC run ends here)
    std::uint8_t reserved0;
    std::uint32_t reserved1;  ///< zero; keeps RuleCheck free of padding in both scalar builds
};

/// Why the command is what it is (ad-rss style: intermediate values exposed).
struct Explanation {
    Metric pfs;
    Metric cfs;
    Metric pfs_lc;
    Metric cfs_lc;
    RuleCheck rule;           ///< cc_driver, rss, reg157 (branch not_evaluated for the fuzzy models)
    real_t lat_remaining_m;   ///< D_rem = max(0, dy_clear - y_escape)
    real_t lat_stop_comf_m;   ///< lateral stopping distance with a_y_comf
    real_t lat_stop_evasive_m;
    real_t brake_demand_mps2; ///< eq. 3 / eq. 7 demand before ramp and cap
    std::int32_t ticks_left;  ///< ticks left in the current delay (tau or lane check), else 0
    std::int8_t escape_sign;  ///< +1 left, -1 right, 0 none
    std::uint8_t escape_blocked;  ///< 1: the escape-side lane is not free
    std::uint8_t overlap;         ///< 1: footprints overlap (collision) with any object
    std::uint8_t reacted;         ///< 1: a reaction has been commanded since reset
    // Which object decided (index into Perception::objects, kNoObject: none).
    std::uint8_t pfs_object;       ///< the object of why.pfs (and of the braking demand)
    std::uint8_t cfs_object;       ///< the object of why.cfs
    std::uint8_t lat_object;       ///< the threat of the lateral metrics (why.pfs_lc, why.cfs_lc)
    std::uint8_t rule_object;      ///< the object of why.rule
    std::uint8_t blocking_object;  ///< an object found in the escape corridor of the escape side
    /// FSM-H: 1 while it keeps braking like the FSM after finding no side free, although a side
    /// is free again, because the escape is no longer feasible (CFS-LC = 1; docs/models.md
    /// "Escape feasibility"). 0 otherwise and for the other models.
    std::uint8_t brake_committed;
    std::array<std::uint8_t, 2> reserved;  ///< zero
};

struct Command {
    real_t ax_mps2;  ///< longitudinal acceleration command (negative = braking)
    real_t ay_mps2;  ///< lateral acceleration command (+ left)
    Explanation why;
    std::uint16_t faults;
    Phase phase;
    std::uint8_t reserved0;   ///< zero
    std::uint32_t reserved1;  ///< zero; keeps Command free of padding in both scalar builds
};

static_assert(sizeof(Object) == 7U * sizeof(real_t), "Object must have no padding");
static_assert(sizeof(Perception) == 4U * sizeof(real_t) + kMaxObjects * sizeof(Object) + 8U,
              "Perception must have no padding");
static_assert(sizeof(Metric) == 5U * sizeof(real_t), "Metric must have no padding");
static_assert(sizeof(RuleCheck) == 2U * sizeof(real_t) + 8U, "RuleCheck must have no padding");
static_assert(sizeof(Explanation) == 4U * sizeof(Metric) + sizeof(RuleCheck) + 4U * sizeof(real_t) + 16U,
              "Explanation must have no padding");
static_assert(sizeof(Command) == 2U * sizeof(real_t) + sizeof(Explanation) + 8U,
              "Command must have no padding (determinism tests compare its bytes)");

}  // namespace fsmh
