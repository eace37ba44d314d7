// vantage-agent in real time (`time.mode: real_time`, the angle-aware mission): its own timer
// at 1/dt (time.dt_s / time.rate of wall time), each command from the freshest data it has,
// waiting on nobody (DESIGN.md, Time; common/realtime.hpp).
//
// Reads:  vantage/pose (its own drone's newest, by stamp: its position and every other
//         drone's), vantage/importance_patch (its newest), vantage/clock (the end)
// Writes: vantage/velocity_cmd (stamped with the step of the pose it was computed from),
//         vantage/agent_state (the same pose, the diagnostics of the step)
//
// Each firing: with a pose and a patch, u from the paper's QP at the pose's position, the
// collision barrier widened by the margin realtime.hpp derives from the pose's age; without
// one of them nothing is sent and the simulator's command time-out hovers the drone. A firing
// more than one period late counts as a deadline miss (the timer then restarts from now). The
// agent leaves when the simulator's clock says the mission is over.
#pragma once

#include "agent/links.hpp"

namespace vantage::agent {

int RunRealTimeAgent(const AgentLinks& io,
                     dds::Reader<msg::ImportancePatchPubSubType>& patch_reader);

}  // namespace vantage::agent
