// fsmh-sim — trace CSV and phase timeline.
#include "fsmh_sim/trace.hpp"

#include <cstdio>

#include "fsmh_sim/sweep.hpp"

namespace fsmh_sim {

const char* branch_name(fsmh::Branch branch) {
    switch (branch) {
        case fsmh::Branch::not_evaluated:
            return "not_evaluated";
        case fsmh::Branch::no_target:
            return "no_target";
        case fsmh::Branch::gate_ahead:
            return "gate_ahead";
        case fsmh::Branch::gate_lateral:
            return "gate_lateral";
        case fsmh::Branch::not_closing:
            return "not_closing";
        case fsmh::Branch::safe:
            return "safe";
        case fsmh::Branch::ramp:
            return "ramp";
        case fsmh::Branch::unsafe:
            return "unsafe";
        case fsmh::Branch::crisp:
            return "crisp";
        case fsmh::Branch::completion:
            return "completion";
    }
    return "unknown";
}

const char* rule_quantity_name(fsmh::RuleQuantity q) {
    switch (q) {
        case fsmh::RuleQuantity::none:
            return "none";
        case fsmh::RuleQuantity::gap_m:
            return "gap_m";
        case fsmh::RuleQuantity::lat_gap_m:
            return "lat_gap_m";
        case fsmh::RuleQuantity::ttc_s:
            return "ttc_s";
    }
    return "unknown";
}

namespace {
void metric_cells(std::string& out, const fsmh::Metric& m) {
    out += ',' + format_double(static_cast<double>(m.value)) + ',' + format_double(static_cast<double>(m.dist_m)) +
           ',' + format_double(static_cast<double>(m.safe_dist_m)) + ',' +
           format_double(static_cast<double>(m.unsafe_dist_m)) + ',' + branch_name(m.branch);
}
}  // namespace

std::string trace_csv(const std::vector<TraceRow>& rows) {
    std::string out =
        "index,time_s,time_from_cutin_s,ego_x_m,ego_y_m,ego_vx_mps,ego_vy_mps,ego_ax_mps2,ego_ay_mps2,"
        "cut_x_m,cut_y_m,cut_vx_mps,cut_vy_mps,target_present,rel_x_m,rel_y_m,ego_accel_seen_mps2,"
        "target_length_m,target_width_m,left_lane_free,right_lane_free,"
        "cmd_ax_mps2,cmd_ay_mps2,phase,faults,"
        "pfs,pfs_dist_m,pfs_safe_m,pfs_unsafe_m,pfs_branch,"
        "cfs,cfs_dist_m,cfs_safe_m,cfs_unsafe_m,cfs_branch,"
        "pfs_lc,pfs_lc_dist_m,pfs_lc_safe_m,pfs_lc_unsafe_m,pfs_lc_branch,"
        "cfs_lc,cfs_lc_dist_m,cfs_lc_safe_m,cfs_lc_unsafe_m,cfs_lc_branch,"
        "lat_remaining_m,lat_stop_comf_m,lat_stop_evasive_m,brake_demand_mps2,ticks_left,escape_sign,"
        "escape_blocked,reacted,overlap,"
        "rule_value,rule_threshold,rule_quantity,rule_branch,large_ttc,called,target,"
        "pfs_object,cfs_object,lat_object,rule_object,blocking_object,brake_committed,n_objects,"
        "obj1_rel_x_m,obj1_rel_y_m,obj1_speed_mps,obj2_rel_x_m,obj2_rel_y_m,obj2_speed_mps\n";
    for (const TraceRow& r : rows) {
        const fsmh::Command& c = r.command;
        out += std::to_string(r.index);
        for (double v : {r.time_s, r.time_from_cutin_s, r.ego_x_m, r.ego_y_m, r.ego_vx_mps, r.ego_vy_mps,
                         r.ego_ax_mps2, r.ego_ay_mps2, r.cut_x_m, r.cut_y_m, r.cut_vx_mps, r.cut_vy_mps}) {
            out += ',' + format_double(v);
        }
        out += ',' + std::to_string(r.perception.objects[0].valid);
        out += ',' + format_double(static_cast<double>(r.perception.objects[0].rel_x_m));
        out += ',' + format_double(static_cast<double>(r.perception.objects[0].rel_y_m));
        out += ',' + format_double(static_cast<double>(r.perception.ego_accel_mps2));
        // The rest of what the controller was given (a bench client replaying the
        // trace needs every perception field): target size and adjacent lanes.
        out += ',' + format_double(static_cast<double>(r.perception.objects[0].length_m));
        out += ',' + format_double(static_cast<double>(r.perception.objects[0].width_m));
        out += ',' + std::to_string(r.perception.left_lane_free);
        out += ',' + std::to_string(r.perception.right_lane_free);
        out += ',' + format_double(static_cast<double>(c.ax_mps2)) + ',' +
               format_double(static_cast<double>(c.ay_mps2)) + ',' + fsmh::phase_name(c.phase) + ',' +
               std::to_string(c.faults);
        metric_cells(out, c.why.pfs);
        metric_cells(out, c.why.cfs);
        metric_cells(out, c.why.pfs_lc);
        metric_cells(out, c.why.cfs_lc);
        out += ',' + format_double(static_cast<double>(c.why.lat_remaining_m)) + ',' +
               format_double(static_cast<double>(c.why.lat_stop_comf_m)) + ',' +
               format_double(static_cast<double>(c.why.lat_stop_evasive_m)) + ',' +
               format_double(static_cast<double>(c.why.brake_demand_mps2)) + ',' + std::to_string(c.why.ticks_left) +
               ',' + std::to_string(c.why.escape_sign) + ',' + std::to_string(c.why.escape_blocked) + ',' +
               std::to_string(c.why.reacted) + ',' + (r.overlap ? "1" : "0");
        out += ',' + format_double(static_cast<double>(c.why.rule.value)) + ',' +
               format_double(static_cast<double>(c.why.rule.threshold)) + ',' + rule_quantity_name(c.why.rule.quantity) +
               ',' + branch_name(c.why.rule.branch) + ',' + std::to_string(c.why.rule.large_ttc) + ',' +
               (r.called ? "1" : "0") + ',' + std::to_string(r.target);
        // Which object slot decided each part (-1: none), and the objects beyond slot 0 (traffic).
        for (std::uint8_t slot : {c.why.pfs_object, c.why.cfs_object, c.why.lat_object, c.why.rule_object,
                                  c.why.blocking_object}) {
            out += ',' + ((slot == fsmh::kNoObject) ? std::string("-1") : std::to_string(slot));
        }
        out += ',' + std::to_string(c.why.brake_committed);
        int n_objects = 0;
        for (const fsmh::Object& o : r.perception.objects) {
            n_objects += (o.valid != 0U) ? 1 : 0;
        }
        out += ',' + std::to_string(n_objects);
        for (std::size_t slot = 1; slot <= 2; ++slot) {
            const fsmh::Object& o = r.perception.objects[slot];
            if (o.valid != 0U) {
                out += ',' + format_double(static_cast<double>(o.rel_x_m)) + ',' +
                       format_double(static_cast<double>(o.rel_y_m)) + ',' + format_double(static_cast<double>(o.speed_mps));
            } else {
                out += ",,,";
            }
        }
        out += '\n';
    }
    return out;
}

std::string phase_timeline(const std::vector<TraceRow>& rows) {
    std::string out;
    char line[256];
    std::snprintf(line, sizeof(line), "%-6s %9s %13s  %-11s %9s %9s\n", "tick", "t_sim_s", "t_from_cutin_s", "phase",
                  "ax_mps2", "ay_mps2");
    out += line;
    for (std::size_t k = 0; k < rows.size(); ++k) {
        const TraceRow& r = rows[k];
        const bool changed = (k == 0) || (rows[k - 1].command.phase != r.command.phase);
        const bool collision_start = r.overlap && ((k == 0) || !rows[k - 1].overlap);
        if (changed) {
            std::snprintf(line, sizeof(line), "%-6d %9.2f %13.2f  %-11s %9.3f %9.3f\n", r.index, r.time_s,
                          r.time_from_cutin_s, fsmh::phase_name(r.command.phase),
                          static_cast<double>(r.command.ax_mps2), static_cast<double>(r.command.ay_mps2));
            out += line;
        }
        if (collision_start) {
            std::snprintf(line, sizeof(line), "%-6d %9.2f %13.2f  %-11s (first overlap, du %.3f m/s)\n", r.index,
                          r.time_s, r.time_from_cutin_s, "COLLISION", r.ego_vx_mps - r.cut_vx_mps);
            out += line;
        }
    }
    return out;
}

}  // namespace fsmh_sim
