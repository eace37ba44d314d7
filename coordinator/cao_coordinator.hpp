// vantage-coordinator, cao mission: the measured cost and the optimiser (Renzaglia et al. 2012).
//
// Reads:  vantage/observation (what each drone's sensor saw at the end of an iteration)
// Writes: vantage/mission, vantage/waypoint (each drone's next position; transient-local),
//         vantage/metrics
//
// Iteration i, once every drone's observation i is here: add the reports to the map of
// reported terrain, measure J̄ (3.11), record the row, ask the optimiser for X_{i+1} (judged
// feasible from reported terrain only) and publish each drone's waypoint. After the last
// iteration the waypoints are final (stay where you are) and the summary is written.
//
// The coordinator knows nothing of the terrain but what the sensors report; it reads the
// terrain only for its grid (cell indices of the reports) and for the ceiling, an evaluation
// figure of the run record that the optimiser never sees.
#pragma once

#include "common/scenario.hpp"
#include "coordinator/coordinator_node.hpp"

namespace vantage::coordinator {

int RunCaoCoordinator(const CoordinatorOptions& options, const config::Scenario& s);

}  // namespace vantage::coordinator
