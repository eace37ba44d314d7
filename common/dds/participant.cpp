#include "common/dds/participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <stdexcept>

namespace vantage::dds {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;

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

namespace detail {

fdds::DataWriterQos WriterQos(const TopicQos& q) {
  fdds::DataWriterQos w = fdds::DATAWRITER_QOS_DEFAULT;
  w.reliability().kind = q.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  w.durability().kind = q.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  w.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  w.history().depth = q.depth;
  if (q.liveliness_lease.count() > 0) {
    w.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
    w.liveliness().lease_duration = Duration_t(q.liveliness_lease.count() / 1000.0L);
    w.liveliness().announcement_period = Duration_t(q.liveliness_lease.count() / 2000.0L);
  }
  // Large patches go out without waiting for the next heartbeat.
  w.reliable_writer_qos().times.heartbeatPeriod = Duration_t(0, 100'000'000);
  return w;
}

fdds::DataReaderQos ReaderQos(const TopicQos& q) {
  fdds::DataReaderQos r = fdds::DATAREADER_QOS_DEFAULT;
  r.reliability().kind = q.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  r.durability().kind = q.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  r.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  r.history().depth = q.depth;
  if (q.liveliness_lease.count() > 0) {
    r.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
    r.liveliness().lease_duration = Duration_t(q.liveliness_lease.count() / 1000.0L);
  }
  return r;
}

}  // namespace detail

Participant::Participant(int domain_id, const std::string& name, const TransportOptions& transport) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos pq = fdds::PARTICIPANT_QOS_DEFAULT;
  pq.name(name);
  auto& disc = pq.wire_protocol().builtin.discovery_config;
  // A killed process is noticed within the lease. 1 s gave false losses on this 2-core machine
  // when a peer was SIGKILLed under load (every agent declared lost at once); 2 s did not.
  disc.leaseDuration = Duration_t(2, 0);
  disc.leaseDuration_announcementperiod = Duration_t(0, 250'000'000);
  disc.initial_announcements.count = 5;
  disc.initial_announcements.period = Duration_t(0, 50'000'000);

  pq.transport().use_builtin_transports = false;
  if (transport.shared_memory) {
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    pq.transport().user_transports.push_back(shm);
  }
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  // Enough ports probed per initial peer for a few dozen participants on one host.
  udp->maxInitialPeersRange = 64;
  udp->sendBufferSize = 1 << 22;
  udp->receiveBufferSize = 1 << 22;
  std::vector<std::string> peers = transport.peers;
  if (transport.interfaces.empty()) {
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    peers.emplace_back("127.0.0.1");
  } else {
    for (const auto& ip : transport.interfaces) udp->interfaceWhiteList.push_back(ip);
  }
  pq.transport().user_transports.push_back(udp);
  for (const auto& ip : peers) {
    eprosima::fastrtps::rtps::Locator_t loc;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, ip);
    pq.wire_protocol().builtin.initialPeersList.push_back(loc);
  }

  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain_id), pq);
  if (participant_ == nullptr) {
    throw std::runtime_error("Fast DDS refused to create the participant '" + name + "' on domain " +
                             std::to_string(domain_id));
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    throw std::runtime_error("cannot create DDS publisher/subscriber for " + name);
  }
}

Participant::~Participant() {
  if (participant_ == nullptr) return;
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

}  // namespace vantage::dds
