// vantage-simulator, cao mission: the true terrain, the drones' 3-D kinematics and their
// sensors.
//
// Reads:  vantage/velocity_cmd, vantage/agent_state (arrival at waypoints, end)
// Writes: vantage/pose (x, y, z per tick), vantage/clock, vantage/observation (what each drone
//         sees, once every drone has reached the iteration's waypoint)
//
// Lockstep per tick k: publish p_k → wait for every drone's state k and command k → if every
// state says it reached waypoint i, publish observation i from p_k → p_{k+1} = p_k + sat(u)·dt,
// counting constraint violations against the true terrain → … until every agent reports done.
#pragma once

#include "simulator/links.hpp"

namespace vantage::simulator {

int RunCaoSimulator(const SimulatorLinks& io);

}  // namespace vantage::simulator
