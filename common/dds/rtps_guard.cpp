#include "common/dds/rtps_guard.hpp"

#include <fastdds/rtps/transport/ChainingTransport.h>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>
#include <fastdds/rtps/transport/TransportReceiverInterface.h>
#include <fastrtps/utils/IPLocator.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>

namespace vantage::dds {

namespace {

// RTPS 2.x submessage ids (OMG DDSI-RTPS, 9.4.5.1.1).
constexpr std::uint8_t kPad = 0x01, kAckNack = 0x06, kHeartbeat = 0x07, kGap = 0x08, kInfoTs = 0x09,
                       kInfoSrc = 0x0c, kNackFrag = 0x12, kHeartbeatFrag = 0x13, kData = 0x15,
                       kDataFrag = 0x16, kSrtpsPrefix = 0x33;
constexpr std::size_t kHeader = 20;  // "RTPS", version, vendor, GUID prefix
// ENTITYID_SPDP_BUILTIN_RTPSParticipant_WRITER: the writer of a participant's announcement.
constexpr std::uint8_t kSpdpWriter[4] = {0x00, 0x01, 0x00, 0xc2};

// Under RTPS protection, the entities a real participant still speaks for in clear: the SPDP
// writer and reader (announcements) and the stateless ones (the authentication handshake).
bool ClearUnderRtpsProtection(const std::uint8_t* entity) {
  // The SPDP writer and reader, the stateless (ParticipantStatelessMessage) writer and reader.
  static constexpr std::uint8_t kClear[4][4] = {{0x00, 0x01, 0x00, 0xc2},
                                                {0x00, 0x01, 0x00, 0xc7},
                                                {0x00, 0x02, 0x01, 0xc3},
                                                {0x00, 0x02, 0x01, 0xc4}};
  for (const auto& e : kClear)
    if (std::memcmp(entity, e, 4) == 0) return true;
  return false;
}

// Whether a clear submessage speaks for an entity that RTPS protection always wraps: its
// sender's (a DATA's, HEARTBEAT's or GAP's writer, an ACKNACK's reader).
bool ProtectedEntity(std::uint8_t id, const std::uint8_t* b, std::size_t len) {
  switch (id) {
    case kData:
    case kDataFrag:
      return len >= 12 && !ClearUnderRtpsProtection(b + 8);
    case kHeartbeat:
    case kGap:
    case kHeartbeatFrag:
      return len >= 8 && !ClearUnderRtpsProtection(b + 4);
    case kAckNack:
    case kNackFrag:
      return len >= 8 && !ClearUnderRtpsProtection(b);
    default:
      return false;  // INFO_*, PAD, SEC_*: no entity of their own (Fast DDS checks SEC_*)
  }
}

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

// FNV-1a, 64 bits: whether two announcements are the same bytes.
std::uint64_t Fnv1a(const std::uint8_t* p, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h | 1;  // never 0: 0 is "no announcement"
}

// The first 8 bytes and the `tail` bytes after them of a key, mixed.
std::size_t HashKey(const std::uint8_t* k, std::size_t tail) {
  std::uint64_t a = 0, b = 0;
  std::memcpy(&a, k, 8);
  std::memcpy(&b, k + 8, tail);
  return static_cast<std::size_t>(a * 0x9E3779B97F4A7C15ull ^
                                  (b + 0x7F4A7C159E3779B9ull + (a << 6)));
}

constexpr char kMissionMark[] = "vantage-mission:";
constexpr std::uint16_t kPidSentinel = 0x0001, kPidUserData = 0x002c;

// Calls fn(pid, value, length) for each parameter of the ParameterList p[0, size) (le: its
// endianness) until the sentinel; false when it runs past its end (then it cannot be read).
template <typename Fn>
bool ForEachParameter(const std::uint8_t* p, std::size_t size, bool le, Fn&& fn) {
  for (std::size_t pos = 0; pos + 4 <= size;) {
    const std::uint16_t pid = U16(p + pos, le), len = U16(p + pos + 2, le);
    if (pid == kPidSentinel) return true;
    if (pos + 4 + len > size) return false;
    fn(pid, p + pos + 4, len);
    pos += 4 + ((len + 3u) & ~3u);
  }
  return false;
}

}  // namespace

std::vector<std::uint8_t> MissionMark(const std::string& mission_id) {
  const std::string mark = kMissionMark + mission_id;
  return std::vector<std::uint8_t>(mark.begin(), mark.end());
}

std::string AnnouncedMission(const std::uint8_t* b, std::size_t len, std::uint8_t flags) {
  // DATA: extraFlags, octetsToInlineQos, readerId, writerId, writerSN, [inline QoS], payload
  constexpr std::uint8_t kInlineQos = 0x02, kPayload = 0x04;
  const bool le = (flags & 0x01) != 0;
  if (len < 4 || (flags & kPayload) == 0) return "";
  std::size_t at = 4 + std::size_t{U16(b + 2, le)};
  if (flags & kInlineQos) {
    // skip it: parameters in the submessage's endianness, up to and including the sentinel
    std::size_t q = at;
    bool ended = false;
    while (q + 4 <= len) {
      const std::uint16_t pid = U16(b + q, le), plen = U16(b + q + 2, le);
      q += 4 + ((plen + 3u) & ~3u);
      if (pid == kPidSentinel) {
        ended = true;
        break;
      }
    }
    if (!ended || q > len) return "";
    at = q;
  }
  if (at + 4 > len) return "";
  // the serialized payload: PL_CDR_BE (0x0002) or PL_CDR_LE (0x0003), big-endian, then options
  const std::uint16_t scheme = static_cast<std::uint16_t>(b[at] << 8 | b[at + 1]);
  if (scheme != 0x0002 && scheme != 0x0003) return "";
  const bool ple = scheme == 0x0003;
  std::string mission;
  ForEachParameter(
      b + at + 4, len - at - 4, ple,
      [&](std::uint16_t pid, const std::uint8_t* v, std::uint16_t vlen) {
        if (pid != kPidUserData || vlen < 4) return;
        const std::uint32_t n = U32(v, ple);
        constexpr std::size_t kMarkSize = sizeof(kMissionMark) - 1;
        if (n > vlen - 4u || n <= kMarkSize || std::memcmp(v + 4, kMissionMark, kMarkSize) != 0) {
          return;
        }
        mission.assign(reinterpret_cast<const char*>(v + 4 + kMarkSize), n - kMarkSize);
      });
  return mission;
}

std::size_t SubmessageGuard::KeyHash::operator()(const WriterKey& k) const noexcept {
  return HashKey(k.data(), 8);
}

std::size_t SubmessageGuard::PrefixHash::operator()(const Prefix& k) const noexcept {
  return HashKey(k.data(), 4);
}

std::size_t SubmessageGuard::SourceHash::operator()(const Source& s) const noexcept {
  return HashKey(s.address.data(), 8) ^ (std::size_t{s.port} * 0x9E3779B97F4A7C15ull);
}

bool SubmessageGuard::SourceMayBind(const Source& from, Clock::time_point now) {
  auto speaks = [&](const Source& src, const Prefix& p) {
    const auto it = sources_.find(p);
    return it != sources_.end() && !it->second.allowed.empty() &&
           it->second.allowed.front() == src && now - it->second.heard < kRebindAfter;
  };
  auto mine = spoken_by_.find(from);
  if (mine == spoken_by_.end()) {
    if (spoken_by_.size() >= kMaxParticipants &&
        now - last_source_sweep_ >= std::chrono::seconds(1)) {
      last_source_sweep_ = now;  // at most once a second: a sweep walks the whole table
      for (auto e = spoken_by_.begin(); e != spoken_by_.end();) {
        std::erase_if(e->second, [&](const Prefix& p) { return !speaks(e->first, p); });
        e = e->second.empty() ? spoken_by_.erase(e) : std::next(e);
      }
    }
    // A full table counts no new source: its prefixes are bounded by the prefix table alone.
    return true;
  }
  std::erase_if(mine->second, [&](const Prefix& p) { return !speaks(from, p); });
  return mine->second.size() < kMaxPrefixesPerSource;
}

void SubmessageGuard::SpeaksFor(const Source& from, const Prefix& p) {
  if (auto it = spoken_by_.find(from); it != spoken_by_.end()) {
    if (std::find(it->second.begin(), it->second.end(), p) == it->second.end())
      it->second.push_back(p);
  } else if (spoken_by_.size() < kMaxParticipants) {
    spoken_by_.emplace(from, std::vector<Prefix>{p});
  }
}

SubmessageGuard::Refusal SubmessageGuard::Judge(const std::uint8_t* d, std::size_t size,
                                                const Source& from, Clock::time_point now) {
  if (size < kHeader || std::memcmp(d, "RTPS", 4) != 0) return Refusal::kNone;
  // The prefixes the datagram speaks for: its header's, then every INFO_SRC's; and whether it
  // carries the header's participant announcing itself (a DATA of its SPDP writer).
  thread_local std::vector<Prefix> claimed;
  claimed.clear();
  Prefix header;
  std::memcpy(header.data(), d + 8, 12);
  claimed.push_back(header);
  bool announces = false, as_header = true;
  std::uint64_t content = 0;  // the announcement's bytes, hashed
  // Under RTPS protection a real message starts with SRTPS_PREFIX: a clear one may hold only
  // what a participant says in clear.
  const bool clear = rtps_protected_ && size > kHeader && d[kHeader] != kSrtpsPrefix;
  bool clear_protected = false, other_mission = false;
  ForEachSubmessage(
      d, size, [&](std::size_t pos, std::uint8_t id, bool, const std::uint8_t* b, std::size_t len) {
        clear_protected = clear_protected || (clear && ProtectedEntity(id, b, len));
        if (id == kInfoSrc && len >= 20) {
          Prefix p;
          std::memcpy(p.data(), b + 8, 12);
          claimed.push_back(p);
          as_header = p == header;
        } else if ((id == kData || id == kDataFrag) && len >= 12 && as_header &&
                   std::memcmp(b + 8, kSpdpWriter, 4) == 0) {
          announces = true;
          content = Fnv1a(b, len);
          if (!mission_.empty() && id == kData) {
            const std::string said = AnnouncedMission(b, len, d[pos + 1]);
            other_mission = other_mission || (!said.empty() && said != mission_);
          }
        }
      });
  if (clear_protected) {
    ++refused_;
    return Refusal::kClearUnderProtection;
  }
  if (other_mission) {  // before any binding: the datagram is not taken in at all
    ++foreign_;
    return Refusal::kOtherMission;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  for (const Prefix& p : claimed) {
    const bool announcing = announces && p == header;
    const std::uint64_t said = announcing ? content : 0;
    const auto it = sources_.find(p);
    if (it == sources_.end()) {
      if (p != header) continue;
      if (!SourceMayBind(from, now)) {
        ++refused_;
        return Refusal::kSourceSpeaksForMany;
      }
      if (sources_.size() >= kMaxParticipants) EvictUnannounced();
      if (sources_.size() < kMaxParticipants) {
        sources_.emplace(p, Bound{{from}, announcing, now, said, {}});
        SpeaksFor(from, p);
        if (!announcing) unannounced_.push_back(p);
      }
      continue;
    }
    Bound& b = it->second;
    if (const auto at = std::find(b.allowed.begin(), b.allowed.end(), from);
        at != b.allowed.end()) {
      if (at != b.allowed.begin() && now - b.heard >= kRebindAfter) {
        // Another socket of a participant whose first has gone quiet: a replayer keeping a dead
        // participant alive (Fast DDS renews a participant's lease on each copy of its
        // announcement), not the participant.
        ++refused_;
        return Refusal::kOtherSource;
      }
      if (at == b.allowed.begin()) {
        if (now - b.heard >= kRebindAfter) SpeaksFor(from, p);  // it speaks for it again
        b.heard = now;
      }
      b.announced = b.announced || announcing;
      if (announcing) b.announcement = said;
      continue;
    }
    const bool barred = std::find(b.barred.begin(), b.barred.end(), from) != b.barred.end();
    if (now - b.heard >= kRebindAfter && !barred) {
      // silent that long: a participant restarted with the prefix (not a socket that was
      // another of this participant's: that one may be a replayer)
      std::vector<Source> former(b.allowed.begin() + 1, b.allowed.end());
      former.insert(former.end(), b.barred.begin(), b.barred.end());
      if (former.size() > kMaxSources) former.resize(kMaxSources);
      b = Bound{{from}, announcing, now, said, std::move(former)};
    } else if (announcing && !b.announced) {
      // the first source never announced the participant: this one does
      b = Bound{{from}, true, now, said, std::move(b.barred)};
    } else if (announcing && !barred && said == b.announcement && b.allowed.size() < kMaxSources) {
      // the participant's announcement to the byte from another socket: another interface of
      // it, or a replay
      b.allowed.push_back(from);
    } else {
      ++refused_;
      return Refusal::kOtherSource;
    }
  }
  return Refusal::kNone;
}

void SubmessageGuard::EvictUnannounced() {
  while (!unannounced_.empty()) {
    const Prefix p = unannounced_.front();
    unannounced_.pop_front();
    const auto it = sources_.find(p);
    if (it != sources_.end() && !it->second.announced) {
      sources_.erase(it);
      return;
    }
  }
}

std::int64_t SubmessageGuard::Saw(const WriterKey& w, std::int64_t sn, Clock::time_point now) {
  auto it = writers_.find(w);
  if (it == writers_.end()) {
    const std::int64_t first = std::clamp<std::int64_t>(sn, 0, kMaxAdvance);  // a rise from 0
    if (writers_.size() >= kMaxWriters && now - last_sweep_ >= std::chrono::seconds(1)) {
      last_sweep_ = now;
      std::erase_if(writers_, [&](const auto& e) { return now - e.second.heard >= kForgetAfter; });
    }
    // No room: judged by this datagram alone.
    if (writers_.size() < kMaxWriters) writers_.emplace(w, Writer{first, now});
    return first;
  }
  Writer& r = it->second;
  r.highest = std::max(r.highest, std::min(sn, r.highest + kMaxAdvance));
  r.heard = now;
  return r.highest;
}

bool SubmessageGuard::TakeGapWalk(std::int64_t walk, Clock::time_point now) {
  const double dt = std::chrono::duration<double>(now - gap_walk_at_).count();
  gap_walk_at_ = now;
  if (dt > 0) gap_walk_ = std::min(kGapWalkBurst, gap_walk_ + dt * kGapWalkRate);
  if (static_cast<double>(walk) > gap_walk_) return false;
  gap_walk_ -= static_cast<double>(walk);
  return true;
}

std::vector<std::size_t> SubmessageGuard::Inspect(const std::uint8_t* d, std::size_t size,
                                                  Clock::time_point now) {
  std::vector<std::size_t> pad;
  if (size < kHeader || std::memcmp(d, "RTPS", 4) != 0) return pad;
  struct Check {
    std::size_t offset;
    WriterKey writer;
    bool gap;
    std::int64_t first;  // GAP: gapStart; HEARTBEAT: firstSN
    std::int64_t last;   // GAP: the last number it declares irrelevant; HEARTBEAT: lastSN
    std::int64_t walk;   // GAP: the numbers Fast DDS walks for it
  };
  struct Seen {
    WriterKey writer;
    std::int64_t sn;  // after counting: the writer's highest
  };
  // Scratch kept per receive thread: this runs for every datagram, and allocates nothing once warm.
  thread_local std::vector<Check> checks;
  thread_local std::vector<Seen> seen;
  checks.clear();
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
            if (len >= 28) {
              const std::int64_t first = Sn(b + 8, le), last = Sn(b + 16, le);
              seen.push_back({key(b + 4), last});
              checks.push_back({pos, key(b + 4), false, first, last, 0});
            }
            break;
          case kGap:
            if (len >= 28) {
              const std::int64_t start = Sn(b + 8, le), base = Sn(b + 16, le);
              const std::uint32_t bits = U32(b + 24, le);
              std::int64_t last = base - 1, walk = base > start ? base - start : 0;
              if (bits > 256 || len < 28 + 4 * ((bits + 31) / 32)) {
                last =
                    std::numeric_limits<std::int64_t>::max();  // malformed set: claims everything
              } else {
                bool found = false;
                for (std::uint32_t i = bits; i-- > 0;) {
                  if ((U32(b + 28 + 4 * (i / 32), le) >> (31 - i % 32)) & 1u) {
                    if (!found) last = base + i;
                    found = true;
                    ++walk;
                  }
                }
              }
              checks.push_back({pos, key(b + 4), true, start, last, walk});
            }
            break;
          default:
            break;  // ACKNACK, INFO_DST/TS/REPLY, NACK_FRAG, HEARTBEAT_FRAG, SEC_*, SRTPS_*: not
                    // ours
        }
      });
  if (checks.empty() && seen.empty()) return pad;
  // The datagram's largest number per writer, counted once (a real writer's HEARTBEAT may follow
  // its GAP): the rise is bounded per datagram, however many submessages it holds.
  std::sort(seen.begin(), seen.end(), [](const Seen& a, const Seen& b) {
    return a.writer != b.writer ? a.writer < b.writer : a.sn > b.sn;
  });
  std::lock_guard<std::mutex> lock(mutex_);
  std::size_t n = 0;
  for (std::size_t i = 0; i < seen.size(); ++i) {
    if (i > 0 && seen[i].writer == seen[i - 1].writer) continue;
    seen[n++] = {seen[i].writer, Saw(seen[i].writer, seen[i].sn, now)};
  }
  seen.resize(n);
  for (const Check& c : checks) {
    std::int64_t high = -1;  // -1: never heard
    const auto s = std::lower_bound(seen.begin(), seen.end(), c.writer,
                                    [](const Seen& a, const WriterKey& k) { return a.writer < k; });
    if (s != seen.end() && s->writer == c.writer) {
      high = s->sn;
    } else if (const auto it = writers_.find(c.writer); it != writers_.end()) {
      high = it->second.highest;
    }
    const bool bad = c.gap ? (high < 0 || c.last > high || !TakeGapWalk(c.walk, now))
                           : (c.first < 1 || c.first > c.last + 1 || c.first - 1 > high);
    if (bad) pad.push_back(c.offset);
  }
  padded_ += pad.size();
  return pad;
}

void SubmessageGuard::Pad(std::uint8_t* data, const std::vector<std::size_t>& offsets) {
  for (std::size_t offset : offsets) data[offset] = kPad;
}

bool SubmessageGuard::Filter(std::uint8_t* data, std::size_t size, Clock::time_point now) {
  const auto pad = Inspect(data, size, now);
  Pad(data, pad);
  return !pad.empty();
}

namespace {

namespace rtps = eprosima::fastdds::rtps;

struct GuardDescriptor final : public rtps::ChainingTransportDescriptor {
  GuardDescriptor(std::shared_ptr<rtps::TransportDescriptorInterface> low, bool is_protected,
                  std::string mission_id, std::shared_ptr<ReceivePorts> receive_ports)
      : ChainingTransportDescriptor(std::move(low)),
        rtps_protected(is_protected),
        mission(std::move(mission_id)),
        ports(std::move(receive_ports)) {}
  rtps::TransportInterface* create_transport() const override;
  bool rtps_protected;
  std::string mission;
  std::shared_ptr<ReceivePorts> ports;
};

class GuardTransport final : public rtps::ChainingTransport {
 public:
  explicit GuardTransport(const GuardDescriptor& d)
      : ChainingTransport(d), descriptor_(d), guard_(d.rtps_protected, d.mission) {}

  rtps::TransportDescriptorInterface* get_configuration() override { return &descriptor_; }

  bool OpenInputChannel(const eprosima::fastrtps::rtps::Locator_t& loc,
                        rtps::TransportReceiverInterface* receiver,
                        std::uint32_t max_message_size) override {
    const bool bound = ChainingTransport::OpenInputChannel(loc, receiver, max_message_size);
    if (descriptor_.ports && !eprosima::fastrtps::rtps::IPLocator::isMulticast(loc))
      descriptor_.ports->Add(loc.port, bound);
    return bound;
  }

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
    const auto why = guard_.Judge(buffer, size, from);
    if (why == SubmessageGuard::Refusal::kOtherMission) {
      // Another mission on the domain: no attack, said once.
      if (!said_foreign_.exchange(true)) {
        spdlog::info(
            "participants of another mission announce themselves on this domain: ignored "
            "(this process discovers only mission '{}''s; common/dds/rtps_guard.hpp)",
            descriptor_.mission);
      }
      return;
    }
    if (why != SubmessageGuard::Refusal::kNone) {
      // At most one line a second (a forger may send thousands); the first refusal is logged,
      // since the last log starts at the clock's epoch.
      const std::uint64_t n = guard_.refused();
      if (Once(last_refusal_log_)) {
        spdlog::warn("dropped a datagram {} ({} so far; common/dds/rtps_guard.hpp)",
                     why == SubmessageGuard::Refusal::kOtherSource
                         ? "claiming a participant that speaks from another source"
                     : why == SubmessageGuard::Refusal::kSourceSpeaksForMany
                         ? "from a socket that already speaks for other live participants (a "
                           "flood of invented ones)"
                         : "with a clear submessage of an entity RTPS protection wraps (a forgery)",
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
    if (Once(last_pad_log_)) {
      spdlog::warn(
          "dropped a GAP or HEARTBEAT that claimed beyond what its writer has sent or walked "
          "over the budget ({} so far; common/dds/rtps_guard.hpp)",
          n);
    }
    next->OnDataReceived(copy.data(), size, local, remote);
  }

 private:
  // True at most once a second per clock (a forger may send thousands of datagrams a second);
  // the first call is true, since the clock starts at the epoch.
  static bool Once(std::atomic<std::chrono::steady_clock::rep>& last_log) {
    constexpr auto kSecond =
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::seconds(1))
            .count();
    const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
    auto last = last_log.load();
    return now - last >= kSecond && last_log.compare_exchange_strong(last, now);
  }

  GuardDescriptor descriptor_;
  SubmessageGuard guard_;
  std::atomic<std::chrono::steady_clock::rep> last_refusal_log_{0}, last_pad_log_{0};
  std::atomic<bool> said_foreign_{false};
};

rtps::TransportInterface* GuardDescriptor::create_transport() const {
  return new GuardTransport(*this);
}

}  // namespace

void ReceivePorts::Add(std::uint32_t port, bool bound) {
  std::lock_guard<std::mutex> lock(mutex_);
  tried_.emplace_back(port, bound);
}

std::vector<std::pair<std::uint32_t, bool>> ReceivePorts::tried() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return tried_;
}

std::string UnreachableNote(int domain, const std::vector<std::pair<std::uint32_t, bool>>& tried) {
  // RTPS's well-known ports (DDSI-RTPS 9.6.1.1): PB = 7400, DG = 250, PG = 2, d1 = 10.
  const std::int64_t first = 7400 + 250 * static_cast<std::int64_t>(domain) + 10;
  const std::int64_t last = first + 2 * (kProbedParticipantIds - 1);
  auto metatraffic = [&](std::uint32_t port) {
    return port >= first && (port - first) % 2 == 0 && port < first + 250 - 10;
  };
  std::int64_t bound = -1;
  std::vector<std::uint32_t> held;
  for (const auto& [port, ok] : tried) {
    if (!metatraffic(port)) continue;
    if (!ok && port <= last) held.push_back(port);
    if (ok && bound < 0) bound = port;
  }
  if (bound < 0 || bound <= last) return "";
  std::string list;
  for (std::size_t i = 0; i < held.size(); ++i) {
    if (i == 3 && held.size() > 5) {
      list += ", … " + std::to_string(held.size() - 4) + " more …, " + std::to_string(held.back());
      break;
    }
    list += (i ? ", " : "") + std::to_string(held[i]);
  }
  return "this process receives discovery on UDP port " + std::to_string(bound) + ", beyond the " +
         std::to_string(kProbedParticipantIds) + " ports peers probe on domain " +
         std::to_string(domain) + " (" + std::to_string(first) + ".." + std::to_string(last) +
         ", every second one): UDP port" + (held.size() == 1 ? " " : "s ") + list +
         (held.size() == 1 ? " was" : " were") +
         " held (by other participants, or by another program), so a peer that has not heard "
         "from this process cannot find it";
}

std::shared_ptr<rtps::TransportDescriptorInterface> GuardedTransport(
    std::shared_ptr<rtps::TransportDescriptorInterface> low, bool rtps_protected,
    const std::string& mission, std::shared_ptr<ReceivePorts> ports) {
  return std::make_shared<GuardDescriptor>(std::move(low), rtps_protected, mission,
                                           std::move(ports));
}

bool GovernanceProtectsRtps(const std::string& governance_path) {
  std::ifstream in(governance_path, std::ios::binary);
  if (!in) throw std::runtime_error(governance_path + ": cannot read the governance");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string open = "<rtps_protection_kind>", close = "</rtps_protection_kind>";
  bool any = false;
  for (std::size_t at = text.find(open); at != std::string::npos; at = text.find(open, at)) {
    at += open.size();
    const std::size_t end = text.find(close, at);
    if (end == std::string::npos) return false;
    std::string kind = text.substr(at, end - at);
    std::erase_if(kind, [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; });
    if (kind != "SIGN" && kind != "ENCRYPT") return false;
    any = true;
  }
  return any;
}

}  // namespace vantage::dds
