// fsmh-sim — scenarios and their closed loop (host only).
//
// Every scenario reproduces the public JRC-FSM reference's simulation exactly
// (docs/reference-simulation.md): its profiles, initial conditions, loop order,
// which vehicle the ego reacts to at each index, its collision test and its
// early ends. One loop (CaseRunner) runs them all; a ScenarioRules object says
// what differs. The same loop, extended, lets the ego integrate its commanded
// lateral acceleration (optionally rate-limited by the lateral jerk limit) so
// that FSM-LC and FSM-H can steer away; the collision test then uses the ego's
// lateral position. The host always computes in double; the library's scalar
// (double or float) is what the controller sees.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "fsmh/controllers.hpp"
#include "fsmh_sim/case.hpp"
#include "fsmh_sim/world.hpp"

namespace fsmh_sim {

/// A case column of a scenario: its name in case lists and cases.csv, the
/// `fsmh-sim case` option that sets it, its unit, and the CaseSpec field.
struct CaseColumn {
    const char* name;
    const char* option;
    const char* unit;
    double CaseSpec::*field;
};

/// What distinguishes one scenario family from another. Stateless: one
/// instance per family (scenario_rules()), per-case state lives in World.
class ScenarioRules {
public:
    virtual ~ScenarioRules() = default;
    virtual ScenarioKind kind() const = 0;
    /// The case parameters, in the reference's names and order.
    virtual const std::vector<CaseColumn>& columns() const = 0;
    /// Columns a case list may give and the scenario otherwise derives (cut-out, car-following:
    /// initial_distance); NaN in the CaseSpec when absent.
    virtual const std::vector<CaseColumn>& optional_columns() const {
        static const std::vector<CaseColumn> kNone;
        return kNone;
    }
    /// "" if the case can run, else one line saying which value is out of range.
    virtual std::string check_case(const CaseSpec& spec) const = 0;
    /// Name of other vehicle k (cases.csv crash_with): "cut_in", "cut_out", "stopped", "lead".
    virtual const char* vehicle_name(std::int32_t k) const = 0;
    /// Initial conditions and open-loop profiles; fills the result's scenario fields known up front.
    virtual void build(const CaseSpec& spec, const SimConfig& config, World& world, CaseResult& result) const = 0;
    /// World events at loop index i before the ego's control call (cut-out: the cut-out vehicle
    /// hits the stopped one); returns the vehicle the ego reacts to at i, or -1 for no call.
    virtual std::int32_t before_tick(std::size_t i, World& world, CaseResult& result) const = 0;
    /// After index i; target is the vehicle the ego reacted to (-1: no control call, cmd unused).
    /// False ends the run.
    virtual bool after_tick(std::size_t i, std::int32_t target, World& world, const fsmh::Command& cmd,
                            CaseResult& result) const = 0;
    /// Whether the reference computes min TTC for this scenario (the cut-in only).
    virtual bool has_min_ttc() const = 0;
    /// False (the reference's scenarios): the ego perceives and can hit only the vehicle it
    /// reacts to at each index. True (traffic, fsmh's occupied cut-in): it perceives every other
    /// vehicle within sensor range (the one it reacts to in object slot 0, the others after it
    /// in vehicle order) and a collision with any of them counts (the first in vehicle order).
    virtual bool traffic() const { return false; }
};

const ScenarioRules& scenario_rules(ScenarioKind kind);

/// Interface between the world loop and the reference. A transport serves
/// `slots()` cases side by side in lockstep (bus transports multiplex them on
/// the wire; in-process transports just keep one controller per slot). One
/// call to exchange() is one tick for every active slot.
class Transport {
public:
    virtual ~Transport() = default;
    virtual std::size_t slots() const { return 1U; }
    /// Start a new case in `slot` (its controller is reset before its next step).
    virtual void begin_case(std::size_t slot, fsmh::Model model) = 0;
    /// One lockstep tick: for each slot k < count with active[k] != 0, hand
    /// in[k] (at case-local tick tick[k]) to the reference and fill out[k].
    virtual bool exchange(std::size_t count, const std::uint8_t* active, const std::int32_t* tick,
                          const fsmh::Perception* in, fsmh::Command* out) = 0;
    /// One line describing a failure of exchange() (bus transports).
    virtual std::string error() const { return {}; }
};

/// One prepared Setup per model for a configuration (the per-model delay
/// counting and the scenario's risk rule applied).
struct ModelSetups {
    explicit ModelSetups(const SimConfig& config);
    const fsmh::Setup& operator[](fsmh::Model model) const { return setups[static_cast<std::uint8_t>(model) % fsmh::kModelCount]; }
    fsmh::Setup setups[fsmh::kModelCount]{};
};

/// In-process, no quantisation (paper reproduction).
class IdealTransport final : public Transport {
public:
    IdealTransport(const SimConfig& config, std::size_t slots);
    std::size_t slots() const override { return states_.size(); }
    void begin_case(std::size_t slot, fsmh::Model model) override;
    bool exchange(std::size_t count, const std::uint8_t* active, const std::int32_t* tick,
                  const fsmh::Perception* in, fsmh::Command* out) override;

private:
    ModelSetups setups_;
    std::vector<fsmh::AnyState> states_;
};

/// One case as a steppable closed loop (docs/reference-simulation.md "The
/// closed loop"), so that a transport can run several side by side. Indices
/// at which the scenario makes no control call are run inside the runner.
/// Usage:
///   CaseRunner r(spec, config, trace); while (!r.done()) r.apply(step(r.perception())); r.finish();
class CaseRunner {
public:
    CaseRunner() = default;
    CaseRunner(const CaseSpec& spec, const SimConfig& config, std::vector<TraceRow>* trace);
    /// (Re)start with a new case; the buffers keep their capacity.
    void start(const CaseSpec& spec, const SimConfig& config, std::vector<TraceRow>* trace);
    bool done() const { return done_; }
    /// The wire tick of the pending control call: calls so far in this case.
    std::int32_t tick() const { return calls_; }
    /// The loop index of the pending control call.
    std::int32_t index() const { return static_cast<std::int32_t>(i_); }
    /// What the ego's sensors report for the pending control call.
    const fsmh::Perception& perception() const { return in_; }
    /// Apply the reference's command for the pending call and run on to the next call (or the end).
    void apply(const fsmh::Command& cmd);
    /// apply() for the fast path's commands (any command): in a case cut_in_alone() accepts, without
    /// the scenario's per-index hooks, the traffic and the trace, which such a case does not have
    /// (apply_tick<cut_in_alone>); elsewhere apply() itself.
    void apply_fast(const fsmh::Command& cmd);
    /// Outcome (computes min_ttc over all samples where the scenario has it); call once done().
    CaseResult finish();
    /// True when no future command can differ from nominal zero and no future
    /// tick can change the outcome (cut-in only): the ego is fully ahead of the
    /// target and not slower, or fully behind, not faster, and every metric
    /// safely 0; the last command nominal; no lateral motion. Only after apply().
    bool inert() const;
    /// Run the remaining calls with the nominal zero command (see inert()).
    void fast_forward();
    /// The fast path's proof obligation (cut-in, FSM, FSM-LC, FSM-H; only after apply()): no
    /// remaining index can change any output of finish(): no crash, no new reaction or steering,
    /// no larger max_pfs or max_cfs, no smaller min_ttc. Conservative: false when in doubt.
    /// The two arguments (docs/reference-simulation.md "How fsmh-sim runs it"): the case is
    /// inert() (every future command nominal), or the ego of a braking model (its speed never
    /// rises again) is behind with a gap that the remaining ticks cannot close, and every metric
    /// and TTC bound over those ticks leaves the outputs as they are.
    bool outcome_settled() const;
    /// End the case now; finish() then skips the remaining samples (see outcome_settled()).
    void settle();
    /// The fast path, right after start() (cut-in, FSM, FSM-LC, FSM-H, reset controller): run the
    /// leading indices at which the controller is provably inactive without stepping it. Inactive
    /// means every metric that can trigger the model is 0: the gap exceeds each metric's safe
    /// distance for the constant speeds of the approach, or the ego is behind the car and the JRC
    /// threat gate is closed (threat_gate_closed), each by a margin far above rounding (float32
    /// included); the controller would return nominal and keep its reset state, so the
    /// ego keeps its speed. Those samples' TTC is bounded from below and computed in finish() only
    /// if the bound does not already exceed the case's minimum. Returns the indices skipped.
    std::size_t skip_quiet_prefix();
    /// The fast path's FSM past its reaction time (no sensor): in a cut-in without traffic, run the
    /// pending control calls with fsm_braking_command_slot_zero()'s command (known_command.hpp) for as
    /// long as it gives one and the wire tick is below `tick_end`, in a tick body without the parts
    /// such a command cannot reach (apply_tick<cut_in_no_steer>); elsewhere one call with fsm_braking_command()'s
    /// command through apply(). `known` is the sweep's Command for it (fields other than the
    /// command's zero). Returns the calls run: 0 where the first is refused (the controller steps
    /// it) or the model is not the FSM. Outputs as apply().
    std::int32_t run_fsm_braking(const fsmh::Setup& setup, fsmh::fsm::State& state, fsmh::Command& known,
                                 std::int32_t tick_end);
    /// What run_reaction_wait() did.
    enum class TauRun : std::uint8_t {
        none = 0,   ///< nothing: not right after a fuzzy model's trigger, or nothing to gain
        ran = 1,    ///< ran the wait's ticks, its last one stepped; outputs as tick by tick
        rerun = 2,  ///< the controller disagreed with the ticks run: run the case again tick by tick
    };
    /// The fast path, after each apply() of a sweep without a sensor (cut-in, FSM, FSM-LC, FSM-H;
    /// `last` the command just applied): right after a trigger, run the ticks of the reaction's wait
    /// (a_x = a_y = 0: the FSM's tau while each tick is shown unsafe, FSM-LC's and FSM-H's tau stage,
    /// FSM-LC's lane check) without stepping the controller, advance its counts, and step the wait's
    /// last tick; the ticks run are stepped afterwards on a copy of the state (for max_pfs, max_cfs)
    /// unless that last tick's metrics provably bound theirs (docs/reference-simulation.md "The fast
    /// path").
    TauRun run_reaction_wait(const fsmh::Setup& setup, fsmh::AnyState& state, const fsmh::Command& last);
    /// What run_reaction_wait() has done in this case (start() clears it).
    struct WaitStats {
        std::int32_t waits = 0;      ///< waits run (each ends in one stepped tick)
        std::int32_t ticks_run = 0;  ///< ticks run without the controller
        std::int32_t replays = 0;    ///< waits whose ticks were stepped afterwards (the bound did not hold)
        std::int32_t lane_ticks_run = 0;  ///< FSM-H's lane-check ticks run without the controller
    };
    const WaitStats& wait_stats() const { return wait_stats_; }
    /// The JRC threat gate is open for the cut-in car at sample k of a laterally still ego, by a safe margin.
    bool threat_gate_open(std::size_t k) const;
    /// The JRC threat gate is closed for the cut-in car at prefix sample k, by a safe margin.
    bool threat_gate_closed(std::size_t k) const;
    /// The controller's idea of the ego's size is the simulated vehicle's (within 1e-6 m: a float32
    /// parameter's rounding). Every proof computes the controller's gaps and gates from the world's
    /// sizes, so with the ego_length_m / ego_width_m parameters set apart from them every tick runs.
    bool ego_size_matches() const;
    /// Every value of the perception at prefix sample k lies inside the input ranges (types.hpp
    /// InputRanges) by a margin over float32 rounding: a skipped tick must not be one that faults.
    bool prefix_inputs_in_range(std::size_t k) const;
    /// outcome_settled()'s second argument for a braking model still closing in on the cut-in
    /// car: while the ego is faster, its braking on PFS keeps the excess X = S(v) - (gap - margin)
    /// below a bound B, so every future PFS is at most B / W(u) and no future gap below
    /// margin + S(u) - B (docs/reference-simulation.md "How fsmh-sim runs it", the braking tail).
    struct TailBound {
        bool valid = false;
        double gap_low_m = -1.0;  ///< no future bumper gap is smaller (-1: no bound)
        double pfs_max = 1.0;     ///< no future PFS is larger
        double excess_max_m = 0.0;  ///< B: no future X is larger
    };
    TailBound braking_tail_bound() const;
    /// The braking tail's second argument: every future PFS stays below a share P of its band
    /// (X <= P W(v)) while the deceleration tracks the demand, which bounds every future PFS, gap,
    /// TTC, CFS and CFS-LC at once; true when they leave every output as it is.
    bool braking_tail_share_settles() const;
    /// FSM-LC or FSM-H completing its manoeuvre beside the car and away from it (the latched
    /// completion with the step command on unlimited actuation): true when no remaining tick can
    /// change an output (docs/reference-simulation.md "The fast path").
    bool completion_settles() const;
    /// In the braking tail, no future TTC sample lies below min_ttc (see braking_tail_bound()).
    bool tail_ttc_holds(const TailBound& tail, double min_ttc) const;
    /// The case's world. A cut-in writes its tracks as the loop reaches them (World::ensure): samples
    /// from world().filled on (but the last) are not written yet.
    const World& world() const { return w_; }

private:
    /// What apply_tick() may assume of its command and case: anything (apply()); any command in a
    /// case that cut_in_alone() accepts (apply_fast()); or, in such a case, a command that is not
    /// evasive and carries no rule flag (apply_no_steer()). Defined in runner.cpp, its only user.
    enum class CommandShape : std::uint8_t { any, cut_in_no_steer, cut_in_alone };
    template <CommandShape kShape>
    void apply_tick(const fsmh::Command& cmd);
    /// A cut-in without traffic or trace, the car the target: the cases apply_tick<cut_in_no_steer> and
    /// apply_tick<cut_in_alone> serve.
    bool cut_in_alone() const;
    /// apply() for a command that is not evasive and carries no rule flag (the fast path's waiting
    /// and computed braking commands): through apply_tick<cut_in_no_steer> where cut_in_alone().
    void apply_no_steer(const fsmh::Command& cmd);
    /// apply_tick<kShape> where cut_in_alone(), else apply(): apply_fast() and apply_no_steer().
    template <CommandShape kShape>
    void apply_where_alone(const fsmh::Command& cmd);
    /// Defined, inline, and used in runner.cpp only (as apply_tick()).
    inline void accumulate_ttc(std::size_t k);
    void run_to_next_call();
    void make_perception(std::size_t target);
    /// The perception of loop index i (make_perception() writes that of i_ into in_).
    void fill_perception(std::size_t i, std::size_t target, fsmh::Perception& in) const;
    /// fill_perception() without traffic (the target alone, in slot 0; with traffic its first part),
    /// inline for the braking run.
    void fill_perception_alone(std::size_t i, std::size_t target, fsmh::Perception& in) const {
        fill_ego(i, in);
        perceive(w_.others[target], i, in.objects[0]);
        in.left_lane_free = 1U;  // the lanes' occupancy comes from the object list (docs/models.md "Escape feasibility")
        in.right_lane_free = 1U;
    }
    /// The ego's part of the perception of loop index i.
    void fill_ego(std::size_t i, fsmh::Perception& in) const {
        const std::size_t prev = (i == 0) ? (w_.n_samples - 1) : (i - 1);  // Python v[-1] at i = 0
        const Track& e = w_.ego;
        in.ego_speed_mps = static_cast<fsmh::real_t>(e.vx[i]);
        in.ego_accel_mps2 = static_cast<fsmh::real_t>((e.vx[i] - e.vx[prev]) * rate_);
        in.ego_lat_pos_m = static_cast<fsmh::real_t>(e.y[i]);
        in.ego_lat_speed_mps = static_cast<fsmh::real_t>(e.vy[i]);
    }
    /// Vehicle o as the ego's sensor reports it at loop index i. Sensor model: a vehicle beyond the
    /// sensor's range is not reported. The default range (500 m) exceeds every distance at which a
    /// metric can be non-zero in these scenarios, so `ideal` still matches the reference.
    void perceive(const Track& o, std::size_t i, fsmh::Object& obj) const {
        const Track& e = w_.ego;
        obj.valid = (std::fabs(o.x[i] - e.x[i]) <= config_.sensor_range_m) ? 1U : 0U;
        obj.rel_x_m = static_cast<fsmh::real_t>(o.x[i] - e.x[i]);
        obj.rel_y_m = static_cast<fsmh::real_t>(o.y[i] - e.y[i]);
        obj.speed_mps = static_cast<fsmh::real_t>(o.vx[i]);
        obj.lat_speed_mps = static_cast<fsmh::real_t>(o.vy[i]);
        obj.length_m = static_cast<fsmh::real_t>(o.length_m);
        obj.width_m = static_cast<fsmh::real_t>(o.width_m);
    }
    /// After FSM-H's wait: its lane check's ticks of known command, run without the controller.
    void run_lane_check_braking(const fsmh::Setup& setup, fsmh::AnyState& state);
    /// FSM-H's lane-check tick k has PFS 1 and CFS-LC <= max_cfs, no input fault (by margins).
    bool lane_check_tick_known(const fsmh::Setup& setup, std::size_t k) const;
    void record(std::size_t i, std::int32_t target, bool called, const fsmh::Command& cmd, bool overlap);
    const ScenarioRules* rules_ = nullptr;
    bool traffic_ = false;  ///< rules_->traffic(), once per case
    SimConfig config_;
    double rate_ = 10.0;
    double jerk_step_ = 0.0;
    std::size_t i_ = 0;
    std::int32_t target_ = -1;
    std::int32_t calls_ = 0;
    bool done_ = true;
    World w_;
    bool ego_reacted_ = false;
    double lat_stop_speed_mps_ = 0.0;        ///< the model's end of a manoeuvre, for ay_sign_changes_max
    std::int32_t manoeuvre_ay_sign_ = 0;     ///< sign of the last non-zero a_y of the current manoeuvre
    std::int32_t manoeuvre_ay_changes_ = 0;  ///< its sign changes so far
    bool has_last_ = false;
    bool last_nominal_zero_ = false;  ///< the last command: phase nominal, no fault, a_x = a_y = 0
    double last_decel_mps2_ = 0.0;    ///< the last command's deceleration if braking, else 0 (a lower bound of the state's)
    bool last_completion_ = false;    ///< the last command: evasive, CFS-LC on its completion branch
    double last_lat_remaining_m_ = 0.0;  ///< the last command's lat_remaining_m
    /// Which explanation metrics are the model's max_pfs / max_cfs (nullptr: none, the rule models).
    fsmh::Metric fsmh::Explanation::*pfs_metric_ = nullptr;
    fsmh::Metric fsmh::Explanation::*cfs_metric_ = nullptr;
    fsmh::Perception in_{};
    CaseResult r_;
    std::vector<TraceRow>* trace_ = nullptr;
    fsmh::Setup setup_{};          ///< the configuration's parameters (outcome_settled() bounds)
    SimConfig prepared_{};         ///< the configuration setup_ was prepared for
    std::size_t ttc_next_ = 0;     ///< first sample not yet in r_.min_ttc
    bool settled_ = false;
    std::size_t skipped_ = 0;          ///< samples 0 .. skipped_-1 skipped by skip_quiet_prefix()
    double skipped_ttc_bound_ = 0.0;   ///< their TTC is at least this (or exactly 4, if capped)
    bool skipped_ttc_capped_ = false;
    WaitStats wait_stats_{};
};

/// Run one case in slot 0 of a transport. `trace`, if given, receives one row per loop index.
CaseResult run_case(const CaseSpec& spec, const SimConfig& config, Transport& transport,
                    std::vector<TraceRow>* trace);

/// Convenience: ideal transport with the configuration's parameters.
CaseResult run_case_ideal(const CaseSpec& spec, const SimConfig& config, std::vector<TraceRow>* trace = nullptr);

}  // namespace fsmh_sim
