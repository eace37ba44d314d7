// vantage-coordinator, cao mission: the measured cost and the optimiser (Renzaglia et al. 2012).
//
// Reads:  vantage/observation (what each drone's sensor saw at the end of an iteration, and
//         whether the drone is in the lockstep), vantage/agent_state (liveliness only: when an
//         agent is lost, for the run record)
// Writes: vantage/mission, vantage/waypoint (each drone's next position; transient-local),
//         vantage/metrics
//
// Iteration i, once every drone's observation i is here: add the reports to the map of
// reported terrain, measure J̄ (3.11), record the row, ask the optimiser for X_{i+1} (judged
// feasible from reported terrain only) and publish each drone's waypoint. After the last
// iteration the waypoints are final (stay where you are) and the summary is written.
//
// Faults: a robot whose observation says member = false (its agent lost; the simulator hovers
// it) is frozen in the optimiser, which keeps it where it is and makes the next configuration
// feasible around it; when its observation says member again (a restarted agent), it is
// unfrozen and CAO moves it from where it hovered. Each change is in the write-ahead log and in
// summary.json's `faults` (agent_lost, agent_rejoined).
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
