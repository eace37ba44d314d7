#include "common/dds/participant.hpp"

#include <fastdds/rtps/builtin/data/WriterProxyData.h>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>
#include <fastrtps/utils/IPLocator.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <regex>
#include <set>
#include <stdexcept>
#include <type_traits>

#include "common/dds/rtps_guard.hpp"
#include "common/file_io.hpp"
#include "common/process.hpp"

namespace vantage::dds {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::types::ReturnCode_t;

void Notifier::Notify() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++seq_;
  }
  cv_.notify_all();
}

void Notifier::WaitFor(std::chrono::microseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_for(lock, timeout, [&] { return seq_ != seen_; });
  seen_ = seq_;
}

std::string DronePartition(int drone) { return "drone_" + std::to_string(drone); }

namespace {
using HandleKey = std::array<unsigned char, 16>;
HandleKey KeyOf(const eprosima::fastrtps::rtps::GUID_t& guid) {
  HandleKey k{};
  std::memcpy(k.data(), guid.guidPrefix.value, 12);
  std::memcpy(k.data() + 12, guid.entityId.value, 4);
  return k;
}
HandleKey KeyOf(const fdds::InstanceHandle_t& h) {
  HandleKey k{};
  std::memcpy(k.data(), h.value, 16);
  return k;
}
// "drone_N" (after the mission's prefix) → N; anything else → −1.
int DroneOfPartition(const std::string& physical, const std::string& prefix) {
  if (physical.rfind(prefix, 0) != 0) return -1;
  const std::string name = physical.substr(prefix.size());
  if (name.rfind("drone_", 0) != 0 || name.size() > 12) return -1;
  const std::string digits = name.substr(6);
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stoi(digits);
}
}  // namespace

// Remembers the drone partition of every remote writer as discovery reports it.
class Participant::Discovery : public fdds::DomainParticipantListener {
 public:
  explicit Discovery(std::string prefix) : prefix_(std::move(prefix)) {}
  void on_publisher_discovery(fdds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    const HandleKey key = KeyOf(info.info.guid());
    std::lock_guard<std::mutex> lock(mutex_);
    // A removed writer keeps its entry: its last samples may still wait in a reader's mailbox
    // (an agent's final state, then its exit), and a GUID is never reused.
    if (info.status == eprosima::fastrtps::rtps::WriterDiscoveryInfo::REMOVED_WRITER) return;
    int drone = -1;
    for (const std::string& name : info.info.m_qos.m_partition.names()) {
      const int d = DroneOfPartition(name, prefix_);
      if (d > 0 && drone < 0) {
        drone = d;
      } else if (d > 0) {
        drone = -1;  // a writer in two drone partitions speaks for no one
        break;
      }
    }
    drone_[key] = drone;
  }
  void on_participant_discovery(
      fdds::DomainParticipant*,
      eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    Prefix prefix{};
    std::memcpy(prefix.data(), info.info.m_guid.guidPrefix.value, 12);
    std::lock_guard<std::mutex> lock(mutex_);
    if (info.status == Status::DISCOVERED_PARTICIPANT ||
        info.status == Status::CHANGED_QOS_PARTICIPANT) {
      participants_.insert(prefix);
      if (names_.size() < kMaxNames || names_.count(prefix))
        names_[prefix] = info.info.m_participantName.to_string();
    } else {
      participants_.erase(prefix);  // removed, dropped (lease lapsed) or ignored
      names_.erase(prefix);
    }
  }
  bool Sees(const std::string& name) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [prefix, n] : names_)
      if (n == name) return true;
    return false;
  }
  bool Alive(const fdds::InstanceHandle_t& h) const {
    Prefix prefix{};
    std::memcpy(prefix.data(), h.value, 12);
    std::lock_guard<std::mutex> lock(mutex_);
    return participants_.count(prefix) > 0;
  }
  int Lookup(const fdds::InstanceHandle_t& h) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = drone_.find(KeyOf(h));
    return it == drone_.end() ? -1 : it->second;
  }

 private:
  const std::string prefix_;  // "ID." of the mission, or ""
  using Prefix = std::array<unsigned char, 12>;
  mutable std::mutex mutex_;
  std::map<HandleKey, int> drone_;
  std::set<Prefix> participants_;                 // remote participants discovered and not gone
  static constexpr std::size_t kMaxNames = 4096;  // a discovery flood grows it no further
  std::map<Prefix, std::string> names_;           // their names, as they announce them
};

namespace detail {
namespace {
// Fast DDS keeps 10 instances per keyed writer or reader by default: a mission of more than
// ten drones needs one instance per drone (the scenario allows up to 1000).
// A bounded large type (Participant::BoundSamples) preallocates only `depth` payloads of its
// bound (calloc'd, so untouched pages cost no memory), not 64.
void Limits(fdds::ResourceLimitsQosPolicy* r, int depth, std::uint32_t bound) {
  constexpr int kInstances = 1024;
  r->max_instances = kInstances;
  r->max_samples_per_instance = depth;
  r->max_samples = kInstances * depth;
  r->allocated_samples = bound > 0 ? depth : std::min(r->max_samples, 64);
}
}  // namespace

fdds::DataWriterQos WriterQos(const TopicQos& q, std::uint32_t bound) {
  fdds::DataWriterQos w = fdds::DATAWRITER_QOS_DEFAULT;
  w.reliability().kind =
      q.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  w.durability().kind =
      q.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  w.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  w.history().depth = q.depth;
  Limits(&w.resource_limits(), q.depth, bound);
  if (q.liveliness_lease.count() > 0) {
    w.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
    w.liveliness().lease_duration = Duration_t(q.liveliness_lease.count() / 1000.0L);
    w.liveliness().announcement_period = Duration_t(q.liveliness_lease.count() / 2000.0L);
  }
  // Large patches go out without waiting for the next heartbeat. (Heartbeats stay piggybacked
  // on the data: without them, 10-15 % more ticks/s, but about one run in six stalled at its
  // first tick, a late-matched reader never getting the transient-local sample it missed.)
  w.reliable_writer_qos().times.heartbeatPeriod = Duration_t(0, 100'000'000);
  // Data-sharing off (FASTDDS-NOTES): Fast DDS enables it by itself for bounded plain types even
  // without the SHM transport, and a peer SIGKILLed while it holds a segment's mutex makes the
  // others abort ("owner died"). A killed process must never take another one with it.
  w.data_sharing().off();
  return w;
}

fdds::DataReaderQos ReaderQos(const TopicQos& q, std::uint32_t bound) {
  fdds::DataReaderQos r = fdds::DATAREADER_QOS_DEFAULT;
  r.reliability().kind =
      q.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  r.durability().kind =
      q.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  r.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  r.history().depth = q.depth;
  Limits(&r.resource_limits(), q.depth, bound);
  // A bounded type's reader takes no sample larger than the bound: Fast DDS refuses it before
  // reassembling it (the payloads are of fixed size), so a peer cannot grow this process.
  if (bound > 0)
    r.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_MEMORY_MODE;
  if (q.liveliness_lease.count() > 0) {
    r.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
    r.liveliness().lease_duration = Duration_t(q.liveliness_lease.count() / 1000.0L);
  }
  r.data_sharing().off();  // as for writers
  return r;
}

namespace {
// A profile is a whole QoS, as Fast DDS reads it (a policy it leaves out has Fast DDS's default):
// its user-facing policies replace vantage's preset; data sharing and the resource limits stay
// vantage's always.
template <typename Qos>
void Overlay(const Qos& from, std::uint32_t bound, Qos* to) {
  to->reliability() = from.reliability();
  to->durability() = from.durability();
  to->history() = from.history();
  to->liveliness() = from.liveliness();
  to->deadline() = from.deadline();
  to->lifespan() = from.lifespan();
  to->latency_budget() = from.latency_budget();
  if (to->history().kind ==
      fdds::KEEP_ALL_HISTORY_QOS) {  // bounded like keep-last, so memory stays bounded
    to->history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    to->history().depth = std::max(to->history().depth, 1);
  }
  to->history().depth = std::clamp(to->history().depth, 1, 10000);
  Limits(&to->resource_limits(), to->history().depth, bound);
}

template <typename Endpoint, typename Qos>
void Apply(Endpoint* endpoint, const std::string& topic, std::uint32_t bound, Qos* qos,
           const char* kind) {
  Qos profile;
  bool found = false;
  if constexpr (std::is_same_v<Qos, fdds::DataWriterQos>) {
    found = endpoint->get_datawriter_qos_from_profile(topic, profile) == ReturnCode_t::RETCODE_OK;
  } else {
    found = endpoint->get_datareader_qos_from_profile(topic, profile) == ReturnCode_t::RETCODE_OK;
  }
  if (!found) return;
  Overlay(profile, bound, qos);
  static std::mutex mu;
  static std::set<std::string> said;
  std::lock_guard<std::mutex> lock(mu);
  if (said.insert(std::string(kind) + topic).second) {
    spdlog::info(
        "{} of {}: QoS from the XML profile '{}' ({}, {}, depth {})", kind, topic, topic,
        qos->reliability().kind == fdds::RELIABLE_RELIABILITY_QOS ? "reliable" : "best effort",
        qos->durability().kind == fdds::VOLATILE_DURABILITY_QOS ? "volatile" : "transient local",
        qos->history().depth);
  }
}
}  // namespace

void ApplyProfile(fdds::Publisher* publisher, const std::string& topic, std::uint32_t bound,
                  fdds::DataWriterQos* qos) {
  Apply(publisher, topic, bound, qos, "writer");
}
void ApplyProfile(fdds::Subscriber* subscriber, const std::string& topic, std::uint32_t bound,
                  fdds::DataReaderQos* qos) {
  Apply(subscriber, topic, bound, qos, "reader");
}

}  // namespace detail

std::string ProfileNamesProblem(const std::string& xml) {
  static const std::regex kComment(R"(<!--[\s\S]*?-->)");
  static const std::regex kProfile(
      R"re(<\s*(data_writer|data_reader|publisher|subscriber|participant|topic)\b[^>]*?\bprofile_name\s*=\s*("([^"]*)"|'([^']*)'))re");
  const std::string text = std::regex_replace(xml, kComment, " ");
  std::string topics;
  for (const std::string& t : topic::kAll) topics += (topics.empty() ? "" : ", ") + t;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kProfile);
       it != std::sregex_iterator(); ++it) {
    const std::string kind = (*it)[1].str();
    const std::string name = (*it)[3].matched ? (*it)[3].str() : (*it)[4].str();
    if (kind == "participant" || kind == "topic") {
      return "<" + kind + " profile_name=\"" + name + "\">: vantage does not apply " + kind +
             " profiles (it sets discovery, transports and security itself); it reads "
             "<data_writer> and <data_reader> profiles named after a topic";
    }
    if (std::find(topic::kAll.begin(), topic::kAll.end(), name) != topic::kAll.end()) continue;
    std::string hint;
    for (const std::string& t : topic::kAll) {
      if (t == "vantage/" + name || t == "vantage/" + name.substr(name.rfind('/') + 1))
        hint = " (did you mean " + t + "?)";
    }
    return "<" + kind + " profile_name=\"" + name + "\">: names no vantage topic" + hint +
           "; a topic's profile is named after it: " + topics;
  }
  return "";
}

std::string TryLoadProfiles(const std::string& path) {
  static std::mutex mu;
  static std::set<std::string> loaded;
  std::lock_guard<std::mutex> lock(mu);
  if (path.empty() || loaded.count(path)) return "";
  try {
    io::RequireRegularFile(path, 16u << 20, "the XML profiles file");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  {
    std::ifstream in(path, std::ios::binary);
    const std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (const std::string why = ProfileNamesProblem(xml); !why.empty()) return path + ": " + why;
  }
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) !=
      ReturnCode_t::RETCODE_OK) {
    return path + ": Fast DDS cannot read it as XML profiles (its log above says where)";
  }
  loaded.insert(path);
  return "";
}

void LoadProfiles(const std::string& path) {
  if (const std::string why = TryLoadProfiles(path); !why.empty()) {
    throw std::invalid_argument("--dds-profiles " + why);
  }
}

std::vector<std::string> SecurityFiles(const std::string& pki_dir, const std::string& identity) {
  const std::filesystem::path dir(pki_dir);
  return {(dir / "ca.pem").string(), (dir / "governance.p7s").string(),
          (dir / "identities" / (identity + ".pem")).string(),
          (dir / "identities" / (identity + ".key")).string(),
          (dir / "permissions" / (identity + ".p7s")).string()};
}

std::string MissingSecurityFile(const std::string& pki_dir, const std::string& identity) {
  for (const std::string& f : SecurityFiles(pki_dir, identity)) {
    if (!std::filesystem::exists(f)) {
      return "--secure " + pki_dir + ": identity '" + identity + "' needs " + f +
             " (make the mission PKI with deploy/pki/make_pki.sh)";
    }
  }
  return "";
}

std::string CheckMissionId(const std::string& id) {
  if (id.empty() || id.size() > 64) return "must be 1..64 characters";
  if (id.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
      std::string::npos) {
    return "may hold only letters, digits, '_' and '-'";
  }
  return "";
}

std::string Participant::PartitionName(const std::string& logical) const {
  if (mission_id_.empty()) return logical;
  return logical.empty() ? mission_id_ : mission_id_ + "." + logical;
}

Participant::Participant(int domain_id, const std::string& name, const TransportOptions& transport)
    : mission_id_(transport.mission_id),
      ros2_names_(transport.ros2_names),
      discovery_(std::make_unique<Discovery>(
          transport.mission_id.empty() ? "" : transport.mission_id + ".")) {
  if (!mission_id_.empty()) {
    if (const std::string why = CheckMissionId(mission_id_); !why.empty()) {
      throw std::invalid_argument("--mission-id " + mission_id_ + ": " + why);
    }
  }
  if (transport.ros2_names && !transport.pki_dir.empty()) {
    throw std::invalid_argument(
        "--ros2-names with --secure: the mission PKI's permissions name the topics "
        "without ROS 2's rt/ prefix; use one or the other");
  }
  LoadProfiles(transport.dds_profiles);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos pq = fdds::PARTICIPANT_QOS_DEFAULT;
  pq.name(name);
  // The mission said in the announcement: other missions' guards refuse it (rtps_guard.hpp).
  if (!transport.mission_id.empty()) pq.user_data().data_vec(MissionMark(transport.mission_id));
  auto& disc = pq.wire_protocol().builtin.discovery_config;
  // A killed process is noticed within the lease. 1 s gave false losses on this 2-core machine
  // when a peer was SIGKILLed under load (every agent declared lost at once); 2 s did not.
  if (!(transport.lease_s >= 0.2 && transport.lease_s <= 3600.0)) {
    throw std::invalid_argument("--lease " + std::to_string(transport.lease_s) +
                                ": must be 0.2..3600 s");
  }
  disc.leaseDuration = Duration_t(static_cast<long double>(transport.lease_s));
  // Announcements every quarter lease, at most 1 s: a lease lapses only after four are missed,
  // and any datagram of a participant renews its lease besides (Fast DDS asserts it on every
  // message), so only pairs that say nothing else to each other live on them. Every
  // participant hears every other's, so they cost N² a second: at 32 drones every 0.25 s (the
  // earlier choice, lease / 8) they were a fifth of all datagrams, and the mission ran
  // 33-59 ticks/s against 46-63 with 0.5 s (five alternated runs each, docs/speed.md).
  disc.leaseDuration_announcementperiod =
      Duration_t(std::min(1.0L, static_cast<long double>(transport.lease_s) / 4));
  liveliness_lease_ = std::chrono::milliseconds(static_cast<long>(transport.lease_s * 500.0));
  disc.initial_announcements.count = 5;
  disc.initial_announcements.period = Duration_t(0, 50'000'000);
  pq.transport().use_builtin_transports = false;
  if (transport.shared_memory) {
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    pq.transport().user_transports.push_back(shm);
  }
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  // Enough ports probed per initial peer for a few dozen participants on one host.
  udp->maxInitialPeersRange = kProbedParticipantIds;
  udp->sendBufferSize = 1 << 22;
  udp->receiveBufferSize = 1 << 22;
  std::vector<std::string> peers = transport.peers;
  if (transport.interfaces.empty()) {
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    peers.emplace_back("127.0.0.1");
  } else {
    for (const auto& ip : transport.interfaces) udp->interfaceWhiteList.push_back(ip);
    udp->interfaceWhiteList.emplace_back(
        "127.0.0.1");  // peers on this host may be sent to as localhost
  }
  std::shared_ptr<ReceivePorts> receive_ports;  // what the guarded transport could bind
  if (transport.rtps_guard) {
    // Under RTPS protection (make_pki.sh --protect full) the guard refuses clear submessages of
    // the entities it always wraps (rtps_guard.hpp). A missing governance is named below.
    const std::string governance =
        transport.pki_dir.empty() ? "" : SecurityFiles(transport.pki_dir, transport.identity)[1];
    const bool rtps_protected = !governance.empty() && std::filesystem::exists(governance) &&
                                GovernanceProtectsRtps(governance);
    receive_ports = std::make_shared<ReceivePorts>();
    pq.transport().user_transports.push_back(
        GuardedTransport(udp, rtps_protected, transport.mission_id, receive_ports));
  } else {
    pq.transport().user_transports.push_back(udp);
  }
  for (const auto& ip : peers) {
    eprosima::fastrtps::rtps::Locator_t loc;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, ip);
    pq.wire_protocol().builtin.initialPeersList.push_back(loc);
  }
  if (!transport.pki_dir.empty()) {
    // FASTDDS-NOTES: the builtin plugins, configured by properties with file:// URIs.
    namespace stdfs = std::filesystem;
    const stdfs::path dir = stdfs::absolute(transport.pki_dir);
    const std::string id = transport.identity;
    if (const std::string why = MissingSecurityFile(transport.pki_dir, id); !why.empty()) {
      throw std::runtime_error(why);
    }
    const std::vector<std::string> files = SecurityFiles(dir.string(), id);
    auto uri = [](const std::string& f) { return "file://" + f; };
    auto& props = pq.properties().properties();
    props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(files[0]));
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(files[2]));
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(files[3]));
    // The CA's revocation list, when the PKI has one (deploy/pki/make_pki.sh --revoke): a
    // revoked peer fails the handshake, and so does this participant if its own is revoked.
    if (const stdfs::path crl = dir / "crl.pem"; stdfs::exists(crl)) {
      props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_crl", uri(crl.string()));
    }
    props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(files[0]));
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri(files[1]));
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri(files[4]));
    props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain_id), pq,
                                             discovery_.get(), fdds::StatusMask::none());
  if (participant_ == nullptr) {
    throw std::runtime_error(
        "Fast DDS refused to create the participant '" + name + "' on domain " +
        std::to_string(domain_id) +
        (transport.pki_dir.empty()
             ? std::string()
             : " (security: a certificate, key, governance or permissions file of identity '" +
                   transport.identity +
                   "' is invalid, not signed by the mission CA, or revoked by its crl.pem)"));
  }
  if (receive_ports) {
    unreachable_note_ = UnreachableNote(domain_id, receive_ports->tried());
    if (!unreachable_note_.empty()) spdlog::warn("{}", unreachable_note_);
  }
  publisher();  // the default partition's, made now so a failure shows at start
  subscriber();
}

fdds::Publisher* Participant::publisher(const std::string& partition) {
  auto it = publishers_.find(partition);
  if (it != publishers_.end()) return it->second;
  fdds::PublisherQos q = fdds::PUBLISHER_QOS_DEFAULT;
  const std::string physical = PartitionName(partition);
  if (!physical.empty()) q.partition().push_back(physical.c_str());
  auto* pub = participant_->create_publisher(q);
  if (pub == nullptr)
    throw std::runtime_error("cannot create a DDS publisher for partition '" + partition + "'");
  publishers_[partition] = pub;
  return pub;
}

fdds::Subscriber* Participant::subscriber(const std::string& partition) {
  auto it = subscribers_.find(partition);
  if (it != subscribers_.end()) return it->second;
  fdds::SubscriberQos q = fdds::SUBSCRIBER_QOS_DEFAULT;
  const std::string physical = PartitionName(partition);
  if (!physical.empty()) q.partition().push_back(physical.c_str());
  auto* sub = participant_->create_subscriber(q);
  if (sub == nullptr)
    throw std::runtime_error("cannot create a DDS subscriber for partition '" + partition + "'");
  subscribers_[partition] = sub;
  return sub;
}

int Participant::WriterDrone(const fdds::InstanceHandle_t& publication) const {
  if (std::memcmp(publication.value, participant_->guid().guidPrefix.value, 12) == 0) return 0;
  return discovery_->Lookup(publication);
}

bool Participant::SeesParticipantNamed(const std::string& name) const {
  return discovery_->Sees(name);
}

bool Participant::Alive(const fdds::InstanceHandle_t& entity) const {
  if (std::memcmp(entity.value, participant_->guid().guidPrefix.value, 12) == 0) return true;
  return discovery_->Alive(entity);
}

std::string Ros2TypeName(const std::string& idl_name) {
  const auto last = idl_name.rfind("::");
  if (last == std::string::npos) return idl_name;
  return idl_name.substr(0, last) + "::dds_::" + idl_name.substr(last + 2) + "_";
}

std::string Participant::DdsTypeName(const std::string& idl_name) const {
  return ros2_names_ ? Ros2TypeName(idl_name) : idl_name;
}

void Participant::BoundSamples(const std::string& type_name, std::uint32_t max_bytes) {
  if (SampleBound(type_name) == max_bytes) return;
  if (!participant_->find_type(DdsTypeName(type_name)).empty()) {
    throw std::logic_error("BoundSamples(" + type_name + ") after the type was registered");
  }
  bounds_[type_name] = max_bytes;
}

std::uint32_t Participant::SampleBound(const std::string& type_name) const {
  auto it = bounds_.find(type_name);
  if (it == bounds_.end() && ros2_names_) {  // the registered ROS 2 name: back to the IDL name
    static const std::string kDds = "::dds_::";
    if (const auto at = type_name.rfind(kDds); at != std::string::npos && type_name.back() == '_') {
      it =
          bounds_.find(type_name.substr(0, at) + "::" +
                       type_name.substr(at + kDds.size(), type_name.size() - at - kDds.size() - 1));
    }
  }
  return it == bounds_.end() ? 0 : it->second;
}

Participant::~Participant() {
  if (participant_ == nullptr) return;
  // Kept until the process ends (process::LeaveWithoutGoodbye): no removal announcement, which
  // can abort a peer in Fast DDS 2.9. Its writers and readers are already deleted.
  if (process::LeavingWithoutGoodbye()) {
    participant_->set_listener(nullptr);
    (void)discovery_.release();  // in case Fast DDS is inside a callback right now
    return;
  }
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

}  // namespace vantage::dds
