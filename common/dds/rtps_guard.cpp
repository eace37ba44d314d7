#include "common/dds/rtps_guard.hpp"

#include <fastdds/rtps/transport/ChainingTransport.h>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>
#include <fastdds/rtps/transport/TransportReceiverInterface.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstring>
#include <limits>

namespace vantage::dds {

namespace {

// RTPS 2.x submessage ids (OMG DDSI-RTPS, 9.4.5.1.1).
constexpr std::uint8_t kPad = 0x01, kHeartbeat = 0x07, kGap = 0x08, kInfoTs = 0x09, kInfoSrc = 0x0c,
                       kData = 0x15, kDataFrag = 0x16;
constexpr std::size_t kHeader = 20;  // "RTPS", version, vendor, GUID prefix
// ENTITYID_SPDP_BUILTIN_RTPSParticipant_WRITER: the writer of a participant's announcement.
constexpr std::uint8_t kSpdpWriter[4] = {0x00, 0x01, 0x00, 0xc2};

std::uint32_t U32(const std::uint8_t* p, bool le) {
  return le ? (std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
               std::uint32_t{p[3]} << 24)
            : (std::uint32_t{p[3]} | std::uint32_t{p[2]} << 8 | std::uint32_t{p[1]} << 16 |
               std::uint32_t{p[0]} << 24);
}
std::uint16_t U16(const std::uint8_t* p, bool le) {
  return le ? static_cast<std::uint16_t>(p[0] | p[1] << 8)
            : static_cast<std::uint16_t>(p[1] | p[0] << 8);
}
// SequenceNumber_t: high (int32) then low (uint32).
std::int64_t Sn(const std::uint8_t* p, bool le) {
  const auto high = static_cast<std::int32_t>(U32(p, le));
  return static_cast<std::int64_t>(
      static_cast<std::uint64_t>(static_cast<std::int64_t>(high)) << 32 | U32(p + 4, le));
}

// Calls fn(offset, id, little_endian, body, length) for each submessage of the RTPS message
// d[0, size) after its header, oldest first, and stops at one whose length runs past the
// datagram (malformed: Fast DDS refuses it). A length of 0 runs to the end of the message.
template <typename Fn>
void ForEachSubmessage(const std::uint8_t* d, std::size_t size, Fn&& fn) {
  for (std::size_t pos = kHeader; pos + 4 <= size;) {
    const std::uint8_t id = d[pos];
    const bool le = (d[pos + 1] & 0x01) != 0;
    std::size_t len = U16(d + pos + 2, le);
    const std::size_t body = pos + 4;
    if (len == 0 && id != kPad && id != kInfoTs) len = size - body;
    if (body + len > size) break;
    fn(pos, id, le, d + body, len);
    pos = body + ((len + 3) & ~std::size_t{3});
  }
}

// The first 8 bytes and the `tail` bytes after them of a key, mixed.
std::size_t HashKey(const std::uint8_t* k, std::size_t tail) {
  std::uint64_t a = 0, b = 0;
  std::memcpy(&a, k, 8);
  std::memcpy(&b, k + 8, tail);
  return static_cast<std::size_t>(a * 0x9E3779B97F4A7C15ull ^
                                  (b + 0x7F4A7C159E3779B9ull + (a << 6)));
}

}  // namespace

std::size_t SubmessageGuard::KeyHash::operator()(const WriterKey& k) const noexcept {
  return HashKey(k.data(), 8);
}

std::size_t SubmessageGuard::PrefixHash::operator()(const Prefix& k) const noexcept {
  return HashKey(k.data(), 4);
}

bool SubmessageGuard::Admit(const std::uint8_t* d, std::size_t size, const Source& from,
                            std::chrono::steady_clock::time_point now) {
  if (size < kHeader || std::memcmp(d, "RTPS", 4) != 0) return true;
  // The prefixes the datagram speaks for: its header's, then every INFO_SRC's; and whether it
  // carries the header's participant announcing itself (a DATA of its SPDP writer).
  thread_local std::vector<Prefix> claimed;
  claimed.clear();
  Prefix header;
  std::memcpy(header.data(), d + 8, 12);
  claimed.push_back(header);
  bool announces = false, as_header = true;
  ForEachSubmessage(
      d, size, [&](std::size_t, std::uint8_t id, bool, const std::uint8_t* b, std::size_t len) {
        if (id == kInfoSrc && len >= 20) {
          Prefix p;
          std::memcpy(p.data(), b + 8, 12);
          claimed.push_back(p);
          as_header = p == header;
        } else if ((id == kData || id == kDataFrag) && len >= 12 && as_header &&
                   std::memcmp(b + 8, kSpdpWriter, 4) == 0) {
          announces = true;
        }
      });
  std::lock_guard<std::mutex> lock(mutex_);
  for (const Prefix& p : claimed) {
    const bool announcing = announces && p == header;
    const auto it = sources_.find(p);
    if (it == sources_.end()) {
      if (p == header && sources_.size() < kMaxParticipants)
        sources_.emplace(p, Bound{{from}, announcing, now});
      continue;
    }
    Bound& b = it->second;
    if (std::find(b.allowed.begin(), b.allowed.end(), from) != b.allowed.end()) {
      b.heard = now;
      b.announced = b.announced || announcing;
      continue;
    }
    if (now - b.heard >= kRebindAfter) {
      b = Bound{
          {from}, announcing, now};  // silent that long: a participant restarted with the prefix
    } else if (announcing && !b.announced) {
      b = Bound{
          {from}, true, now};  // the first source never announced the participant: this one does
    } else if (announcing && b.allowed.size() < kMaxSources) {
      b.allowed.push_back(
          from);  // another socket of the participant (another interface), or a replay
      b.heard = now;
    } else {
      ++refused_;
      return false;
    }
  }
  return true;
}

void SubmessageGuard::Saw(const WriterKey& w, std::int64_t sn) {
  auto it = highest_.find(w);
  if (it == highest_.end()) {
    if (highest_.size() >= kMaxWriters) highest_.clear();
    highest_.emplace(w, sn);
    return;
  }
  it->second = std::max(it->second, std::min(sn, it->second + kMaxAdvance));
}

std::vector<std::size_t> SubmessageGuard::Inspect(const std::uint8_t* d, std::size_t size) {
  std::vector<std::size_t> pad;
  if (size < kHeader || std::memcmp(d, "RTPS", 4) != 0) return pad;
  struct Gap {
    std::size_t offset;
    WriterKey writer;
    std::int64_t last;  // the last sequence number it declares irrelevant
  };
  struct Seen {
    WriterKey writer;
    std::int64_t sn;
  };
  // Scratch kept per receive thread: this runs for every datagram, and allocates nothing once warm.
  thread_local std::vector<Gap> gaps;
  thread_local std::vector<Seen> seen;
  gaps.clear();
  seen.clear();
  WriterKey source{};
  std::memcpy(source.data(), d + 8, 12);
  auto key = [&](const std::uint8_t* entity) {
    WriterKey k = source;
    std::memcpy(k.data() + 12, entity, 4);
    return k;
  };
  ForEachSubmessage(
      d, size,
      [&](std::size_t pos, std::uint8_t id, bool le, const std::uint8_t* b, std::size_t len) {
        switch (id) {
          case kInfoSrc:
            if (len >= 20) std::memcpy(source.data(), b + 8, 12);
            break;
          case kData:
          case kDataFrag:
            if (len >= 20) seen.push_back({key(b + 8), Sn(b + 12, le)});
            break;
          case kHeartbeat:
            if (len >= 28) seen.push_back({key(b + 4), Sn(b + 16, le)});
            break;
          case kGap:
            if (len >= 28) {
              const std::int64_t base = Sn(b + 16, le);
              const std::uint32_t bits = U32(b + 24, le);
              std::int64_t last = base - 1;
              if (bits > 256 || len < 28 + 4 * ((bits + 31) / 32)) {
                last =
                    std::numeric_limits<std::int64_t>::max();  // malformed set: claims everything
              } else {
                for (std::uint32_t i = bits; i-- > 0;) {
                  if ((U32(b + 28 + 4 * (i / 32), le) >> (31 - i % 32)) & 1u) {
                    last = base + i;
                    break;
                  }
                }
              }
              gaps.push_back({pos, key(b + 4), last});
            }
            break;
          default:
            break;  // ACKNACK, INFO_DST/TS/REPLY, NACK_FRAG, HEARTBEAT_FRAG, SEC_*, SRTPS_*: not
                    // ours
        }
      });
  if (seen.empty() && gaps.empty()) return pad;
  std::lock_guard<std::mutex> lock(mutex_);
  for (const Seen& s : seen) Saw(s.writer, s.sn);  // a real writer's HEARTBEAT may follow its GAP
  for (const Gap& g : gaps) {
    const auto it = highest_.find(g.writer);
    if (it == highest_.end() || g.last > it->second) pad.push_back(g.offset);
  }
  padded_ += pad.size();
  return pad;
}

void SubmessageGuard::Pad(std::uint8_t* data, const std::vector<std::size_t>& offsets) {
  for (std::size_t offset : offsets) data[offset] = kPad;
}

bool SubmessageGuard::Filter(std::uint8_t* data, std::size_t size) {
  const auto pad = Inspect(data, size);
  Pad(data, pad);
  return !pad.empty();
}

namespace {

namespace rtps = eprosima::fastdds::rtps;

struct GuardDescriptor final : public rtps::ChainingTransportDescriptor {
  explicit GuardDescriptor(std::shared_ptr<rtps::TransportDescriptorInterface> low)
      : ChainingTransportDescriptor(std::move(low)) {}
  rtps::TransportInterface* create_transport() const override;
};

class GuardTransport final : public rtps::ChainingTransport {
 public:
  explicit GuardTransport(const GuardDescriptor& d) : ChainingTransport(d), descriptor_(d) {}

  rtps::TransportDescriptorInterface* get_configuration() override { return &descriptor_; }

  bool send(eprosima::fastrtps::rtps::SenderResource* low,
            const eprosima::fastrtps::rtps::octet* buffer, std::uint32_t size,
            eprosima::fastrtps::rtps::LocatorsIterator* begin,
            eprosima::fastrtps::rtps::LocatorsIterator* end,
            const std::chrono::steady_clock::time_point& timeout) override {
    return low->send(buffer, size, begin, end, timeout);
  }

  void receive(rtps::TransportReceiverInterface* next,
               const eprosima::fastrtps::rtps::octet* buffer, std::uint32_t size,
               const eprosima::fastrtps::rtps::Locator_t& local,
               const eprosima::fastrtps::rtps::Locator_t& remote) override {
    SubmessageGuard::Source from;
    std::memcpy(from.address.data(), remote.address, 16);
    from.port = remote.port;
    if (!guard_.Admit(buffer, size, from)) {
      // At most one line a second (a forger may send thousands); the first refusal is logged,
      // since the last log starts at the clock's epoch.
      const std::uint64_t n = guard_.refused();
      constexpr auto kSecond =
          std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::seconds(1))
              .count();
      const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
      auto last = last_refusal_log_.load();
      if (now - last >= kSecond && last_refusal_log_.compare_exchange_strong(last, now)) {
        spdlog::warn(
            "dropped a datagram claiming a participant that speaks from another source ({} so far; "
            "common/dds/rtps_guard.hpp)",
            n);
      }
      return;
    }
    const auto pad = guard_.Inspect(buffer, size);
    if (pad.empty()) {
      next->OnDataReceived(buffer, size, local, remote);
      return;
    }
    thread_local std::vector<eprosima::fastrtps::rtps::octet> copy;
    copy.assign(buffer, buffer + size);
    SubmessageGuard::Pad(copy.data(), pad);
    const std::uint64_t n = guard_.padded();
    if (n == pad.size() || n / 100 != (n - pad.size()) / 100) {
      spdlog::warn(
          "dropped a GAP beyond what its writer has sent ({} so far; common/dds/rtps_guard.hpp)",
          n);
    }
    next->OnDataReceived(copy.data(), size, local, remote);
  }

 private:
  GuardDescriptor descriptor_;
  SubmessageGuard guard_;
  std::atomic<std::chrono::steady_clock::rep> last_refusal_log_{0};
};

rtps::TransportInterface* GuardDescriptor::create_transport() const {
  return new GuardTransport(*this);
}

}  // namespace

std::shared_ptr<rtps::TransportDescriptorInterface> GuardedTransport(
    std::shared_ptr<rtps::TransportDescriptorInterface> low) {
  return std::make_shared<GuardDescriptor>(std::move(low));
}

}  // namespace vantage::dds
