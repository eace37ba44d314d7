// The lockstep coordinator's durable parts (coordinator_node.hpp): what its write-ahead log
// says of a tick, and the snapshot of everything the fold reads and writes.
//
// coordinator.wal: after the mission record, before each tick is folded, the tick's inputs
// (kWalTick: k, n, then per drone whether its state arrived, its position — the state's, or the
// hover pose's — and the diagnostics of its step k − 1, then the simulator's count of unsafe
// steps up to p_k); the wall time of tick 0 (kWalStart);
// every fault (kWalFault); the agents' and the simulator's writers as first seen (kWalAgent,
// kWalSimulator). The fold is a deterministic function of these, so a replay rebuilds it.
//
// coordinator.snap: one record (kWalSnapshot) with the mission id, the fold's state after tick
// next − 1 (FoldState), the core's fields and the run record's state. Written aside by a thread
// of its own and renamed over the last one (Checkpointer), so a restart replays only the ticks
// after it.
#pragma once

#include <cstdint>
#include <future>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/core/angle_aware.hpp"
#include "common/dds/convert.hpp"
#include "common/run_record.hpp"
#include "common/wal.hpp"

namespace vantage::coordinator {

// Write-ahead log record types (coordinator.wal, coordinator.snap).
inline constexpr std::uint8_t kWalStart = 2;  // wall-clock time of tick 0
inline constexpr std::uint8_t kWalTick = 3;   // k, n, per drone: has state, p, diagnostics
inline constexpr std::uint8_t kWalFault = 4;  // a fault record (JSON)
inline constexpr std::uint8_t kWalAgent =
    5;  // drone N's agent_state writer, first seen (dds::SawAgent)
inline constexpr std::uint8_t kWalSimulator =
    6;  // the simulator's pose writer the role was pinned to (RolePin)
inline constexpr std::uint8_t kWalSnapshot = 9;  // coordinator.snap: the whole state

/// What tick k folds: the state of every drone whose state arrived, and the hover position of
/// every other drone (from the simulator's pose).
struct TickInputs {
  std::map<int, dds::AgentStateData> at;
  std::map<int, core::Vec2> hover;
  std::int64_t unsafe_steps = 0;  ///< the simulator's count up to p_k (drone 1's pose of tick k)
};

/// The kWalTick record of tick k of n drones.
wal::Encoder EncodeTick(std::int64_t k, int n, const TickInputs& in);
/// The rest of a kWalTick record after its k and n.
TickInputs DecodeTick(wal::Decoder& d, std::int64_t k, int n);

/// Everything the fold reads and writes besides the core's fields and the run record.
struct FoldState {
  std::int64_t next = 0;         ///< the tick to fold next
  std::int64_t stop_tick = 0;    ///< the last tick (completion mode may bring it forward)
  double first_tick_wall = 0.0;  ///< wall-clock time of tick 0 (kept across restarts)
  record::TickRow pending;       ///< row next − 1, waiting for the diagnostics of step next − 1
  std::vector<core::Vec2> last_p;  ///< every drone's position at the last fold
  std::vector<bool> counted;       ///< whose camera counted at the last fold
  std::vector<core::Peer> live;    ///< the live cameras of the last fold, in drone order
  core::CoordinatorTick out;       ///< the last fold's outputs (the terms are snapshotted)
  /// camera.enabled: the capture schedule's last image positions (ImageCapture), else empty.
  std::vector<std::optional<core::Vec2>> camera_last;
};

/// A snapshot's contents.
struct Snapshot {
  FoldState fold;
  core::AngleAwareCoordinatorCore::State core;
  nlohmann::json recorder;
};

/// The kWalSnapshot payload.
wal::Encoder EncodeSnapshot(const std::string& mission_id, const FoldState& f,
                            const core::AngleAwareCoordinatorCore::State& core,
                            const nlohmann::json& recorder);
/// Reads a snapshot of mission `mission_id` with n drones; throws std::runtime_error when it is
/// damaged, of another mission, or longer than its contents.
Snapshot DecodeSnapshot(const std::vector<std::uint8_t>& payload, const std::string& mission_id,
                        int n);

/// Writes snapshots off the tick path: 60 MB of exact field took long enough under load to stall
/// the lockstep. A snapshot still being written when the next is due makes that one skip; a
/// write error surfaces at the next snapshot (or the end) as any other.
class Checkpointer {
 public:
  explicit Checkpointer(std::string path) : path_(std::move(path)) {}
  const std::string& path() const { return path_; }
  /// False (and nothing written) while the last write is still under way.
  bool Ready();
  /// Writes `payload` aside, synced, then renames it over the last snapshot (on a thread).
  void Write(wal::Encoder payload);
  /// The snapshot on disk, or std::nullopt when there is none; throws as DecodeSnapshot.
  std::optional<Snapshot> Read(const std::string& mission_id, int n) const;

 private:
  std::string path_;
  std::future<void> io_;
};

}  // namespace vantage::coordinator
