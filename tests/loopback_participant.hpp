// The QoS of a plain Fast DDS participant for the tests (a peer that is not vantage's: a forger,
// a ROS 2-style subscriber): UDP on loopback only, 127.0.0.1 its one initial peer, as the
// tests' missions are, so nothing leaves the machine.
#pragma once

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <memory>
#include <string>

namespace vantage::test_support {

inline eprosima::fastdds::dds::DomainParticipantQos LoopbackParticipantQos(
    const std::string& name) {
  eprosima::fastdds::dds::DomainParticipantQos q = eprosima::fastdds::dds::PARTICIPANT_QOS_DEFAULT;
  q.name(name);
  q.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  q.transport().user_transports.push_back(udp);
  eprosima::fastrtps::rtps::Locator_t peer;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, "127.0.0.1");
  q.wire_protocol().builtin.initialPeersList.push_back(peer);
  return q;
}

}  // namespace vantage::test_support
