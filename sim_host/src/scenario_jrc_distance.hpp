// fsmh-sim — the initial gaps of the reference's cut-out and car-following
// scenarios (docs/reference-simulation.md "Cut-out initial conditions"): each model
// starts at its own safe following distance.
#pragma once

#include "fsmh/controllers.hpp"

namespace fsmh_sim {

/// The reference's distance functions, evaluated for a default vehicle at speed v (m/s):
/// FSM (((v*0.75 + v^2/8) - v^2/14) + 2) + 2; CC driver 2 v; RSS
/// v*0.75 + (3*0.5625)/2 + (v+2.25)^2/12 - max(v-4.5, 0)^2/12 + (0.5*6)*0.5625. fsmh's
/// decisions for the models the reference does not run there: FSM-LC and FSM-H start at the
/// FSM's distance (they share its fuzzy family), Reg157 at the CC driver's 2 s time gap. Squares
/// are x*x; the reference's numpy power differs from x*x in the last bit for some speeds
/// (the car-following knife edge, docs/reference-simulation.md).
double jrc_initial_distance_m(fsmh::Model model, double speed_mps);

}  // namespace fsmh_sim
