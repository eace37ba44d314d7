// A filter between the UDP socket and Fast DDS: a datagram that claims a participant from a
// socket other than that participant's is dropped (Admit, "Who may speak for a participant"
// below), and GAP submessages that claim sequence numbers their writer has never used are turned
// into PAD submessages before Fast DDS parses the datagram.
//
// Why: RTPS has no authentication of clear submessages, and Fast DDS 2.9.1 accepts them even on
// protected topics. A GAP forged for a writer's *future* sequence numbers makes the reader skip
// every later sample of that writer (the lockstep's repair renews the writer, common/repair.hpp),
// and a *wide* one is a denial of service besides: Fast DDS walks the range one sequence number
// at a time under the reader's lock, ~2.3 µs each (tests/bench/gap_cost_bench: 1..10⁶ holds the
// reader, and every sample arriving on its socket, for 2.2 s; 1..3·10⁶ for 6–7 s).
//
// The rule. A real writer sends a GAP only for sequence numbers it has used; so the guard keeps,
// for every writer (GUID prefix of the message's source, writer entity id), the highest sequence
// number it has been seen to use here — a DATA or DATA_FRAG's writerSN, a HEARTBEAT's lastSN —
// and a GAP whose last sequence number (gapList.base − 1, or the last bit of its set) lies beyond
// it is PADded. A GAP of a writer never seen is PADded too: the writer sends it again after the
// reader's next ACKNACK, by which time its HEARTBEAT has come. A forger can still raise a writer's
// highest by forging a HEARTBEAT or a DATA of its own, so the rise per *datagram* is bounded: its
// submessages' largest number counts once, at most kMaxAdvance beyond the highest already known;
// a writer first heard counts from 0 (a real writer that wrote more than that while this host
// heard nothing of it, a late joiner or a cut link, is caught up with by its next datagrams: a
// DATA passes untouched whatever its number; only the GAP and the HEARTBEAT below wait).
//
// The walks. What a forged GAP or HEARTBEAT costs is the walk it starts in Fast DDS 2.9.1, under
// the reader's lock. A GAP is walked one sequence number at a time from gapStart to its last
// (StatefulReader::processGapMsg, ~2.3 µs each, tests/bench/gap_cost_bench), *whatever the
// reader had already*: a GAP 1..N over numbers the writer did use costs N × 2.3 µs each time it
// is sent. A HEARTBEAT moves the reader's low mark to firstSN − 1 and NotifyChanges then steps
// its last-notified number up to it one by one (a HEARTBEAT firstSN = lastSN = 10⁹ held readers
// for seconds). So:
//   - a HEARTBEAT whose firstSN − 1 lies beyond its writer's highest (after the datagram's own
//     numbers are counted, bounded as above), or whose firstSN is 0 or exceeds lastSN + 1, is
//     PADded. So a reader is moved no further than the highest, which rises by kMaxAdvance per
//     datagram at most: whatever a forger makes a reader step, it has paid for with a datagram
//     per kMaxAdvance numbers (~30 µs of stepping each), and a firstSN of 10⁹ out of the blue is
//     dropped. A late joiner to a writer far along waits for a few of its datagrams (a DATA or a
//     HEARTBEAT each, 10 Hz at least) until the highest has caught up;
//   - the GAPs of one guard may walk kGapWalkRate numbers a second, kGapWalkBurst at once; a GAP
//     beyond that budget is PADded (≤ 38 ms of walking per second in all). A real writer's GAPs
//     are small in vantage (samples that left a keep-last history); a big one that is PADded is
//     not missed: the writer's HEARTBEAT moves the reader past those numbers at once, cheaply.
// A forger the guard admits can so make a reader skip at most kMaxAdvance of its writer's samples
// per datagram (which the repair renews around: common/repair.hpp), and no sequence of datagrams
// holds a reader for longer than the budget. The writers table is bounded (kMaxWriters): when full,
// writers not heard for kForgetAfter are forgotten (at most one sweep a second), and a writer
// that finds no room is judged by its datagram alone (a flood of invented writers cannot evict
// the real ones).
//
// Clear submessages under RTPS protection (governance rtps_protection_kind SIGN or ENCRYPT,
// `make_pki.sh --protect full`; the guard is told so): every message of a real participant then
// starts with SRTPS_PREFIX, except the participant's announcement and the authentication
// handshake (the SPDP and stateless builtin endpoints). Fast DDS 2.9.1 still reads a clear
// message (SecurityManager::decode_rtps_message: "not protected", processed as it is), so a
// clear DATA, DATA_FRAG, HEARTBEAT, GAP, ACKNACK, NACK_FRAG or HEARTBEAT_FRAG of any other entity,
// all forged, makes the guard refuse the datagram whole (as Fast DDS 2.10.3+ ignores clear
// submessages on protected entities).
//
// Who may speak for a participant. A forger needs no credentials to claim a participant's GUID
// prefix in an RTPS header: the prefixes are in the clear discovery data. It can then say, from
// its own UDP socket, anything that participant's writers could — a HEARTBEAT that makes the
// readers skip the writer's next samples (after every renewal of the writer, if it keeps at it),
// a DATA with the writer's next sequence number that the reader takes for the writer's own. So
// the guard also remembers which sources (IP address and UDP port) each participant speaks
// from. A Fast DDS participant sends everything from the sockets it bound at start, one per
// whitelisted interface, each datagram through each of them (UDPTransportInterface::send,
// 2.9.1): on one host (vantage's loopback whitelist) one source, across namespace hosts one per
// interface that reaches this host. Its announcements (DATA of its SPDP writer) come from them.
// The rule, for each prefix a datagram claims (its header's, each INFO_SRC's):
//   - never seen: the header's prefix is bound to the datagram's source;
//   - from a source it is bound to: passes;
//   - from another source: passes and takes the binding if the bound sources never announced
//     the participant and this datagram is its announcement (a forger that spoke first, to a
//     process that joined after the participant, is outranked by the participant's own
//     announcement, which follows within 0.5 s); passes and is added (up to kMaxSources) if it
//     is the participant's last announcement from a bound source, to the byte (another
//     interface of the participant sends the very same datagram — or a forger replaying it:
//     then the forger is heard, and the bounds below and the renewal stand against it); is
//     refused whole otherwise, before Fast DDS reads it. An announcement *forged* in the
//     participant's name (other bytes: a sequence number of its own, an empty parameter list)
//     is refused: Fast DDS would have taken its sequence number for the participant's and
//     dropped the participant's real announcements as old (a forged SPDP DATA with sequence
//     number 1 for a restarted simulator kept its agents from ever discovering it).
//   - A binding silent for kRebindAfter (a live participant announces itself every 0.5 s at
//     most) goes to the next source heard: a participant restarted with a fixed prefix; but
//     not to a socket that was taken for another of the participant's, and such a socket is
//     refused once the first has been silent that long. A replayer of a dead participant's
//     announcements kept it alive (Fast DDS renews a participant's lease on every copy), so a
//     restarted simulator was never taken for the simulator: now the dead one's lease lapses.
//     What this cannot tell: which socket is the participant's own. A process that hears the
//     replayer's copy before the participant's own datagram (one started after the participant
//     while a replayer is about) takes the replayer for the first, so there the dead participant
//     still lives on, and a replayer that is first and then falls silent leaves that process
//     deaf to the participant. DDS Security does not end it either: announcements stay clear
//     and unauthenticated under every protection kind, and Fast DDS renews the lease on them.
// So a forger of GAPs, HEARTBEATs or DATA from a socket of its own is refused, whenever it
// starts, unless it forges the IP source (raw sockets, root) or replays the announcements.
// One socket, one participant: a Fast DDS participant owns its sockets and speaks for itself
// alone, so a source that already speaks for kMaxPrefixesPerSource live participants (heard from
// it within kRebindAfter) binds no new one, and its datagram is refused: a flood of invented
// participants from one socket (a copied announcement with fresh prefixes, each of which Fast
// DDS would take for a participant: proxies, endpoint exchange, leases) gets four through, and
// four more each kRebindAfter it lets them fall silent. A participant restarted on a reused port
// still binds (its predecessor goes quiet); a discovery server (not used here) would relay its
// clients under its own prefix. Many sockets still make many participants: the prefix table's
// bound below is what holds then, and the table of sources is bounded alike (full, it counts
// no new source).
// Bounded: kMaxParticipants prefixes; when full, the oldest bound without an announcement is
// given up for a new one (34,000 datagrams with fresh prefixes filled it, and later forgeries
// passed unbound); when every one has announced, new ones pass unbound.
//
// Participants of other missions. Every vantage participant of a mission says its mission id in
// its announcement's user data ("vantage-mission:ID", MissionMark); a guard told the mission
// refuses the announcements of participants that say another one, before Fast DDS reads them.
// Fast DDS so never discovers them: no endpoint exchange, no liveliness traffic, no matching, no
// proxy. Partitions already kept two missions' samples apart, but every participant of a domain
// still discovered every other and exchanged every endpoint with it: two 32-drone missions on one
// domain (70 participants, 2 cores) both stalled in discovery (one at t = 1.8 s, the other never
// started; 2026-12-25). An announcement with no mark (a ROS 2 tool, a participant written from
// the docs alone, a forger) passes as before: this is isolation, not authentication (the mark is
// in the clear, and anyone can copy it).
//
// What is not parsed is passed untouched: a datagram that is not RTPS, submessages of the
// security plugins (SEC_*, SRTPS_*: Fast DDS checks them itself), lengths that run past the
// datagram (Fast DDS refuses those itself).
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace eprosima::fastdds::rtps {
struct TransportDescriptorInterface;
}

namespace vantage::dds {

class SubmessageGuard {
 public:
  using Clock = std::chrono::steady_clock;
  /// Largest rise of a writer's highest sequence number that one datagram may cause.
  static constexpr std::int64_t kMaxAdvance = 1 << 14;
  /// Writers remembered. When the table is full, writers silent for kForgetAfter are forgotten.
  static constexpr std::size_t kMaxWriters = 1 << 16;
  static constexpr std::chrono::seconds kForgetAfter{30};
  /// Sequence numbers the GAPs of this guard may make Fast DDS walk: per second, and at once.
  static constexpr double kGapWalkRate = 1 << 14;
  static constexpr double kGapWalkBurst = 1 << 15;

  /// `rtps_protected`: the domain's governance protects every RTPS message (see above).
  /// `mission`: this participant's mission id; announcements that name another are refused
  /// (empty: none is).
  explicit SubmessageGuard(bool rtps_protected = false, std::string mission = "")
      : rtps_protected_(rtps_protected), mission_(std::move(mission)) {}

  /// Reads the datagram, learns from it, and returns the byte offsets of the GAP and HEARTBEAT
  /// submessages to turn into PADs (empty: pass it on as it is).
  std::vector<std::size_t> Inspect(const std::uint8_t* data, std::size_t size,
                                   Clock::time_point now = Clock::now());
  /// Inspect, and PAD the offending submessages in place; true when anything was changed.
  bool Filter(std::uint8_t* data, std::size_t size, Clock::time_point now = Clock::now());
  /// Turns the submessages at `offsets` (from Inspect) into PADs.
  static void Pad(std::uint8_t* data, const std::vector<std::size_t>& offsets);
  /// GAP and HEARTBEAT submessages PADded so far.
  std::uint64_t padded() const { return padded_.load(); }

  /// Where a datagram came from (Fast DDS's Locator_t: address, IPv4 in its last 4 bytes; port).
  struct Source {
    std::array<std::uint8_t, 16> address{};
    std::uint32_t port = 0;
    bool operator==(const Source& o) const { return port == o.port && address == o.address; }
  };
  /// Participants (GUID prefixes) bound to a source at most; beyond it new ones pass unbound.
  static constexpr std::size_t kMaxParticipants = 1 << 14;
  /// A binding silent this long is handed to the next source that claims the prefix.
  static constexpr std::chrono::seconds kRebindAfter{5};
  /// Sources one participant may announce itself from (one per interface it sends on).
  static constexpr std::size_t kMaxSources = 4;
  /// Live participants one source may speak for (one; a few for a restart on a reused port).
  static constexpr std::size_t kMaxPrefixesPerSource = 4;
  /// Whether the datagram may pass: every participant it claims to speak for (its header's GUID
  /// prefix, each INFO_SRC's) speaks from `from`, or is bound to no source yet. The header's
  /// prefix, first seen, is bound to `from`. Under RTPS protection, a clear message with a
  /// submessage of an entity that is always protected is refused. Not RTPS: passes.
  bool Admit(const std::uint8_t* data, std::size_t size, const Source& from,
             Clock::time_point now = Clock::now()) {
    return Judge(data, size, from, now) == Refusal::kNone;
  }
  /// Admit, saying why a datagram is refused.
  enum class Refusal {
    kNone,
    kOtherSource,
    kClearUnderProtection,
    kOtherMission,
    kSourceSpeaksForMany
  };
  Refusal Judge(const std::uint8_t* data, std::size_t size, const Source& from,
                Clock::time_point now = Clock::now());
  /// Datagrams Admit refused so far (kOtherMission not counted: that is no attack).
  std::uint64_t refused() const { return refused_.load(); }
  /// Announcements of participants of other missions refused so far.
  std::uint64_t foreign() const { return foreign_.load(); }

 private:
  using WriterKey = std::array<std::uint8_t, 16>;  // GUID prefix + entity id
  struct KeyHash {
    std::size_t operator()(const WriterKey& k) const noexcept;
  };
  struct Writer {
    std::int64_t highest = 0;  // the highest number it is taken to have used
    Clock::time_point heard;
  };
  // Counts `sn` for writer `w` (bounded, see above); returns the writer's highest (what this
  // datagram alone says when the table has no room for it). Under mutex_.
  std::int64_t Saw(const WriterKey& w, std::int64_t sn, Clock::time_point now);
  // Takes `walk` numbers from the GAP budget if it holds them. Under mutex_.
  bool TakeGapWalk(std::int64_t walk, Clock::time_point now);

  using Prefix = std::array<std::uint8_t, 12>;
  struct PrefixHash {
    std::size_t operator()(const Prefix& k) const noexcept;
  };
  struct SourceHash {
    std::size_t operator()(const Source& s) const noexcept;
  };

  const bool rtps_protected_;
  const std::string mission_;
  std::mutex mutex_;
  std::unordered_map<WriterKey, Writer, KeyHash> writers_;  // under mutex_
  Clock::time_point last_sweep_{};
  double gap_walk_ = kGapWalkBurst;  // the GAP budget left, refilled at kGapWalkRate
  Clock::time_point gap_walk_at_{};
  struct Bound {
    std::vector<Source> allowed;  // the sockets the participant speaks from, its first first
    bool announced = false;       // one of them sent the participant's announcement
    std::chrono::steady_clock::time_point heard;  // when its first socket last spoke
    std::uint64_t announcement = 0;               // its last announcement's bytes, hashed (0: none)
    std::vector<Source> barred;  // sockets that were others of its: they may not take it over
  };
  std::unordered_map<Prefix, Bound, PrefixHash> sources_;  // under mutex_
  // Prefixes bound without an announcement, oldest first: the ones a full table gives up (a
  // flood of invented prefixes cannot push out a participant that has announced itself).
  std::deque<Prefix> unannounced_;  // under mutex_
  void EvictUnannounced();          // under mutex_
  // The prefixes each source was bound to first, to count the live ones (under mutex_): a
  // source's list is pruned when it binds anew; the table holds kMaxParticipants sources and is
  // swept (at most once a second) when a new source finds it full.
  std::unordered_map<Source, std::vector<Prefix>, SourceHash> spoken_by_;
  Clock::time_point last_source_sweep_{};
  // Whether `from` may bind one more prefix; prunes what it no longer speaks for. Under mutex_.
  bool SourceMayBind(const Source& from, Clock::time_point now);
  // Records that `from` was the first to speak for `p`. Under mutex_.
  void SpeaksFor(const Source& from, const Prefix& p);
  std::atomic<std::uint64_t> padded_{0};
  std::atomic<std::uint64_t> refused_{0};
  std::atomic<std::uint64_t> foreign_{0};
};

/// The user data by which a participant of mission `mission_id` says so in its announcement
/// ("vantage-mission:" and the id); the guard of a participant of another mission refuses it.
std::vector<std::uint8_t> MissionMark(const std::string& mission_id);
/// The mission an announcement (the body of a DATA submessage of an SPDP writer, `flags` its
/// submessage flags) says it belongs to by MissionMark; empty when it says none or cannot be read.
std::string AnnouncedMission(const std::uint8_t* body, std::size_t len, std::uint8_t flags);

/// The unicast UDP ports a guarded transport was asked to receive on, in order, each with whether
/// it could bind it. Fast DDS 2.9 numbers participants per process from 0, so processes on one
/// host ask for the same well-known ports and each moves on to the next participant id's port
/// (+2) until one is free: a held port is routine, not an error.
class ReceivePorts {
 public:
  void Add(std::uint32_t port, bool bound);
  std::vector<std::pair<std::uint32_t, bool>> tried() const;

 private:
  mutable std::mutex mutex_;
  std::vector<std::pair<std::uint32_t, bool>> tried_;
};

/// Participant ids whose well-known ports a participant probes for its initial peers (the UDP
/// transport's maxInitialPeersRange, participant.cpp).
inline constexpr int kProbedParticipantIds = 64;

/// Why peers may not find a participant on `domain` that asked for `tried` ports: empty when the
/// metatraffic unicast port it bound (7400 + 250 domain + 10 + 2 id) has an id below
/// kProbedParticipantIds, else a sentence naming the port it bound, the range peers probe and
/// the ports of that range it found held (by other participants, or by another program: an
/// unprivileged user who binds them all hides every process that starts after).
std::string UnreachableNote(int domain, const std::vector<std::pair<std::uint32_t, bool>>& tried);

/// `low` (the UDP transport) wrapped in a Fast DDS ChainingTransport that runs every received
/// datagram through a SubmessageGuard of its own (Admit, then Inspect; `mission` as the guard's)
/// and sends untouched; the unicast ports it opens (or cannot) go to `ports` when given. It
/// logs the first PADded submessage and the first datagram refused, and then at most one line
/// a second of each, with the count so far.
std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> GuardedTransport(
    std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> low,
    bool rtps_protected = false, const std::string& mission = "",
    std::shared_ptr<ReceivePorts> ports = nullptr);

/// Whether a DDS Security governance document (the signed governance.p7s, its XML in clear)
/// protects every RTPS message: it names rtps_protection_kind, and every one it names is SIGN or
/// ENCRYPT (make_pki.sh --protect full). Throws std::runtime_error when it cannot be read.
bool GovernanceProtectsRtps(const std::string& governance_path);

}  // namespace vantage::dds
