"""Models, scenario families and the fixed numbers the report uses.

The scenarios and their cases.csv columns are fsmh-sim's (README "fsmh-sim", docs/reference-simulation.md
"Outputs per case", "What the cut-out records", "What car-following records", "The occupied cut-in").
"""

# Every model fsmh-sim runs, in its canonical order (the order of tables and legends).
MODELS = ["fsm", "fsm-lc", "fsm-h", "cc-driver", "rss", "reg157"]
# The models the paper (and its illustrative case) is about.
FSM_FAMILY = ["fsm", "fsm-lc", "fsm-h"]
# The models with a lateral decision: only they steer, so only they have a switch TTC.
LATERAL_MODELS = ["fsm-lc", "fsm-h"]
LABEL = {"fsm": "FSM", "fsm-lc": "FSM-LC", "fsm-h": "FSM-H", "cc-driver": "CC driver", "rss": "RSS",
         "reg157": "Reg157"}
COLOR = {"fsm": "#505050", "fsm-lc": "#1f77b4", "fsm-h": "#e6550d", "cc-driver": "#2ca02c", "rss": "#9467bd",
         "reg157": "#8c564b"}
# Line style and marker per model in the comparison plots: the FSM family solid, the regulation's
# reference models (CC driver, RSS, Reg157) dashed.
LINESTYLE = {"fsm": "-", "fsm-lc": "-", "fsm-h": "-", "cc-driver": "--", "rss": "--", "reg157": "--"}
MARKER = {"fsm": "o", "fsm-lc": "s", "fsm-h": "D", "cc-driver": "^", "rss": "v", "reg157": "P"}
CUTIN_COLOR = "#b2182b"

# The outcome columns every scenario's cases.csv has (fsmh-sim's outputs_csv.cpp, README "fsmh-sim").
COMMON_COLUMNS = ["model", "crash", "crash_type", "crash_step", "impact_speed_ego", "impact_speed_rel", "react_step",
                  "max_pfs", "max_cfs", "min_ttc", "steered", "pfs_only", "switch_step", "switch_ttc",
                  "cfs_lc_steered", "case_id"]


class Scenario:
    """One scenario family: its grid columns, its extra columns and how the report names things."""

    def __init__(self, name, title, grid_columns, extra_columns, speed_column, by_key, by_speed_key, speed_label,
                 other_vehicle, crash_with_values, map_rows, map_cols, extra_bool=(), extra_numeric=()):
        self.name = name
        self.title = title                      # "the UN R157 cut-in"
        self.grid_columns = grid_columns        # the case parameters, under the reference's names
        self.extra_columns = extra_columns      # the scenario's own outcome columns (required)
        self.speed_column = speed_column        # the speed the crash tables are keyed by (km/h)
        self.by_key = by_key                    # summary.json: models.M.<by_key>
        self.by_speed_key = by_speed_key        # ... each entry's speed key
        self.speed_label = speed_label          # axis label of that speed
        self.other_vehicle = other_vehicle      # what the ego meets first: "cut-in", "cut-out vehicle", "lead"
        self.crash_with_values = crash_with_values  # allowed non-blank crash_with values
        self.map_rows = map_rows                # (column, axis label) of the crash-rate map's rows
        self.map_cols = map_cols                # ... and of its columns
        self.extra_bool = list(extra_bool)
        self.extra_numeric = list(extra_numeric)

    def required_columns(self):
        """Every column cases.csv must have (in the order a missing-column message lists them)."""
        return COMMON_COLUMNS[:1] + self.grid_columns + COMMON_COLUMNS[1:] + self.extra_columns


SCENARIOS = {
    "cut-in": Scenario(
        "cut-in", "the UN R157 cut-in", ["ego_kmh", "cutin_kmh", "long_dist", "lat_vel"], [], "ego_kmh", "by_ego_kmh",
        "ego_kmh", "ego speed (km/h)", "cut-in", [], ("ego_kmh", "ego speed (km/h)"),
        ("cutin_kmh", "cut-in speed (km/h)")),
    "cut-out": Scenario(
        "cut-out", "the UN R157 cut-out", ["velocity", "front_distance", "lateral_velocities"],
        ["crash_with", "crash_front", "crash_front_step", "initial_distance", "first_control_step", "end_step",
         "jrc_pfs", "jrc_cfs"], "velocity", "by_velocity_kmh", "velocity_kmh",
        "velocity of the ego and the cut-out vehicle (km/h)", "cut-out vehicle", ["cut_out", "stopped"],
        ("velocity", "velocity (km/h)"), ("front_distance", "front distance: cut-out vehicle to stopped car (m)"),
        extra_bool=["crash_front"], extra_numeric=["initial_distance", "crash_front_step"]),
    "car-following": Scenario(
        "car-following", "the UN R157 car-following with a braking lead", ["max_deceleration", "velocity"],
        ["crash_with", "initial_distance", "speed_difference", "end_step"], "velocity", "by_velocity_kmh",
        "velocity_kmh", "velocity of the ego and the lead (km/h)", "lead", ["lead"],
        ("max_deceleration", "lead's deceleration (g)"), ("velocity", "velocity (km/h)"),
        extra_numeric=["initial_distance", "speed_difference"]),
    # fsmh's extension, not the reference's (docs/reference-simulation.md "The occupied cut-in"): the cut-in with
    # vehicles in the adjacent lanes; the escape lane is the right lane.
    "cut-in-occupied": Scenario(
        "cut-in-occupied", "the UN R157 cut-in with the escape lane occupied",
        ["ego_kmh", "cutin_kmh", "long_dist", "lat_vel", "occupied_lanes", "occupant_dx", "occupant_dv"],
        ["crash_with"], "ego_kmh", "by_ego_kmh", "ego_kmh", "ego speed (km/h)", "cut-in",
        ["cut_in", "right_lane", "left_lane"], ("ego_kmh", "ego speed (km/h)"), ("cutin_kmh", "cut-in speed (km/h)")),
}
SCENARIO_NAMES = ["cut-in", "cut-out", "car-following", "cut-in-occupied"]
# The scenarios that are the cut-in's world (its grid columns, its figures over gap and relative speed, min TTC).
CUT_IN_FAMILY = ["cut-in", "cut-in-occupied"]
# The occupied cut-in's vehicles besides the cut-in (cases.csv crash_with), and its occupancy groups
# (cases.csv occupied_lanes: 0 none, 1 the escape lane, 2 both adjacent lanes).
OCCUPANTS = ["right_lane", "left_lane"]
OCCUPANCY_GROUPS = {0: "free", 1: "escape lane", 2: "both lanes"}
# A summary.json without a "scenario" key comes from a sweep before the other scenarios existed.
DEFAULT_SCENARIO = "cut-in"

TRACE_COLUMNS = ["time_s", "time_from_cutin_s", "ego_x_m", "ego_y_m", "ego_vx_mps", "ego_vy_mps", "ego_ax_mps2",
                 "ego_ay_mps2", "cut_x_m", "cut_y_m", "cut_vx_mps", "cut_vy_mps", "cmd_ax_mps2", "cmd_ay_mps2",
                 "phase", "pfs", "cfs", "pfs_lc", "cfs_lc", "overlap"]

# The illustrative hard cut-in of the paper (docs/models.md, "What the paper reports").
ILLUSTRATIVE = {"ego": 130.0, "cutin": 50.0, "dist": 50.0, "lat": 1.0}
# Vehicle footprint and lane width (docs/reference-simulation.md; Params::lane_width_m).
VEH_LENGTH_M = 4.3
VEH_WIDTH_M = 1.9
LANE_WIDTH_M = 3.5
# Cases per ego speed in the paper's grid (1,200 per cut-in speed below the ego speed; docs/models.md
# "crashes of 7200..14400 cases"), used to compare rates when the sweep is not the full paper grid.
PAPER_CASES_BY_EGO = {70: 7200, 80: 8400, 90: 9600, 100: 10800, 110: 12000, 120: 13200, 130: 14400}

PHASES = ["nominal", "perceiving", "braking", "lane_check", "evasive", "fault"]
PHASE_COLOR = {"nominal": "#f0f0f0", "perceiving": "#fdd84a", "braking": "#e34a33", "lane_check": "#9e9ac8",
               "evasive": "#31a354", "fault": "#000000"}

DPI = 110
