// The thin middleware layer (layer 3): an RAII DomainParticipant with vantage's discovery and
// transport settings, and typed writers and readers whose listeners only copy samples into a
// mailbox and wake the node's loop.
//
// Transports: shared memory plus UDPv4. By default UDP is bound to the loopback interface
// (127.0.0.1) with 127.0.0.1 as the only initial peer, so a mission on one host sends nothing
// onto any other network. `interfaces` and `peers` open it up for missions across hosts; the
// environment variable ROS_DISCOVERY_SERVER switches Fast DDS to a discovery server as usual.
//
// Discovery: a 2 s participant lease and announcements every quarter of it (0.5 s; five at 50 ms
// when a participant starts, and at once to every newcomer), so a joiner matches in well under a
// second even when it misses the first announcement (FASTDDS-NOTES).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "common/dds/impairment.hpp"
#include "common/dds/impostors.hpp"
#include "common/dds/qos.hpp"

namespace vantage::dds {

/// What a reader asks of the participant that may speak in a role (liveness.hpp, RolePin):
/// take the sample, hold it (the role may be about to change hands: ask again later), or
/// refuse it (`why` says why).
class SampleGate {
 public:
  enum class Answer { kTake, kHold, kRefuse };
  virtual Answer Judge(const eprosima::fastdds::dds::InstanceHandle_t& publication,
                       std::string* why) = 0;

 protected:
  ~SampleGate() = default;
};

struct TransportOptions {
  std::vector<std::string> interfaces;  ///< UDP interface IPs; empty = loopback only
  std::vector<std::string> peers;       ///< extra unicast initial peers (other hosts)
  /// Fast DDS shared-memory transport beside UDP: ~30 % more lockstep ticks per second, but
  /// in Fast DDS 2.9 a peer SIGKILLed and restarted on the same host often never matches again
  /// (the zombie-port bug, eProsima/Fast-DDS#5053), so it is off unless asked for.
  bool shared_memory = false;
  /// DDS Security (PKI-DH, AES-GCM-GMAC, signed governance and permissions), from a mission PKI
  /// made by deploy/pki/make_pki.sh: `pki_dir` empty = off. `identity` names the certificate
  /// and permissions in it ("coordinator", "simulator", "launcher", "agent_N").
  std::string pki_dir;
  std::string identity;
  /// The participant lease (s): a killed process is noticed within about this long. Writers
  /// with liveliness (agent_state) offer half of it. Every process of a mission must use the
  /// same value (a reader asking for a shorter lease than a writer offers never matches it).
  double lease_s = 2.0;
  /// The mission this participant belongs to: every partition it uses is prefixed with it
  /// ("ID" for the default partition, "ID.drone_N" for drone N's), so two missions on one
  /// domain never see each other's samples. Empty: unprefixed partitions (tests of this layer).
  /// vantage-launch draws a fresh id per run; processes started by hand default to "vantage".
  std::string mission_id;
  /// Fast DDS XML profiles (--dds-profiles FILE; FASTRTPS_DEFAULT_PROFILES_FILE is read by Fast
  /// DDS itself): a <data_writer> or <data_reader> profile named after a topic ("vantage/pose")
  /// is that topic's QoS as Fast DDS reads a profile (a policy it leaves out has Fast DDS's
  /// default: writers reliable, transient local; readers best effort, volatile; keep-last 1): its
  /// reliability, durability, history, liveliness, deadline, lifespan and latency budget replace
  /// vantage's preset (qos.hpp). vantage keeps data sharing off and sizes its resource limits to
  /// the depth; keep-all becomes keep-last of its depth (memory stays bounded). Empty: none.
  std::string dds_profiles;
  /// ROS 2 naming (--ros2-names): topics "rt/vantage/pose" (the ROS 2 topic /vantage/pose) and
  /// type names "vantage::msg::dds_::Pose_", so ROS 2 tools on the domain see vantage's topics.
  /// Partitions stay (the mission id's and the drones'). Every process of a mission must use the
  /// same naming; not with DDS Security (the permissions name the plain topics).
  bool ros2_names = false;
  /// Received datagrams pass common/dds/rtps_guard.hpp's filter (GAPs beyond what their writer
  /// has sent become PADs). Off only to measure Fast DDS without it (gap_cost_bench).
  bool rtps_guard = true;
};

/// Loads Fast DDS XML profiles from `path` once per process (empty: nothing). Throws
/// std::invalid_argument naming the file when it is missing or Fast DDS refuses it.
void LoadProfiles(const std::string& path);
/// The same, for a command line's check: "" when loaded, else why not ("PATH: reason").
std::string TryLoadProfiles(const std::string& path);
/// What vantage would not take from the XML profiles text `xml` (comments left out), "" when
/// nothing: a <data_writer>/<data_reader> profile (or Fast DDS's older names for them,
/// <publisher>/<subscriber>) named after no topic of topic::kAll ("pose" for vantage/pose), and a
/// <participant> or <topic> profile, which vantage never applies (it sets discovery, transports
/// and security itself). Each is named with the profile's name; otherwise it would be ignored
/// without a word.
std::string ProfileNamesProblem(const std::string& xml);

/// "vantage::msg::Pose" → "vantage::msg::dds_::Pose_", the name ROS 2 gives the type of message
/// vantage/msg/Pose (unchanged when it has no "::").
std::string Ros2TypeName(const std::string& idl_name);

/// A mission id: 1..64 letters, digits, '_' or '-' (it goes into partition names, where '.'
/// separates and '*' would match). Returns the reason it is not one, empty when it is.
std::string CheckMissionId(const std::string& id);

/// The files DDS Security needs for `identity` in a mission PKI (deploy/pki/make_pki.sh): the CA,
/// the signed governance, the identity's certificate and key, its signed permissions.
std::vector<std::string> SecurityFiles(const std::string& pki_dir, const std::string& identity);
/// The reason the first of them is missing ("--secure DIR: identity 'ID' needs FILE …"), or "".
std::string MissingSecurityFile(const std::string& pki_dir, const std::string& identity);

/// The partition of drone N's own writers (agent_state, velocity_cmd) and the pattern that
/// reads them all. DDS Security permissions grant agent N this partition only, and a reader
/// drops a sample whose drone_id is not its writer's partition: so no agent speaks for another.
std::string DronePartition(int drone);
inline const std::string kAllDrones = "drone_*";

/// Wakes a node's loop when any of its readers received something.
class Notifier {
 public:
  void Notify();
  /// Waits until notified since the last call or `timeout` passes.
  void WaitFor(std::chrono::microseconds timeout);

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::uint64_t seq_ = 0;
  std::uint64_t seen_ = 0;
};

/// Owns a DomainParticipant and everything created from it.
class Participant {
 public:
  /// Throws std::runtime_error when Fast DDS refuses the participant (it seldom says why).
  Participant(int domain_id, const std::string& name, const TransportOptions& transport = {});
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* get() const { return participant_; }
  /// The publisher / subscriber of `partition` ("" = the default partition), made on first use.
  eprosima::fastdds::dds::Publisher* publisher(const std::string& partition = "");
  eprosima::fastdds::dds::Subscriber* subscriber(const std::string& partition = "");
  /// The topic `name` of type PubSub, registering the type on first use.
  template <typename PubSub>
  eprosima::fastdds::dds::Topic* TopicFor(const std::string& name);

  /// The liveliness lease of writers that have one (`TopicQos::liveliness_lease` > 0): half
  /// the participant lease.
  std::chrono::milliseconds liveliness_lease() const { return liveliness_lease_; }
  /// `q` with its liveliness lease (if any) set to this participant's.
  TopicQos WithLease(TopicQos q) const {
    if (q.liveliness_lease.count() > 0) q.liveliness_lease = liveliness_lease_;
    return q;
  }

  /// Which drone's partition the writer `publication` is in: N for "drone_N", 0 for a writer of
  /// this participant, −1 when unknown (not discovered, or in no drone partition).
  int WriterDrone(const eprosima::fastdds::dds::InstanceHandle_t& publication) const;

  /// Whether the participant of `entity` (any of its writers' or readers' handles) is this one
  /// or a remote one discovered and not gone (removed, or its lease lapsed).
  bool Alive(const eprosima::fastdds::dds::InstanceHandle_t& entity) const;
  /// Whether a remote participant that announces itself as `name` ("vantage-coordinator") is
  /// discovered and not gone. A name is only a claim (plain mode): a hint, never a credential.
  bool SeesParticipantNamed(const std::string& name) const;

  /// Bounds the serialized size of type `type_name` (as registered, e.g.
  /// "vantage::msg::Pose") to `max_bytes`: this participant's readers refuse larger samples
  /// inside Fast DDS, before reassembly (a peer sending 35 MB poses cannot grow the process).
  /// Call before the first topic of the type; see dds::BoundMissionSamples.
  void BoundSamples(const std::string& type_name, std::uint32_t max_bytes);
  /// The bound of `type_name`, 0 when none.
  std::uint32_t SampleBound(const std::string& type_name) const;

  /// The participants this process caught speaking in a role beside its holder, shared by every
  /// RolePin of the process (liveness.hpp, impostors.hpp).
  const std::shared_ptr<BasicImpostorBook<eprosima::fastdds::dds::InstanceHandle_t>>& impostors()
      const {
    return impostors_;
  }

  const std::string& mission_id() const { return mission_id_; }
  /// Why peers may not find this participant (its discovery port lies beyond the ports they
  /// probe, those being held: rtps_guard.hpp's UnreachableNote), or empty. Logged at start.
  const std::string& unreachable_note() const { return unreachable_note_; }
  /// The DDS name of topic `name` ("vantage/pose", or "rt/vantage/pose" with ros2_names) and of
  /// IDL type `idl_name` ("vantage::msg::Pose", or "vantage::msg::dds_::Pose_").
  std::string DdsTopicName(const std::string& name) const {
    return ros2_names_ ? "rt/" + name : name;
  }
  std::string DdsTypeName(const std::string& idl_name) const;
  /// The DDS partition name of logical partition `logical` ("" or "drone_N" or "drone_*").
  std::string PartitionName(const std::string& logical) const;

 private:
  std::string mission_id_;
  std::string unreachable_note_;
  bool ros2_names_ = false;
  class Discovery;
  std::unique_ptr<Discovery> discovery_;
  std::chrono::milliseconds liveliness_lease_{1000};
  std::shared_ptr<BasicImpostorBook<eprosima::fastdds::dds::InstanceHandle_t>> impostors_ =
      std::make_shared<BasicImpostorBook<eprosima::fastdds::dds::InstanceHandle_t>>();
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Publisher*> publishers_;
  std::map<std::string, eprosima::fastdds::dds::Subscriber*> subscribers_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::map<std::string, std::uint32_t> bounds_;
};

/// A typed DataWriter. Writes never block the loop (KEEP_LAST history).
template <typename PubSub>
class Writer : public eprosima::fastdds::dds::DataWriterListener {
 public:
  using Msg = typename PubSub::type;
  Writer(Participant& p, const std::string& topic, const TopicQos& qos,
         const std::string& partition = "");
  ~Writer() override;
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// False when Fast DDS refused the sample (logged by the caller).
  bool Write(const Msg& m) { return writer_->write(const_cast<Msg*>(&m)); }
  /// Writes from here on go through a new DataWriter (a new GUID, sequence numbers from 1): a
  /// reader that a forged GAP made skip this writer's future samples hears the new one (see
  /// common/repair.hpp). The old writer stays, unused, so its liveliness goes on and no reader
  /// takes its drone for lost. At most kMaxRenewals; false (and nothing done) after that.
  bool Renew();
  static constexpr int kMaxRenewals = 8;
  int matched() const { return matched_.load(); }
  eprosima::fastdds::dds::InstanceHandle_t handle() const { return writer_->get_instance_handle(); }
  eprosima::fastdds::dds::DataWriterQos qos() const { return writer_->get_qos(); }
  /// Waits until every matched reliable reader acknowledged all samples; false on timeout.
  bool WaitForAcks(std::chrono::milliseconds timeout);

  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& s) override {
    matched_ = s.current_count;
  }

 private:
  eprosima::fastdds::dds::DataWriter* Create();

  Participant& participant_;
  std::string topic_;
  TopicQos qos_;
  std::string partition_;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::vector<eprosima::fastdds::dds::DataWriter*> retired_;
  std::atomic<int> matched_{0};
};

/// One writer per drone, writer i in partition drone_i: a per-drone topic (pose, importance
/// patch, coverage terms) then reaches only the agent it is for, not every agent.
template <typename PubSub>
class PerDroneWriter {
 public:
  PerDroneWriter(Participant& p, const std::string& topic, const TopicQos& qos, int drones) {
    for (int i = 1; i <= drones; ++i)
      writers_.push_back(std::make_unique<Writer<PubSub>>(p, topic, qos, DronePartition(i)));
  }
  /// False when `drone` is not 1..drones or Fast DDS refused the sample.
  bool Write(int drone, const typename PubSub::type& m) {
    if (drone < 1 || drone > static_cast<int>(writers_.size())) return false;
    return writers_[static_cast<std::size_t>(drone - 1)]->Write(m);
  }
  bool WaitForAcks(std::chrono::milliseconds timeout) {
    bool all = true;
    for (auto& w : writers_) all = w->WaitForAcks(timeout) && all;
    return all;
  }
  /// Readers matched by drone `drone`'s writer (0 when out of range).
  int matched(int drone) const {
    if (drone < 1 || drone > static_cast<int>(writers_.size())) return 0;
    return writers_[static_cast<std::size_t>(drone - 1)]->matched();
  }
  /// Writer::Renew for every drone's writer.
  bool Renew() {
    bool all = true;
    for (auto& w : writers_) all = w->Renew() && all;
    return all;
  }

 private:
  std::vector<std::unique_ptr<Writer<PubSub>>> writers_;
};

/// A typed DataReader with a mailbox. The listener takes every sample, stamps it with the
/// publication handle it came from, queues it and notifies; the node drains on its own thread.
template <typename PubSub>
class Reader : public eprosima::fastdds::dds::DataReaderListener {
 public:
  using Msg = typename PubSub::type;
  struct Sample {
    Msg msg;
    eprosima::fastdds::dds::InstanceHandle_t publication;
    int writer_drone = -1;  ///< Participant::WriterDrone of the publication (per-drone readers)
    std::chrono::steady_clock::time_point received{};
    std::chrono::steady_clock::time_point
        due{};  ///< held until then (network.latency_ms/jitter_ms)
  };
  /// Liveliness lost for writer `publication`.
  struct LivelinessEvent {
    eprosima::fastdds::dds::InstanceHandle_t publication;
    bool alive;
  };

  /// `partition`: kAllDrones makes a per-drone reader (samples carry writer_drone).
  Reader(Participant& p, const std::string& topic, const TopicQos& qos, Notifier* notifier,
         const std::string& partition = "");
  ~Reader() override;
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Moves every queued sample out, oldest first. A per-drone reader holds back, for up to a
  /// second, samples of a writer whose discovery data (its partition) has not been seen yet.
  /// A sample delayed by network.latency_ms/jitter_ms stays until its `due` time; those that
  /// are due come out in the order of their due times (jitter reorders).
  std::vector<Sample> Drain();
  /// Puts samples taken by Drain back at the front of the queue, in their order (a gate held them).
  void Requeue(std::vector<Sample> samples);
  std::vector<LivelinessEvent> DrainLiveliness();
  int matched() const { return matched_.load(); }
  eprosima::fastdds::dds::DataReaderQos qos() const { return reader_->get_qos(); }
  bool per_drone() const { return per_drone_; }
  /// Samples of this topic speak for a role: `gate` (a RolePin, liveness.hpp) says whose count
  /// (dds::DrainGated asks it, once a sample is valid).
  void PinTo(SampleGate* gate) { gate_ = gate; }
  SampleGate* gate() const { return gate_; }
  /// How long a sample the gate holds may wait: the participant lease and a second.
  std::chrono::milliseconds gate_hold() const {
    return 2 * participant_.liveliness_lease() + std::chrono::milliseconds(1000);
  }

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;
  void on_subscription_matched(
      eprosima::fastdds::dds::DataReader*,
      const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override {
    matched_ = s.current_count;
    if (notifier_) notifier_->Notify();
  }
  void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                             const eprosima::fastdds::dds::LivelinessChangedStatus& s) override;

 private:
  Participant& participant_;
  Notifier* notifier_;
  SampleGate* gate_ = nullptr;
  bool per_drone_ = false;
  std::string topic_;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::mutex mutex_;
  std::deque<Sample> mailbox_;
  bool delayed_ = false;  // a sample in the mailbox is held for a delay
  std::shared_ptr<WakeTarget> wake_;
  std::vector<LivelinessEvent> liveliness_;
  std::atomic<int> matched_{0};
};

}  // namespace vantage::dds

#include "common/dds/participant_impl.hpp"
