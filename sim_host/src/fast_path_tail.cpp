// fsmh-sim — the fast path's braking tail (docs/reference-simulation.md "The fast path"): FSM and
// FSM-H braking on PFS behind a slower cut-in car, whose remaining ticks the two arguments here
// bound without stepping them.
#include <algorithm>
#include <cmath>
#include <limits>

#include "fsmh_sim/scenario.hpp"

#include "fast_path_common.hpp"

namespace fsmh_sim {

using fast_path::pfs_safe_distance_m;

CaseRunner::TailBound CaseRunner::braking_tail_bound() const {
    // The braking tail of FSM and FSM-H after a cut-in: the ego behind the car, faster, braking
    // on PFS (eq. 3 with CFS = 0, eq. 7), both laterally still. Notation: v the ego's speed, u
    // the car's (constant), b = b_comf, g the bumper gap, S(v) = v tau + v^2/(2b) - u^2/(2 b_lead)
    // + d_margin and W(v) = S(v) - U(v) = v^2 (1/(2b) - 1/(2 b_max)) + d_margin, so that on the
    // ramp PFS = X/W with X = S(v) - (g - m). The speed never rises (a_x <= 0 once reacted), so
    // X(k+1) <= X(k) + (v(k+1) - u) dt, and while v(k+1) > u braking lowers S by at least
    // d(k) dt (tau + u/b). Claim: X <= B at every future tick, for B >= X now with
    //   du dt + W(v) (need/b + e) <= B,  need = du / (tau + u/b) <= min(rise per tick, cap),
    // du = v - u now (an upper bound of every future du). Induction: if X(k) <= B - du dt, one
    // tick adds at most du dt; otherwise PFS(k) >= (B - du dt)/W(v) - e >= need/b, so the
    // ramped deceleration is at least min(rise, cap, b PFS) >= need and the tick's braking
    // takes back at least the du dt it closes. Once v <= u, X and W fall together by at least
    // the same amount and PFS = X/W <= 1 cannot rise. Hence PFS <= B/W(u) + e for every future
    // tick (W grows with v) and g >= m + S(u) - B (S grows with v; the gap grows once v <= u).
    // e = 1e-3 covers the controller's rounding of its inputs (float32 included); the metres
    // get 1 mm. Everything else stays with outcome_settled(): CFS, CFS-LC and TTC on the gap
    // bound, and the deceleration that the bound on PFS demands against min_brake_ax.
    TailBound t{};
    const std::size_t i = i_;
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    const fsmh::Params& p = setup_.params;
    const double v = e.vx[i];
    const double u = o.vx[i];
    const double du = v - u;
    if (!(du > 0.0) || !(r_.min_brake_ax < 0.0) || (o.vy[i] > 0.0)) {
        return t;  // not closing, or never braked (the delay may still be running)
    }
    // The threat gate stays open (ramp) while the footprints overlap laterally. The cut-in's
    // lateral speed is never positive (it moves into the ego's lane and stops there,
    // scenario_cut_in.cpp), so its y is monotone and |dy| over the remaining samples is at most
    // the larger of now and the last sample's (the ego stays at its y).
    const double dy_max_m = std::max(std::fabs(o.y[i] - e.y[i]), std::fabs(o.y[w_.n_samples - 1U] - e.y[i]));
    const double lat_gap_max_m = (dy_max_m - e.width_m / 2.0) - o.width_m / 2.0;
    if (!(lat_gap_max_m < -1e-3)) {
        return t;
    }
    const double b = static_cast<double>(p.b_comf_mps2);
    const double b_max = static_cast<double>(p.b_max_mps2);
    const double tau = static_cast<double>(p.tau_s);
    const double d_margin = static_cast<double>(p.d_margin_m);
    if (!(b > 0.0) || !(b_max >= b) || !(d_margin > 0.0) || !(tau >= 0.0)) {
        return t;
    }
    const double dt = 1.0 / rate_;
    auto safe_m = [&](double s) { return pfs_safe_distance_m(p, s, u); };
    auto band_m = [&](double s) { return s * s / (2.0 * b) - s * s / (2.0 * b_max) + d_margin; };
    const double need = du / (tau + u / b);
    // The JRC ramp (FSM; FSM-H optionally) raises the deceleration by at most `rise` per tick:
    // from the state's last deceleration (never negative) it reaches `need` within K ticks of
    // a demand at least `need`, and from the last commanded one within K0 ticks; until then each
    // tick may still add du dt to X. Without the ramp the demand applies at once (K = K0 = 0).
    const bool ramped = (config_.model == fsmh::Model::fsm) || (p.fsm_h_brake_rise_limited != 0U);
    const double rise = static_cast<double>(setup_.decel_rise_per_tick_mps2);
    constexpr double kPfsEps = 1e-3;
    constexpr double kDistEps_m = 1e-3;
    if (!(need * (1.0 + 1e-6) < static_cast<double>(p.decel_cap_mps2)) || !(need * (1.0 + 1e-6) < b) ||
        (ramped && !(rise > 0.0))) {
        return t;
    }
    const double ramp_ticks = ramped ? std::ceil(need * (1.0 + 1e-6) / rise) : 0.0;
    const double ramp_ticks_now =
        ramped ? std::ceil(std::max(need * (1.0 + 1e-6) - last_decel_mps2_, 0.0) / rise) : 0.0;
    // X above `threshold` means PFS >= need/b + the rounding slack, so a demand of at least need.
    const double threshold = band_m(v) * (need / b + kPfsEps);
    const double gap = (o.x[i] - e.x[i]) - (e.length_m + o.length_m) / 2.0;
    const double excess_now = safe_m(v) - (gap - static_cast<double>(p.pfs_gap_margin_m));
    const double bound = std::max(excess_now + ramp_ticks_now * du * dt + kDistEps_m,
                                  threshold + (ramp_ticks + 1.0) * du * dt) *
                             (1.0 + 1e-9) +
                         kDistEps_m;
    const double w_u = band_m(u);
    t.valid = true;
    t.excess_max_m = bound;
    t.pfs_max = bound / w_u + kPfsEps;
    t.gap_low_m = static_cast<double>(p.pfs_gap_margin_m) + safe_m(u) - bound - kDistEps_m;
    return t;
}

bool CaseRunner::braking_tail_share_settles() const {
    // The braking tail of FSM and FSM-H (docs/reference-simulation.md "The fast path", the braking
    // tail's second argument): the ego behind the car, faster, reacted and braking on PFS, laterally
    // still (the caller checks the last three). Notation as in braking_tail_bound(): v the ego's speed, u the
    // car's (constant), b = b_comf, g the bumper gap, m the PFS gap margin, S(v) the PFS safe
    // distance, W(v) = S - U = v^2 (1/(2b) - 1/(2 b_max)) + d_margin the band, X = S(v) - (g - m),
    // so that PFS = min(max(X/W, 0), 1) while the threat gate is open.
    //
    // Claim: Y = X - P W(v) <= 0 at every future tick, for a share P chosen below. One tick with the
    // commanded deceleration a (v' = v - a dt, the gap closes by (v' - u) dt) changes Y by
    //   dY = dt [(v' - u) - a c],  c = tau + vbar (1/b - P (1/b - 1/b_max)) >= tau + kappa v',
    // kappa = 1/b - P (1/b - 1/b_max) >= 0, vbar the mean of v and v'. Since (v' - u)/(tau + kappa v')
    // grows with v' and the speed never rises, a >= need = du / (tau + kappa v_now) gives dY <= 0,
    // and a smaller a gives dY <= dt du (1 - a/need). The deceleration follows the demand b PFS
    // exactly ("tracking", shown below), and the controller's PFS is within e of X/W, so with
    // q = X/W: q >= q_top = need/b + e demands at least need (dY <= 0); q below it leaves
    // Y' <= (q - P) W(u) + dt du (1 - b (q - e)/need)+, largest at q = e or q = q_top (a convex
    // function of q), so (P - e) W(u) >= dt du + s and (P - q_top) W(u) >= s keep Y' <= -s. With
    // Y <= -s now, Y <= 0 follows for every future tick. Once v <= u, dY <= 0 for any a >= 0.
    // Above the band (P > 1: PFS saturated at 1) the same holds while need <= b (1 - e): PFS = 1
    // then demands b >= need. need grows with P, so P is found by iterating P = max(floor, q_top(P)
    // + s/W(u)) downwards from q_top(1), each iterate satisfying both conditions.
    //
    // Tracking (the JRC ramp min(previous + rise, cap, demand); FSM-H's own eq. 7 braking applies
    // the demand at once, its FSM-like escalation ramps): this tick's demand b min(q, 1) (+ e) is
    // within one rise of the last commanded deceleration (a lower bound of the state's), and between
    // ticks PFS rises by at most dY/W(v) + 2e <= dt du/W(u) + 2e (X/W - X'/W' <= dY/W' while X <= P W
    // and W falls with v), so b (dt du/W(u) + 2e) <= rise keeps every later demand within reach.
    // On a tick with PFS 0 (nominal) the state keeps a deceleration >= 0 = the demand.
    //
    // The gate stays open: the car overlaps laterally now, or approaches the ego's lane at constant
    // lateral speed with t_lat = lat_gap/closing at most the pass time gross/du (+ the gate's time
    // margin); t_lat falls by dt per tick and gross/du by at most dt (gross closes by du' dt, du' <=
    // du), so the margin never shrinks; its end position overlaps the ego.
    //
    // Consequences for every future tick (v in [u, v_now]; the gap grows once v <= u):
    // g >= G(v) = m + S(v) - P W(v), a quadratic in v. No crash: G > 0 at both ends (G is increasing
    // or concave). PFS <= P + e, so max_pfs is final if P + e <= max_pfs or max_pfs = 1. The
    // deceleration is the demand b PFS <= the largest PFS's demand. TTC: h - T du >= G(v) +
    // (L_c - L_e)/2 - T (v - u) > 0 at its minimum over the interval. CFS (FSM; FSM-H's FSM-like
    // braking) is 0 while G(v) exceeds du tau + du^2/(2b) (a concave margin: both ends) and
    // tau^2 a_max/2 (the crisp branch); CFS-LC (FSM-H, which alone could start steering) while G(v)
    // exceeds du (tau + t_reach), at the minimum of a quadratic.
    // e = 1e-3 covers the controller's rounding of its inputs (float32 included), s = 1 mm the metres.
    if (trace_ != nullptr) {
        return false;
    }
    const std::size_t i = i_;
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    const fsmh::Params& p = setup_.params;
    const double v = e.vx[i];
    const double u = o.vx[i];
    const double du = v - u;
    const double min_ttc = r_.min_ttc;
    if (!(du > 0.0) || !(u > 0.0) || !(r_.min_brake_ax < 0.0) || (o.vy[i] > 0.0) || !(min_ttc <= 4.0)) {
        return false;  // not closing, never braked, or no finite minimum TTC to hold (NaN fails too)
    }
    const double b = static_cast<double>(p.b_comf_mps2);
    const double b_max = static_cast<double>(p.b_max_mps2);
    const double tau = static_cast<double>(p.tau_s);
    const double d_margin = static_cast<double>(p.d_margin_m);
    const double m = static_cast<double>(p.pfs_gap_margin_m);
    const double cap = static_cast<double>(p.decel_cap_mps2);
    const double rise = static_cast<double>(setup_.decel_rise_per_tick_mps2);
    constexpr double kPfsEps = 1e-3;
    constexpr double kDistEps_m = 1e-3;
    constexpr double kEps_m = 1e-6;
    if (!(b > 0.0) || !(b_max > b) || !(d_margin > 0.0) || !(tau >= 0.0) || !(rise > 0.0) ||
        !(b * (1.0 + 2.0 * kPfsEps) < cap)) {
        return false;
    }
    // The gate.
    const auto lat_gap_m = [&](std::size_t k) {
        return (std::fabs(o.y[k] - e.y[i]) - e.width_m / 2.0) - o.width_m / 2.0;
    };
    if (!(lat_gap_m(w_.n_samples - 1U) < -1e-3)) {
        return false;
    }
    const double lat_gap_now_m = lat_gap_m(i);
    if (!(lat_gap_now_m < -1e-3)) {
        const double dy = o.y[i] - e.y[i];
        const double closing_mps = (dy < 0.0) ? o.vy[i] : -o.vy[i];
        if (!(closing_mps > 0.01)) {
            return false;
        }
        // Margins for the controller's rounding: 1e-4 relative, 1e-4 m/s on du, 1 ms.
        constexpr double kRel = 1e-4;
        const double gross_m = (std::fabs(o.x[i] - e.x[i]) + e.length_m / 2.0) + o.length_m / 2.0;
        const double gate_margin_s = static_cast<double>(p.gate_time_margin_s);
        if (!((lat_gap_now_m / closing_mps) * (1.0 + kRel) + 1e-3 <=
              gross_m * (1.0 - kRel) / (du + 1e-4) + gate_margin_s * (1.0 - kRel))) {
            return false;
        }
    }
    // The share P.
    const double dt = 1.0 / rate_;
    const auto band_m = [&](double s) { return s * s / (2.0 * b) - s * s / (2.0 * b_max) + d_margin; };
    const double gap = (o.x[i] - e.x[i]) - (e.length_m + o.length_m) / 2.0;
    const double w_now = band_m(v);
    const double w_u = band_m(u);
    const double excess_m = pfs_safe_distance_m(p, v, u) - (gap - m);
    const auto need_at = [&](double share) {
        const double kappa = 1.0 / b - share * (1.0 / b - 1.0 / b_max);
        return (kappa >= 0.0) ? du / (tau + kappa * v) * (1.0 + 1e-5) : std::numeric_limits<double>::infinity();
    };
    const auto share_needed = [&](double share) {
        return (need_at(share) / b + kPfsEps + kDistEps_m / w_u) * (1.0 + 1e-9);
    };
    const double share_floor =
        std::max((excess_m + kDistEps_m) / w_now, kPfsEps + (dt * du + kDistEps_m) / w_u) * (1.0 + 1e-9);
    double share = std::max(share_floor, share_needed(1.0));
    if (share > 1.0) {
        if (!(share_needed(share) <= share) || !(need_at(share) / b + kPfsEps <= 1.0)) {
            return false;
        }
    } else {
        for (int it = 0; it < 2; ++it) {
            share = std::max(share_floor, share_needed(share));
        }
    }
    // Tracking.
    const double q_now = excess_m / w_now;
    if (!(b * (std::min(q_now, 1.0) + kPfsEps) * (1.0 + 1e-6) <= last_decel_mps2_ + rise * (1.0 - 1e-6)) ||
        !(b * (dt * du / w_u + 2.0 * kPfsEps + 2e-6) <= rise * (1.0 - 1e-6))) {
        return false;
    }
    // The outputs.
    const auto gap_low_m = [&](double s) { return m + pfs_safe_distance_m(p, s, u) - share * band_m(s); };
    if (!(gap_low_m(u) > kDistEps_m) || !(gap_low_m(v) > kDistEps_m)) {
        return false;  // a crash stays possible
    }
    if (!((r_.max_pfs >= 1.0) || (share + kPfsEps <= r_.max_pfs))) {
        return false;
    }
    // Every future deceleration is a demand b PFS: at most the largest PFS's (computed as the
    // controller computes it; rounding is monotone) and at most b (P + e) (with 1e-6 for the product).
    const fsmh::real_t peak_demand_mps2 = static_cast<fsmh::real_t>(r_.max_pfs) * p.b_comf_mps2;
    if (!(static_cast<double>(peak_demand_mps2) <= -r_.min_brake_ax) &&
        !(b * (share + kPfsEps) * (1.0 + 1e-6) <= -r_.min_brake_ax)) {
        return false;  // the ramp may still be on its way to a larger deceleration
    }
    const double alpha = (1.0 - share) / (2.0 * b) + share / (2.0 * b_max);  // G's v^2 coefficient
    const auto lowest_at = [&](double vertex) { return (alpha > 0.0) ? std::max(u, std::min(v, vertex)) : u; };
    const auto ttc_margin_m = [&](double s) {
        return gap_low_m(s) + (o.length_m - e.length_m) / 2.0 - min_ttc * (s - u);
    };
    if (!(ttc_margin_m(lowest_at((min_ttc - tau) / (2.0 * alpha))) > kEps_m) || !(ttc_margin_m(v) > kEps_m)) {
        return false;
    }
    const double a_max = std::max(cap, b);
    if (!(gap_low_m(u) > tau * tau * a_max / 2.0 + kEps_m) ||
        !(gap_low_m(v) > du * tau + du * du / (2.0 * b) + kEps_m)) {
        return false;
    }
    if (config_.model == fsmh::Model::fsm_h) {
        const double t_reach = static_cast<double>(setup_.t_reach_rest_comf_s);
        const auto lc_margin_m = [&](double s) { return gap_low_m(s) - (s - u) * (tau + t_reach); };
        if (!(lc_margin_m(lowest_at(t_reach / (2.0 * alpha))) > kEps_m) || !(lc_margin_m(v) > kEps_m)) {
            return false;
        }
    }
    return true;
}

bool CaseRunner::tail_ttc_holds(const TailBound& tail, double min_ttc) const {
    // In the braking tail no future sample's TTC is below min_ttc (<= 4, the cap): a sample with
    // du <= 0 has TTC 4 (docs "Outputs per case"), and one with du > 0 has v in (u, v_now] and
    // h = g + (L_c - L_e)/2 >= m + S(v) - B + (L_c - L_e)/2 (braking_tail_bound), so
    // h - T du >= f(v) = m + S(v) - B + (L_c - L_e)/2 - T (v - u), convex in v, minimal at
    // v = b (T - tau) clamped to [u, v_now]. f > 1e-6 m there gives h/du > T by far more than rounding.
    if (!tail.valid || !(min_ttc <= 4.0)) {
        return false;
    }
    const std::size_t i = i_;
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    const fsmh::Params& p = setup_.params;
    const double v_now = e.vx[i];
    const double u = o.vx[i];
    const double b = static_cast<double>(p.b_comf_mps2);
    const double tau = static_cast<double>(p.tau_s);
    const double v_worst = std::max(u, std::min(v_now, b * (min_ttc - tau)));
    const double safe_worst_m = pfs_safe_distance_m(p, v_worst, u);
    const double f_min = static_cast<double>(p.pfs_gap_margin_m) + safe_worst_m - tail.excess_max_m +
                         (o.length_m - e.length_m) / 2.0 - min_ttc * (v_worst - u);
    return f_min > 1e-6;
}

}  // namespace fsmh_sim
