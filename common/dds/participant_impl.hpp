// Template definitions for participant.hpp.
#pragma once

#include <algorithm>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <stdexcept>

#include "common/dds/impairment.hpp"

namespace vantage::dds {

namespace detail {
eprosima::fastdds::dds::DataWriterQos WriterQos(const TopicQos& q, std::uint32_t bound);
eprosima::fastdds::dds::DataReaderQos ReaderQos(const TopicQos& q, std::uint32_t bound);
/// The XML profile named `topic`, if one is loaded, laid over `qos`
/// (TransportOptions::dds_profiles).
void ApplyProfile(eprosima::fastdds::dds::Publisher* publisher, const std::string& topic,
                  std::uint32_t bound, eprosima::fastdds::dds::DataWriterQos* qos);
void ApplyProfile(eprosima::fastdds::dds::Subscriber* subscriber, const std::string& topic,
                  std::uint32_t bound, eprosima::fastdds::dds::DataReaderQos* qos);
}  // namespace detail

template <typename PubSub>
eprosima::fastdds::dds::Topic* Participant::TopicFor(const std::string& name) {
  auto it = topics_.find(name);
  if (it != topics_.end()) return it->second;
  eprosima::fastdds::dds::TypeSupport type(new PubSub());
  const std::string type_name = DdsTypeName(type.get_type_name());
  if (participant_->find_type(type_name).empty()) {
    if (const std::uint32_t bound = SampleBound(type.get_type_name()); bound > 0)
      type->m_typeSize = bound;
    type->setName(type_name.c_str());
    type.register_type(participant_);
  }
  auto* topic = participant_->create_topic(DdsTopicName(name), type_name,
                                           eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error("cannot create DDS topic " + name);
  topics_[name] = topic;
  return topic;
}

template <typename PubSub>
Writer<PubSub>::Writer(Participant& p, const std::string& topic, const TopicQos& qos,
                       const std::string& partition)
    : participant_(p),
      topic_(topic),
      qos_(qos),
      partition_(partition),
      publisher_(p.publisher(partition)) {
  writer_ = Create();
}

template <typename PubSub>
eprosima::fastdds::dds::DataWriter* Writer<PubSub>::Create() {
  auto* t = participant_.TopicFor<PubSub>(topic_);
  const std::uint32_t bound = participant_.SampleBound(t->get_type_name());
  auto wq = detail::WriterQos(participant_.WithLease(qos_), bound);
  detail::ApplyProfile(publisher_, topic_, bound, &wq);
  auto* w = publisher_->create_datawriter(t, wq, this);
  if (w == nullptr) {
    throw std::runtime_error("cannot create DDS writer on " + topic_ +
                             (partition_.empty() ? "" : " in partition " + partition_) +
                             " (with --secure: not granted by this identity's permissions)");
  }
  return w;
}

template <typename PubSub>
bool Writer<PubSub>::Renew() {
  if (static_cast<int>(retired_.size()) >= kMaxRenewals) return false;
  auto* fresh = Create();
  writer_->set_listener(nullptr);
  retired_.push_back(writer_);
  writer_ = fresh;
  return true;
}

template <typename PubSub>
Writer<PubSub>::~Writer() {
  writer_->set_listener(nullptr);
  publisher_->delete_datawriter(writer_);
  for (auto* w : retired_) publisher_->delete_datawriter(w);
}

template <typename PubSub>
bool Writer<PubSub>::WaitForAcks(std::chrono::milliseconds timeout) {
  const eprosima::fastrtps::Duration_t d(static_cast<long double>(timeout.count()) / 1000.0L);
  return writer_->wait_for_acknowledgments(d) ==
         eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
}

template <typename PubSub>
Reader<PubSub>::Reader(Participant& p, const std::string& topic, const TopicQos& qos,
                       Notifier* notifier, const std::string& partition)
    : participant_(p),
      notifier_(notifier),
      per_drone_(partition == kAllDrones),
      topic_(topic),
      subscriber_(p.subscriber(partition)),
      wake_(std::make_shared<WakeTarget>()) {
  wake_->notifier = notifier;
  auto* t = p.TopicFor<PubSub>(topic);
  const std::uint32_t bound = p.SampleBound(t->get_type_name());
  auto rq = detail::ReaderQos(p.WithLease(qos), bound);
  detail::ApplyProfile(subscriber_, topic, bound, &rq);
  reader_ = subscriber_->create_datareader(t, rq, this);
  if (reader_ == nullptr) {
    throw std::runtime_error("cannot create DDS reader on " + topic +
                             " (with --secure: not granted by this identity's permissions)");
  }
}

template <typename PubSub>
Reader<PubSub>::~Reader() {
  reader_->set_listener(nullptr);
  subscriber_->delete_datareader(reader_);
  std::lock_guard<std::mutex> lock(wake_->mutex);
  wake_->notifier = nullptr;
}

template <typename PubSub>
void Reader<PubSub>::on_data_available(eprosima::fastdds::dds::DataReader* reader) {
  Sample s;
  eprosima::fastdds::dds::SampleInfo info;
  bool any = false;
  while (reader->take_next_sample(&s.msg, &info) ==
         eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    if (DropOnReceipt(topic_)) continue;  // scenario network.loss: a sample lost on the way
    s.publication = info.publication_handle;
    s.received = std::chrono::steady_clock::now();
    const auto delay = DelayOnReceipt(topic_);  // scenario network.latency_ms/jitter_ms
    s.due = s.received + delay;
    std::lock_guard<std::mutex> lock(mutex_);
    mailbox_.push_back(s);
    if (delay.count() > 0) {
      delayed_ = true;
      WakeAt(s.due, wake_);
      continue;  // the wake-up notifies when it falls due
    }
    any = true;
  }
  if (any && notifier_) notifier_->Notify();
}

template <typename PubSub>
void Reader<PubSub>::on_liveliness_changed(
    eprosima::fastdds::dds::DataReader*, const eprosima::fastdds::dds::LivelinessChangedStatus& s) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    liveliness_.push_back({s.last_publication_handle, s.alive_count_change > 0});
  }
  if (notifier_) notifier_->Notify();
}

template <typename PubSub>
std::vector<typename Reader<PubSub>::Sample> Reader<PubSub>::Drain() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<Sample> out;
  if (!per_drone_ && !delayed_) {
    out.assign(std::make_move_iterator(mailbox_.begin()), std::make_move_iterator(mailbox_.end()));
    mailbox_.clear();
    return out;
  }
  const auto now = std::chrono::steady_clock::now();
  std::deque<Sample> held;
  bool still_delayed = false;
  for (Sample& s : mailbox_) {
    if (s.due > now) {  // on its way yet (network.latency_ms/jitter_ms)
      still_delayed = true;
      held.push_back(std::move(s));
      continue;
    }
    if (per_drone_) {
      s.writer_drone = participant_.WriterDrone(s.publication);
      if (s.writer_drone < 0 && now - s.received < std::chrono::seconds(1)) {
        held.push_back(std::move(s));
        continue;
      }
    }
    out.push_back(std::move(s));
  }
  mailbox_.swap(held);
  if (delayed_) {
    std::stable_sort(out.begin(), out.end(),
                     [](const Sample& a, const Sample& b) { return a.due < b.due; });
    delayed_ = still_delayed;
  }
  return out;
}

template <typename PubSub>
void Reader<PubSub>::Requeue(std::vector<Sample> samples) {
  if (samples.empty()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  mailbox_.insert(mailbox_.begin(), std::make_move_iterator(samples.begin()),
                  std::make_move_iterator(samples.end()));
}

template <typename PubSub>
std::vector<typename Reader<PubSub>::LivelinessEvent> Reader<PubSub>::DrainLiveliness() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<LivelinessEvent> out;
  out.swap(liveliness_);
  return out;
}

}  // namespace vantage::dds
