// The RTPS filter (common/dds/rtps_guard.hpp) on datagrams built here byte by byte from the RTPS
// 2.3 layout (OMG DDSI-RTPS 9.4.5): which GAPs it PADs, what it learns from DATA and HEARTBEAT,
// and that whatever it does not understand passes untouched.
#include "common/dds/rtps_guard.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <fstream>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace vantage::dds {
namespace {

using Bytes = std::vector<std::uint8_t>;
constexpr std::uint8_t kPad = 0x01, kHeartbeat = 0x07, kGap = 0x08, kInfoSrc = 0x0c, kData = 0x15;

struct Message {
  Bytes b;
  bool le = true;
  explicit Message(std::uint8_t prefix_byte, bool little = true) : le(little) {
    b = {'R', 'T', 'P', 'S', 2, 3, 0x01, 0x0f};
    for (int i = 0; i < 12; ++i) b.push_back(static_cast<std::uint8_t>(prefix_byte + i));
  }
  void U32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i)
      b.push_back(static_cast<std::uint8_t>(le ? v >> (8 * i) : v >> (8 * (3 - i))));
  }
  void Sn(std::int64_t sn) {
    U32(static_cast<std::uint32_t>(static_cast<std::uint64_t>(sn) >> 32));
    U32(static_cast<std::uint32_t>(sn));
  }
  // Submessage header; returns its offset. The length is patched by End().
  std::size_t Begin(std::uint8_t id, std::uint8_t flags = 0) {
    const std::size_t at = b.size();
    b.insert(b.end(), {id, static_cast<std::uint8_t>(flags | (le ? 1 : 0)), 0, 0});
    return at;
  }
  void End(std::size_t at) {
    const auto len = static_cast<std::uint16_t>(b.size() - at - 4);
    b[at + 2] = static_cast<std::uint8_t>(le ? len : len >> 8);
    b[at + 3] = static_cast<std::uint8_t>(le ? len >> 8 : len);
  }
  std::size_t Data(std::uint8_t writer, std::int64_t sn, std::uint8_t kind = 0x02) {
    const auto at = Begin(kData, 0x04);
    b.insert(b.end(), {0, 0, 0, 16});  // extraFlags, octetsToInlineQos
    U32(0);                            // readerId
    b.insert(b.end(), {0, 0, writer, kind});
    Sn(sn);
    U32(0x00010000);  // a serialized payload's header
    End(at);
    return at;
  }
  // The participant's announcement: a DATA of its SPDP writer (ENTITYID 0x000100c2).
  std::size_t Announcement() {
    const auto at = Begin(kData, 0x04);
    b.insert(b.end(), {0, 0, 0, 16});
    U32(0);
    b.insert(b.end(), {0x00, 0x01, 0x00, 0xc2});
    Sn(1);
    U32(0x00030000);  // PL_CDR_LE
    End(at);
    return at;
  }
  // An announcement whose parameter list holds `user_data` (PID_USER_DATA, 0x002c) after a
  // participant GUID (PID_PARTICIPANT_GUID, 0x0050), as Fast DDS lays it out; `inline_qos` puts
  // an inline QoS list (a PID_STATUS_INFO, 0x0071) before the payload, `payload_le` picks
  // PL_CDR_LE or PL_CDR_BE.
  std::size_t Announcement(const std::string& user_data, bool inline_qos = false,
                           bool payload_le = true) {
    const auto at = Begin(kData, static_cast<std::uint8_t>(0x04 | (inline_qos ? 0x02 : 0)));
    U16(0, le);   // extraFlags
    U16(16, le);  // octetsToInlineQos
    U32(0);
    b.insert(b.end(), {0x00, 0x01, 0x00, 0xc2});
    Sn(1);
    if (inline_qos) {
      Pid(0x0071, 4, le);
      U32(0);
      Pid(0x0001, 0, le);
    }
    b.insert(b.end(), {0x00, static_cast<std::uint8_t>(payload_le ? 0x03 : 0x02), 0, 0});
    Pid(0x0050, 16, payload_le);
    for (int i = 0; i < 16; ++i) b.push_back(static_cast<std::uint8_t>(i));
    const auto n = static_cast<std::uint32_t>(user_data.size());
    Pid(0x002c, static_cast<std::uint16_t>(4 + ((n + 3) & ~3u)), payload_le);
    const bool keep = le;
    le = payload_le;
    U32(n);
    le = keep;
    b.insert(b.end(), user_data.begin(), user_data.end());
    while (b.size() % 4 != 0) b.push_back(0);
    Pid(0x0001, 0, payload_le);
    End(at);
    return at;
  }
  void U16(std::uint16_t v, bool little) {
    b.push_back(static_cast<std::uint8_t>(little ? v : v >> 8));
    b.push_back(static_cast<std::uint8_t>(little ? v >> 8 : v));
  }
  void Pid(std::uint16_t pid, std::uint16_t len, bool little) {
    U16(pid, little);
    U16(len, little);
  }
  std::size_t Heartbeat(std::uint8_t writer, std::int64_t first, std::int64_t last) {
    const auto at = Begin(kHeartbeat);
    U32(0);
    b.insert(b.end(), {0, 0, writer, 0x02});
    Sn(first);
    Sn(last);
    U32(1);
    End(at);
    return at;
  }
  std::size_t Gap(std::uint8_t writer, std::int64_t start, std::int64_t base,
                  std::vector<int> set_bits = {}, std::uint32_t num_bits = 0) {
    const auto at = Begin(kGap);
    U32(0);
    b.insert(b.end(), {0, 0, writer, 0x02});
    Sn(start);
    Sn(base);
    U32(num_bits);
    std::vector<std::uint32_t> words((num_bits + 31) / 32, 0);
    for (int i : set_bits) words[static_cast<std::size_t>(i / 32)] |= 1u << (31 - i % 32);
    for (auto w : words) U32(w);
    End(at);
    return at;
  }
  void InfoSrc(std::uint8_t prefix_byte) {
    const auto at = Begin(kInfoSrc);
    U32(0);
    b.insert(b.end(), {2, 3, 0x01, 0x0f});
    for (int i = 0; i < 12; ++i) b.push_back(static_cast<std::uint8_t>(prefix_byte + i));
    End(at);
  }
};

TEST(RtpsGuard, AGapBeyondTheWritersHighestSequenceNumberIsPadded) {
  SubmessageGuard g;
  Message data(10);
  data.Data(1, 100);
  ASSERT_FALSE(g.Filter(data.b.data(), data.b.size()));  // a DATA is never changed
  Message past(10);
  const auto ok = past.Gap(1, 1, 101);  // 1..100: all sent
  EXPECT_FALSE(g.Filter(past.b.data(), past.b.size()));
  EXPECT_EQ(past.b[ok], kGap);
  Message future(10);
  const auto bad = future.Gap(1, 1, 1000000);  // 1..999,999: the forged future
  EXPECT_TRUE(g.Filter(future.b.data(), future.b.size()));
  EXPECT_EQ(future.b[bad], kPad);
  EXPECT_EQ(g.padded(), 1u);
}

TEST(RtpsGuard, TheBitmapsLastSetBitCountsAndAnUnknownWriterIsPadded) {
  SubmessageGuard g;
  Message m(10);
  m.Heartbeat(1, 1, 40);
  const auto within = m.Gap(1, 30, 35, {0, 5}, 8);  // 30..34, 35 and 40: up to 40
  const auto beyond = m.Gap(1, 30, 35, {0, 6}, 8);  // ... and 41: one past
  const auto stranger = m.Gap(2, 1, 2);             // writer 2 never spoke
  EXPECT_TRUE(g.Filter(m.b.data(), m.b.size()));
  EXPECT_EQ(m.b[within], kGap);
  EXPECT_EQ(m.b[beyond], kPad);
  EXPECT_EQ(m.b[stranger], kPad);
}

TEST(RtpsGuard, AHeartbeatAfterItsGapInOneDatagramCoversIt) {
  SubmessageGuard g;
  Message m(10);
  const auto gap = m.Gap(1, 1, 51);
  m.Heartbeat(1, 51, 60);
  EXPECT_FALSE(g.Filter(m.b.data(), m.b.size()));
  EXPECT_EQ(m.b[gap], kGap);
}

TEST(RtpsGuard, OneSubmessageRaisesAKnownWritersHighestByAtMostTheBound) {
  SubmessageGuard g;
  Message first(10);
  first.Data(1, 100);
  g.Filter(first.b.data(), first.b.size());
  Message forged(10);  // a forged HEARTBEAT claiming 10⁶, then a GAP up to it
  forged.Heartbeat(1, 1, 1000000);
  g.Filter(forged.b.data(), forged.b.size());
  const std::int64_t high = 100 + SubmessageGuard::kMaxAdvance;
  Message at(10), past(10);
  const auto a = at.Gap(1, 1, high + 1);
  const auto p = past.Gap(1, 1, high + 2);
  g.Filter(at.b.data(), at.b.size());
  g.Filter(past.b.data(), past.b.size());
  EXPECT_EQ(at.b[a], kGap);
  EXPECT_EQ(past.b[p], kPad);
  // A real writer heard again after a long silence is caught up with by its next submessages.
  for (int i = 0; i < 61; ++i) {
    Message d(10);
    d.Data(1, 1000000);
    g.Filter(d.b.data(), d.b.size());
  }
  Message late(10);
  const auto l = late.Gap(1, 999000, 1000000);
  EXPECT_FALSE(g.Filter(late.b.data(), late.b.size()));
  EXPECT_EQ(late.b[l], kGap);
}

TEST(RtpsGuard, InfoSourceNamesTheWriterAndBigEndianIsRead) {
  SubmessageGuard g;
  Message m(10, /*little=*/false);
  m.Data(1, 100);  // writer 1 of participant 10
  m.InfoSrc(50);
  const auto other = m.Gap(1, 1, 50);  // writer 1 of participant 50: never spoke
  EXPECT_TRUE(g.Filter(m.b.data(), m.b.size()));
  EXPECT_EQ(m.b[other], kPad);
  Message same(10, false);
  const auto mine = same.Gap(1, 1, 101);
  EXPECT_FALSE(g.Filter(same.b.data(), same.b.size()));
  EXPECT_EQ(same.b[mine], kGap);
}

SubmessageGuard::Source From(std::uint8_t ip_last, std::uint32_t port) {
  SubmessageGuard::Source s;
  s.address[12] = 127;
  s.address[15] = ip_last;
  s.port = port;
  return s;
}

// A participant speaks from the source of its first datagram: the same prefix from another
// socket — in the header or in an INFO_SRC — is refused whole (a forger's HEARTBEAT or DATA in the
// writer's name), until the bound source has been silent for kRebindAfter.
TEST(RtpsGuard, AParticipantSpeaksOnlyFromTheSourceItWasFirstHeardFrom) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0{};
  SubmessageGuard g;
  const auto real = From(1, 40001), forger = From(1, 50123);
  Message first(10);
  first.Data(1, 1);
  EXPECT_TRUE(g.Admit(first.b.data(), first.b.size(), real, t0));
  Message hb(10);
  hb.Heartbeat(1, 5000, 5000);
  EXPECT_FALSE(g.Admit(hb.b.data(), hb.b.size(), forger, t0));          // another port
  EXPECT_FALSE(g.Admit(hb.b.data(), hb.b.size(), From(2, 40001), t0));  // another address
  EXPECT_TRUE(g.Admit(hb.b.data(), hb.b.size(), real, t0));             // the writer's own
  Message relay(40);  // the forger's own prefix in the header, the real one in an INFO_SRC
  relay.InfoSrc(10);
  relay.Heartbeat(1, 5000, 5000);
  EXPECT_FALSE(g.Admit(relay.b.data(), relay.b.size(), forger, t0));
  Message other(70);  // a participant never heard of, by INFO_SRC only: not bound by it
  other.InfoSrc(90);
  other.Data(1, 1);
  EXPECT_TRUE(g.Admit(other.b.data(), other.b.size(), forger, t0));
  Message ninety(90);
  ninety.Data(1, 1);
  EXPECT_TRUE(g.Admit(ninety.b.data(), ninety.b.size(), real, t0));  // bound by its own header
  EXPECT_EQ(g.refused(), 3u);
  // Heard within kRebindAfter the binding holds; silent that long, the next source takes it.
  const auto later = t0 + SubmessageGuard::kRebindAfter - std::chrono::milliseconds(1);
  EXPECT_TRUE(g.Admit(first.b.data(), first.b.size(), real, later));
  EXPECT_FALSE(g.Admit(first.b.data(), first.b.size(), forger, later + std::chrono::seconds(4)));
  const auto silent = later + SubmessageGuard::kRebindAfter;
  EXPECT_TRUE(g.Admit(first.b.data(), first.b.size(), forger, silent));
  EXPECT_FALSE(g.Admit(first.b.data(), first.b.size(), real, silent));
  Bytes junk = {'X', 'Y', 'Z', 'W', 1, 2, 3};
  EXPECT_TRUE(g.Admit(junk.data(), junk.size(), forger, t0));
}

// A forger that spoke first — to a process that joined after the participant, before the
// participant's first datagram to it — is outranked by the participant's announcement; a second
// socket of the participant (another interface) is taken once it announces; a source that only
// ever forges is refused throughout.
TEST(RtpsGuard, TheParticipantsAnnouncementOutranksAForgerWhoSpokeFirst) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0{};
  SubmessageGuard g;
  const auto real = From(1, 40001), lo = From(1, 40002), forger = From(1, 50123);
  Message hb(10);
  hb.Heartbeat(1, 5000, 5000);
  EXPECT_TRUE(g.Admit(hb.b.data(), hb.b.size(), forger,
                      t0));  // nothing known of 10 yet: bound to the forger
  Message data(10);
  data.Data(1, 7);
  EXPECT_FALSE(
      g.Admit(data.b.data(), data.b.size(), real, t0));  // not an announcement: waits for one
  Message hello(10);
  hello.Announcement();
  EXPECT_TRUE(g.Admit(hello.b.data(), hello.b.size(), real, t0));  // the announcer takes the prefix
  EXPECT_TRUE(g.Admit(data.b.data(), data.b.size(), real, t0));
  EXPECT_FALSE(g.Admit(hb.b.data(), hb.b.size(), forger, t0));  // the forger is refused from now on
  EXPECT_FALSE(g.Admit(data.b.data(), data.b.size(), lo, t0));  // another socket, not yet announced
  EXPECT_TRUE(g.Admit(hello.b.data(), hello.b.size(), lo, t0));  // ... until it announces
  EXPECT_TRUE(g.Admit(data.b.data(), data.b.size(), lo, t0));
  EXPECT_FALSE(g.Admit(hb.b.data(), hb.b.size(), forger, t0));
  EXPECT_EQ(g.refused(), 4u);
  // A replayed announcement is taken for another socket: what the rule cannot tell (the header).
  EXPECT_TRUE(g.Admit(hello.b.data(), hello.b.size(), forger, t0));
  EXPECT_TRUE(g.Admit(hb.b.data(), hb.b.size(), forger, t0));
}

using Clock = std::chrono::steady_clock;

// A HEARTBEAT moves a reader's low mark to firstSN − 1, and Fast DDS 2.9.1 steps up to it one
// number at a time: firstSN = lastSN = 10⁹ held readers for seconds. It may say no more than its
// writer is known to have used, a known one that rises by kMaxAdvance per datagram at most.
TEST(RtpsGuard, AHeartbeatMayNotMoveAReaderPastWhatItsWriterUsed) {
  const std::int64_t kM = SubmessageGuard::kMaxAdvance;
  struct Case {
    std::int64_t first, last;
    bool padded;
  };
  // Each on a writer whose DATA 100 was heard: its own lastSN lifts the highest to at most
  // 100 + kMaxAdvance.
  const std::vector<Case> cases = {
      {1, 100, false},                 // nothing lost
      {101, 100, false},               // an empty history after 100
      {50, 200, false},                // lastSN 200: highest 200
      {100 + kM + 1, 100000, false},   // as far as one datagram may lift it
      {100 + kM + 2, 100000, true},    // one past
      {1000000000, 1000000000, true},  // the forgery
      {0, 5, true},                    // firstSN 0 does not exist
      {50, 47, true},                  // firstSN > lastSN + 1: malformed
  };
  for (const Case& c : cases) {
    SubmessageGuard g;
    Message data(10);
    data.Data(1, 100);
    g.Filter(data.b.data(), data.b.size());
    Message m(10);
    const auto at = m.Heartbeat(1, c.first, c.last);
    EXPECT_EQ(g.Filter(m.b.data(), m.b.size()), c.padded) << c.first << ".." << c.last;
    EXPECT_EQ(m.b[at], c.padded ? kPad : kHeartbeat) << c.first << ".." << c.last;
  }
  // A writer never heard counts from 0.
  SubmessageGuard g;
  Message fresh(10), far(10);
  const auto f = fresh.Heartbeat(2, kM + 1, 200000);
  const auto r = far.Heartbeat(3, 1000000000, 1000000000);
  g.Filter(fresh.b.data(), fresh.b.size());
  g.Filter(far.b.data(), far.b.size());
  EXPECT_EQ(fresh.b[f], kHeartbeat);
  EXPECT_EQ(far.b[r], kPad);
  // A late joiner to a real writer at 10⁵ (keep-last 1: firstSN = lastSN) gets its HEARTBEAT
  // once the writer's datagrams have lifted the highest there: ⌈10⁵ / kMaxAdvance⌉ of them.
  SubmessageGuard late;
  int datagrams = 0;
  for (bool passed = false; !passed && datagrams < 100; ++datagrams) {
    Message m(10, /*little=*/datagrams % 2 == 0);  // big endian read alike
    const auto at = m.Heartbeat(1, 100000, 100000);
    late.Filter(m.b.data(), m.b.size());
    passed = m.b[at] == kHeartbeat;
  }
  EXPECT_EQ(datagrams, (100000 + kM - 1) / kM);
}

// 200 HEARTBEATs in one datagram, each 2¹⁴ beyond the last, raise the writer's highest by 2¹⁴ in
// all, not 200 × 2¹⁴: the GAP behind them is PADded.
TEST(RtpsGuard, ADatagramRaisesAWritersHighestByTheBoundHoweverManySubmessagesItHolds) {
  SubmessageGuard g;
  Message data(10);
  data.Data(1, 100);
  g.Filter(data.b.data(), data.b.size());
  Message forged(10);
  std::int64_t claimed = 100;
  for (int i = 0; i < 200; ++i) {
    claimed += SubmessageGuard::kMaxAdvance;
    forged.Heartbeat(1, 1, claimed);
  }
  const auto gap = forged.Gap(1, claimed - 10, claimed + 1);
  EXPECT_TRUE(g.Filter(forged.b.data(), forged.b.size()));
  EXPECT_EQ(forged.b[gap], kPad);
  const std::int64_t high = 100 + SubmessageGuard::kMaxAdvance;
  Message at(10), past(10);
  const auto a = at.Gap(1, high - 10, high + 1);
  const auto p = past.Gap(1, high - 10, high + 2);
  EXPECT_FALSE(g.Filter(at.b.data(), at.b.size()));
  EXPECT_TRUE(g.Filter(past.b.data(), past.b.size()));
  EXPECT_EQ(at.b[a], kGap);
  EXPECT_EQ(past.b[p], kPad);
}

// Fast DDS walks every number of a GAP, used or not (2.3 µs each): GAP 1..N of a writer that did
// send N samples, sent again and again, held a reader N × 2.3 µs each time. Over any schedule,
// what the GAPs that pass make it walk stays within kGapWalkBurst + kGapWalkRate × elapsed.
TEST(RtpsGuard, TheGapsThatPassWalkNoMoreThanTheBudgetOverAnySchedule) {
  const Clock::time_point t0 = Clock::now();
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    SubmessageGuard g;
    std::mt19937 rng(seed);
    Clock::time_point t = t0;
    for (int i = 0; i < 10; ++i) {  // the writer at 10⁶, reached in bounded steps
      Message d(10);
      d.Data(1, 1000000);
      g.Filter(d.b.data(), d.b.size(), t);
    }
    Message d(10);
    for (int k = 0; k < 60; ++k) d.Data(static_cast<std::uint8_t>(2 + k), 0);  // other writers
    g.Filter(d.b.data(), d.b.size(), t);
    double walked = 0.0;
    std::uniform_int_distribution<int> span_log(0, 18), gap_ms(0, 400), per_datagram(1, 5);
    for (int i = 0; i < 300; ++i) {
      t += std::chrono::milliseconds(gap_ms(rng));
      Message m(10);
      std::vector<std::pair<std::size_t, std::int64_t>> sent;
      for (int j = per_datagram(rng); j > 0; --j) {
        const std::int64_t span = std::int64_t{1} << span_log(rng);
        const std::int64_t start = 1 + static_cast<std::int64_t>(rng() % 100000);
        sent.push_back({m.Gap(1, start, start + span), span});
      }
      g.Filter(m.b.data(), m.b.size(), t);
      for (const auto& [at, span] : sent)
        if (m.b[at] == kGap) walked += static_cast<double>(span);
      const double elapsed = std::chrono::duration<double>(t - t0).count();
      ASSERT_LE(walked, SubmessageGuard::kGapWalkBurst + SubmessageGuard::kGapWalkRate * elapsed)
          << "seed " << seed << " datagram " << i;
    }
    EXPECT_GT(walked, SubmessageGuard::kGapWalkBurst) << seed;  // and the budget is used
  }
  // A GAP wider than the burst never passes; the writer's HEARTBEAT moves the reader instead.
  SubmessageGuard g;
  for (int i = 0; i < 5; ++i) {
    Message d(10);
    d.Data(1, 70000);
    g.Filter(d.b.data(), d.b.size(), t0);
  }
  Message wide(10);
  const auto w = wide.Gap(1, 1, 65000);
  g.Filter(wide.b.data(), wide.b.size(), t0 + std::chrono::hours(1));
  EXPECT_EQ(wide.b[w], kPad);
  Message hb(10);
  const auto h = hb.Heartbeat(1, 65000, 70000);
  EXPECT_FALSE(g.Filter(hb.b.data(), hb.b.size(), t0 + std::chrono::hours(1)));
  EXPECT_EQ(hb.b[h], kHeartbeat);
}

// A flood of invented writers fills the table but evicts no writer heard within kForgetAfter;
// a writer that finds no room is judged by its datagram alone; once the flood's writers have
// been silent kForgetAfter, there is room again.
TEST(RtpsGuard, AFloodOfInventedWritersEvictsNoRealOne) {
  const Clock::time_point t0 = Clock::now();
  SubmessageGuard g;
  auto raise = [&](std::uint8_t prefix, std::uint8_t writer, std::int64_t to, Clock::time_point t) {
    for (std::int64_t at = 0; at < to; at += SubmessageGuard::kMaxAdvance) {
      Message d(prefix);
      d.Data(writer, to);
      g.Filter(d.b.data(), d.b.size(), t);
    }
  };
  raise(200, 1, 100000, t0);  // the real writer, at 10⁵
  auto gap_passes = [&](std::uint8_t prefix, std::uint8_t writer, std::int64_t last,
                        Clock::time_point t) {
    Message m(prefix);
    const auto at = m.Gap(writer, last, last + 1);
    g.Filter(m.b.data(), m.b.size(), t);
    return m.b[at] == kGap;
  };
  const auto t1 = t0 + std::chrono::seconds(10);
  for (int p = 0; p < 256; ++p) {  // 256 × 256 invented writers (kind 0x03): the table is full
    Message m(static_cast<std::uint8_t>(p));
    for (int w = 0; w < 256; ++w) m.Data(static_cast<std::uint8_t>(w), 5, 0x03);
    g.Filter(m.b.data(), m.b.size(), t1);
  }
  EXPECT_TRUE(gap_passes(200, 1, 100000, t1));  // the real writer is still known at 10⁵
  // A new writer now: its own datagram's numbers count, but nothing is kept of them.
  Message late(201);
  late.Data(9, 50);
  const auto first_gap = late.Gap(9, 40, 51);
  g.Filter(late.b.data(), late.b.size(), t1);
  EXPECT_EQ(late.b[first_gap], kGap);
  EXPECT_FALSE(gap_passes(201, 9, 50, t1));
  // The flood silent for kForgetAfter: the sweep makes room, and the new writer is kept.
  const auto t2 = t1 + SubmessageGuard::kForgetAfter;
  raise(201, 9, 50, t2);
  EXPECT_TRUE(gap_passes(201, 9, 50, t2 + std::chrono::seconds(1)));
}

// Under RTPS protection a real participant wraps every message in SRTPS_PREFIX … SRTPS_POSTFIX
// but its announcement and its authentication handshake; a clear HEARTBEAT, GAP, DATA or ACKNACK
// of any other entity is a forgery, refused whole. Without it they pass as before.
TEST(RtpsGuard, UnderRtpsProtectionAClearSubmessageOfAProtectedEntityIsRefused) {
  const auto from = [] {
    SubmessageGuard::Source s;
    s.address[12] = 127;
    s.address[15] = 1;
    s.port = 40001;
    return s;
  }();
  const Clock::time_point t0{};
  SubmessageGuard plain, full(/*rtps_protected=*/true);
  Message hello(10);
  hello.Announcement();
  Message handshake(10);  // a DATA of the stateless writer (0x000201c3)
  {
    const auto at = handshake.Begin(kData, 0x04);
    handshake.b.insert(handshake.b.end(), {0, 0, 0, 16});
    handshake.b.insert(handshake.b.end(), {0x00, 0x02, 0x01, 0xc4});
    handshake.b.insert(handshake.b.end(), {0x00, 0x02, 0x01, 0xc3});
    handshake.Sn(1);
    handshake.U32(0x00010000);
    handshake.End(at);
  }
  Message wrapped(10);  // SRTPS_PREFIX first: Fast DDS decodes and verifies it
  {
    const auto at = wrapped.Begin(0x33);
    wrapped.U32(0x01020304);
    wrapped.End(at);
    wrapped.Heartbeat(1, 1, 5);  // as if inside (opaque to the guard)
  }
  Message hb(10), gap(10), data(10), acknack(10);
  hb.Heartbeat(1, 5000, 5000);
  gap.Gap(1, 1, 5000);
  data.Data(1, 7);
  {
    const auto at = acknack.Begin(0x06);
    acknack.b.insert(acknack.b.end(), {0, 0, 1, 0x07});  // a user reader
    acknack.b.insert(acknack.b.end(), {0, 0, 1, 0x02});
    acknack.Sn(1);
    acknack.U32(0);
    acknack.U32(1);
    acknack.End(at);
  }
  Message info_then_hb(10);  // INFO_SRC naming the same participant, then the clear HEARTBEAT
  info_then_hb.InfoSrc(10);
  info_then_hb.Heartbeat(1, 5000, 5000);
  for (Message* m : {&hello, &handshake, &wrapped}) {
    EXPECT_TRUE(full.Admit(m->b.data(), m->b.size(), from, t0));
    EXPECT_TRUE(plain.Admit(m->b.data(), m->b.size(), from, t0));
  }
  for (Message* m : {&hb, &gap, &data, &acknack, &info_then_hb}) {
    EXPECT_FALSE(full.Admit(m->b.data(), m->b.size(), from, t0));
    EXPECT_TRUE(plain.Admit(m->b.data(), m->b.size(), from, t0));
  }
  EXPECT_EQ(full.refused(), 5u);
  EXPECT_EQ(plain.refused(), 0u);
}

// The guard's mode comes from the governance Fast DDS enforces: make_pki.sh writes one domain
// rule; --protect full names rtps_protection_kind ENCRYPT, the default NONE.
TEST(RtpsGuard, TheGovernanceSaysWhetherEveryRtpsMessageIsProtected) {
  const std::string dir = ::testing::TempDir();
  auto with = [&](const std::string& name, const std::string& body) {
    const std::string path = dir + "/" + name;
    std::ofstream(path) << "MIME-Version: 1.0\n\n<dds><domain_access_rules><domain_rule>" << body
                        << "</domain_rule></domain_access_rules></dds>\n";
    return GovernanceProtectsRtps(path);
  };
  EXPECT_TRUE(with("full.p7s", "<rtps_protection_kind>ENCRYPT</rtps_protection_kind>"));
  EXPECT_TRUE(with("sign.p7s", "<rtps_protection_kind> SIGN </rtps_protection_kind>"));
  EXPECT_FALSE(with("data.p7s", "<rtps_protection_kind>NONE</rtps_protection_kind>"));
  EXPECT_FALSE(with("none.p7s", "<data_protection_kind>ENCRYPT</data_protection_kind>"));
  EXPECT_FALSE(
      with("mixed.p7s",
           "<rtps_protection_kind>ENCRYPT</rtps_protection_kind></domain_rule><domain_rule>"
           "<rtps_protection_kind>NONE</rtps_protection_kind>"));
  EXPECT_THROW(GovernanceProtectsRtps(dir + "/missing.p7s"), std::runtime_error);
}

// Participant `prefix`'s announcement, heard by `g` from `from` first.
Message Announced(SubmessageGuard* g, std::uint8_t prefix, const SubmessageGuard::Source& from,
                  Clock::time_point t) {
  Message hello(prefix);
  hello.Announcement();
  EXPECT_TRUE(g->Admit(hello.b.data(), hello.b.size(), from, t));
  return hello;
}

// An announcement forged in a participant's name (other bytes than its own: here another
// sequence number, then an empty parameter list) from another socket is refused, and the
// participant keeps its binding; its own announcement to the byte, replayed, is admitted (a
// second interface sends just that). Fast DDS would have taken the forged sequence number for
// the participant's and dropped its real announcements as old.
TEST(RtpsGuard, AnAnnouncementForgedInAParticipantsNameIsRefused) {
  const Clock::time_point t0{};
  SubmessageGuard g;
  const auto real = From(1, 40001), forger = From(1, 50123);
  const Message hello = Announced(&g, 10, real, t0);
  Message forged(10);  // the same, but sequence number 7 and a PL_CDR_BE header
  {
    const auto at = forged.Begin(kData, 0x04);
    forged.b.insert(forged.b.end(), {0, 0, 0, 16});
    forged.U32(0);
    forged.b.insert(forged.b.end(), {0x00, 0x01, 0x00, 0xc2});
    forged.Sn(7);
    forged.U32(0x00020000);
    forged.End(at);
  }
  Message hb(10);
  hb.Heartbeat(1, 5000, 5000);
  EXPECT_FALSE(g.Admit(forged.b.data(), forged.b.size(), forger, t0));
  EXPECT_FALSE(g.Admit(hb.b.data(), hb.b.size(), forger, t0));  // not taken for another socket
  EXPECT_TRUE(g.Admit(hb.b.data(), hb.b.size(), real, t0));
  EXPECT_TRUE(g.Admit(hello.b.data(), hello.b.size(), forger, t0));  // the very bytes: admitted
  EXPECT_TRUE(g.Admit(hb.b.data(), hb.b.size(), forger, t0));
  // The participant announces anew (its data changed): from then on only those bytes count.
  EXPECT_TRUE(g.Admit(forged.b.data(), forged.b.size(), real, t0));
  EXPECT_FALSE(g.Admit(hello.b.data(), hello.b.size(), From(1, 50999), t0));
  EXPECT_EQ(g.refused(), 3u);
}

// A replayer of a participant's announcements is taken for another socket of it while the
// participant's own socket speaks; once that has been silent kRebindAfter (the participant is
// dead), the replayer is refused and may not take the prefix over: Fast DDS renews a
// participant's lease on every copy of its announcement, and a replayed dead simulator kept a
// restarted one from being taken for the simulator. A participant restarted with the prefix,
// from a new socket, still takes it.
TEST(RtpsGuard, AReplayerKeepsNoDeadParticipantAlive) {
  const Clock::time_point t0{};
  SubmessageGuard g;
  const auto real = From(1, 40001), replayer = From(1, 50123), reborn = From(1, 40777);
  Message hello(10);
  hello.Announcement();
  ASSERT_TRUE(g.Admit(hello.b.data(), hello.b.size(), real, t0));
  EXPECT_TRUE(g.Admit(hello.b.data(), hello.b.size(), replayer, t0));
  const auto t1 = t0 + SubmessageGuard::kRebindAfter - std::chrono::milliseconds(1);
  EXPECT_TRUE(g.Admit(hello.b.data(), hello.b.size(), replayer, t1));  // the real one is alive
  const auto dead = t0 + SubmessageGuard::kRebindAfter;  // the real one has said nothing since t0
  EXPECT_FALSE(g.Admit(hello.b.data(), hello.b.size(), replayer, dead));
  EXPECT_FALSE(g.Admit(hello.b.data(), hello.b.size(), replayer, dead + std::chrono::seconds(60)));
  EXPECT_TRUE(g.Admit(hello.b.data(), hello.b.size(), reborn, dead + std::chrono::seconds(61)));
  EXPECT_FALSE(g.Admit(hello.b.data(), hello.b.size(), replayer, dead + std::chrono::seconds(61)));
}

// A source numbered `i` (10.x.y.z:50123), apart from every From(n, port).
SubmessageGuard::Source Numbered(std::uint32_t i) {
  SubmessageGuard::Source s;
  s.address[12] = 10;
  for (int k = 0; k < 3; ++k) s.address[13 + k] = static_cast<std::uint8_t>(i >> (8 * k));
  s.port = 50123;
  return s;
}

// A datagram whose header names invented participant `i` (apart from every Message(n) prefix).
Message Invented(std::uint32_t i) {
  Message junk(0);
  for (int k = 0; k < 4; ++k)
    junk.b[8 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(i >> (8 * k));
  junk.b[12] = 0xee;
  junk.Data(1, 1);
  return junk;
}

// A flood of datagrams with fresh prefixes, each from a socket of its own (a source speaks for a
// few at most: below), fills the prefix table and the table of sources; a full prefix table
// gives up the oldest prefix bound without an announcement, so participants that announced keep
// their binding and a participant that comes after the flood is bound too: forgers of either
// are refused. (Before, a full table let every later prefix pass unbound.)
TEST(RtpsGuard, AFloodOfInventedParticipantsUnbindsNoRealOne) {
  const Clock::time_point t0{};
  SubmessageGuard g;
  const auto real = From(1, 40001), forger = From(1, 50123);
  const Message hello = Announced(&g, 10, real, t0);
  for (std::uint32_t i = 0; i < SubmessageGuard::kMaxParticipants + 5000; ++i) {
    const Message junk = Invented(i);
    ASSERT_TRUE(g.Admit(junk.b.data(), junk.b.size(), Numbered(i), t0)) << i;
  }
  Message hb(10);
  hb.Heartbeat(1, 5000, 5000);
  EXPECT_FALSE(g.Admit(hb.b.data(), hb.b.size(), forger, t0));
  Message late_hello(60);
  late_hello.Announcement();
  EXPECT_TRUE(g.Admit(late_hello.b.data(), late_hello.b.size(), From(1, 40002), t0));
  Message late_hb(60);
  late_hb.Heartbeat(1, 5000, 5000);
  EXPECT_FALSE(g.Admit(late_hb.b.data(), late_hb.b.size(), forger, t0));
  EXPECT_TRUE(g.Admit(late_hb.b.data(), late_hb.b.size(), From(1, 40002), t0));
}

// A socket speaks for one participant (a Fast DDS participant owns its sockets), a few while a
// restarted one reuses its predecessor's port: one that speaks for kMaxPrefixesPerSource live
// ones binds no more, so a flood of invented participants from one socket gets that many
// through. They stay bound while the socket speaks for them; silent kRebindAfter they no longer
// count, and a participant restarted on the port binds at once.
TEST(RtpsGuard, ASocketSpeaksForAFewLiveParticipantsAtMost) {
  using std::chrono::seconds;
  const Clock::time_point t0{};
  SubmessageGuard g;
  const auto forger = From(1, 50123), real = From(1, 40001);
  constexpr auto kMax = SubmessageGuard::kMaxPrefixesPerSource;
  for (std::uint32_t i = 0; i < kMax; ++i) {
    const Message m = Invented(i);
    EXPECT_EQ(g.Judge(m.b.data(), m.b.size(), forger, t0), SubmessageGuard::Refusal::kNone) << i;
  }
  for (std::uint32_t i = kMax; i < 10000; ++i) {
    const Message m = Invented(i);
    ASSERT_EQ(g.Judge(m.b.data(), m.b.size(), forger, t0),
              SubmessageGuard::Refusal::kSourceSpeaksForMany)
        << i;
  }
  EXPECT_EQ(g.refused(), 10000u - kMax);
  Announced(&g, 10, real, t0);  // another socket binds
  // The refused ones were never bound: their prefixes are anyone's.
  const Message late = Invented(kMax);
  EXPECT_TRUE(g.Admit(late.b.data(), late.b.size(), Numbered(7), t0));
  // Kept alive by their socket, the four still count ...
  for (std::uint32_t i = 0; i < kMax; ++i) {
    const Message m = Invented(i);
    EXPECT_TRUE(g.Admit(m.b.data(), m.b.size(), forger, t0 + seconds(3)));
  }
  const Message next = Invented(20000);
  EXPECT_FALSE(g.Admit(next.b.data(), next.b.size(), forger, t0 + seconds(3) + seconds(4)));
  // ... silent kRebindAfter they do not: the socket may bind again (a restart on its port).
  const auto silent = t0 + seconds(3) + SubmessageGuard::kRebindAfter;
  Message reborn(60);
  reborn.Announcement();
  EXPECT_TRUE(g.Admit(reborn.b.data(), reborn.b.size(), forger, silent));
  Message reborn_hb(60);
  reborn_hb.Heartbeat(1, 5, 5);
  EXPECT_FALSE(g.Admit(reborn_hb.b.data(), reborn_hb.b.size(), real, silent));  // bound to it
}

// A seeded campaign against a brute-force count: sockets each inventing participants of their
// own, speaking again for some, silent for random spans. A datagram naming a participant not
// yet bound is refused exactly when its socket has kMaxPrefixesPerSource others it was first to
// speak for and was heard for within kRebindAfter (counted here from the admitted history).
TEST(RtpsGuard, ASourcesLiveParticipantsAreCountedExactlyOverAnySchedule) {
  using std::chrono::milliseconds;
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    std::mt19937 rng(seed);
    SubmessageGuard g;
    constexpr std::uint32_t kSources = 5, kPerSource = 12;
    // Last admitted time of each (source, participant); participants are the source's own.
    std::vector<std::vector<std::optional<Clock::time_point>>> heard(
        kSources, std::vector<std::optional<Clock::time_point>>(kPerSource));
    Clock::time_point now{};
    for (int step = 0; step < 3000; ++step) {
      now += milliseconds(std::uniform_int_distribution<int>(0, 9)(rng) == 0 ? 3000 : 40);
      const auto s = std::uniform_int_distribution<std::uint32_t>(0, kSources - 1)(rng);
      const auto p = std::uniform_int_distribution<std::uint32_t>(0, kPerSource - 1)(rng);
      const Message m = Invented(s * kPerSource + p);
      const auto why = g.Judge(m.b.data(), m.b.size(), Numbered(s), now);
      if (heard[s][p]) {  // bound to this source: always its own
        ASSERT_EQ(why, SubmessageGuard::Refusal::kNone) << "step " << step;
        heard[s][p] = now;
        continue;
      }
      std::size_t live = 0;
      for (const auto& t : heard[s]) live += t && now - *t < SubmessageGuard::kRebindAfter;
      ASSERT_EQ(why, live < SubmessageGuard::kMaxPrefixesPerSource
                         ? SubmessageGuard::Refusal::kNone
                         : SubmessageGuard::Refusal::kSourceSpeaksForMany)
          << "step " << step << " live " << live;
      if (why == SubmessageGuard::Refusal::kNone) heard[s][p] = now;
    }
  }
}

// Domain 5's discovery ports (7400 + 250·5 + 10 + 2 id) are 8660, 8662, …; peers probe ids
// 0..63, 8660..8786. A participant that bound one of them is found; one pushed past them (every
// one held) gets a note naming its port, the range and the held ones.
TEST(RtpsGuard, AParticipantPushedPastTheProbedPortsIsNamed) {
  EXPECT_EQ(UnreachableNote(5, {{8660, true}, {8661, true}}), "");
  EXPECT_EQ(UnreachableNote(5, {{8660, false}, {8661, true}, {8662, true}}), "");  // id 1
  EXPECT_EQ(UnreachableNote(5, {{8786, true}}), "");                               // id 63
  EXPECT_EQ(UnreachableNote(5, {}), "");  // nothing bound: nothing to say
  std::vector<std::pair<std::uint32_t, bool>> tried;
  for (std::uint32_t k = 0; k < 64; ++k) tried.emplace_back(8660 + 2 * k, false);
  tried.emplace_back(8788, true);
  tried.emplace_back(8789, true);  // its user traffic port: not a discovery port
  const std::string note = UnreachableNote(5, tried);
  EXPECT_NE(note.find("UDP port 8788, beyond the 64 ports peers probe on domain 5 (8660..8786"),
            std::string::npos)
      << note;
  EXPECT_NE(note.find("8660, 8662, 8664, … 60 more …, 8786 were held"), std::string::npos) << note;
  // Only one held, past which the next free one lies outside: the port another mission's
  // participants fill up to id 63 and one program holds the last.
  std::vector<std::pair<std::uint32_t, bool>> one = {{8786, false}, {8788, true}};
  EXPECT_NE(UnreachableNote(5, one).find("UDP port 8786 was held"), std::string::npos)
      << UnreachableNote(5, one);
}

std::string Mark(const std::string& mission) {
  const std::vector<std::uint8_t> m = MissionMark(mission);
  return std::string(m.begin(), m.end());
}

// A participant of another mission (its announcement's user data names another id) is refused
// before anything is learnt from it, whatever the endianness or inline QoS: Fast DDS never
// discovers it. One that names this mission, names none, or carries other user data passes, and
// a guard told no mission refuses none.
TEST(RtpsGuard, AnAnnouncementOfAnotherMissionIsRefusedBeforeAnythingIsLearnt) {
  const Clock::time_point t0{};
  const std::string ours = Mark("alpha"), theirs = Mark("beta-2");
  EXPECT_EQ(ours, "vantage-mission:alpha");
  for (const bool le : {true, false}) {
    for (const bool inline_qos : {false, true}) {
      for (const bool payload_le : {true, false}) {
        SCOPED_TRACE(::testing::Message()
                     << "le " << le << " inline " << inline_qos << " payload_le " << payload_le);
        SubmessageGuard g(false, "alpha");
        Message other(10, le);
        const auto at = other.Announcement(theirs, inline_qos, payload_le);
        EXPECT_EQ(
            AnnouncedMission(other.b.data() + at + 4, other.b.size() - at - 4, other.b[at + 1]),
            "beta-2");
        EXPECT_EQ(g.Judge(other.b.data(), other.b.size(), From(1, 40001), t0),
                  SubmessageGuard::Refusal::kOtherMission);
        EXPECT_EQ(g.foreign(), 1u);
        EXPECT_EQ(g.refused(), 0u);  // no attack
        // Nothing was bound: a participant of this mission with that prefix, from another
        // socket, is taken (had the refused one bound it, this would be another source's).
        Message mine(10, le);
        mine.Announcement(ours, inline_qos, payload_le);
        EXPECT_EQ(g.Judge(mine.b.data(), mine.b.size(), From(1, 40002), t0),
                  SubmessageGuard::Refusal::kNone);
        Message unmarked(20, le), stranger(30, le);
        unmarked.Announcement();
        stranger.Announcement("ros2 node data", inline_qos, payload_le);
        EXPECT_TRUE(g.Admit(unmarked.b.data(), unmarked.b.size(), From(1, 40003), t0));
        EXPECT_TRUE(g.Admit(stranger.b.data(), stranger.b.size(), From(1, 40004), t0));
        SubmessageGuard open;
        EXPECT_TRUE(open.Admit(other.b.data(), other.b.size(), From(1, 40001), t0));
      }
    }
  }
}

// However an announcement is cut or its bytes bent, reading its mission stays inside it, and
// the guard either takes it or refuses it as another mission's (seeded; the truncations cover
// every length, the flips one byte at a time).
TEST(RtpsGuard, AMangledAnnouncementIsReadWithinItsBounds) {
  const std::string theirs = Mark("beta");
  Message whole(10);
  const auto at = whole.Announcement(theirs, true);
  std::mt19937 rng(7);
  for (std::size_t cut = at; cut <= whole.b.size(); ++cut) {
    Bytes part(whole.b.begin(), whole.b.begin() + static_cast<std::ptrdiff_t>(cut));
    SubmessageGuard g(false, "alpha");
    const auto why = g.Judge(part.data(), part.size(), From(1, 40001));
    EXPECT_TRUE(why == SubmessageGuard::Refusal::kNone ||
                why == SubmessageGuard::Refusal::kOtherMission)
        << cut;
  }
  for (int trial = 0; trial < 4000; ++trial) {
    Bytes bent = whole.b;
    const std::size_t i = at + 4 + rng() % (bent.size() - at - 4);
    bent[i] = static_cast<std::uint8_t>(rng());
    const std::string said =
        AnnouncedMission(bent.data() + at + 4, bent.size() - at - 4, bent[at + 1]);
    EXPECT_LE(said.size(), theirs.size()) << trial;  // never more than the datagram holds
    SubmessageGuard g(false, "alpha");
    const auto why = g.Judge(bent.data(), bent.size(), From(1, 40001));
    EXPECT_TRUE(why == SubmessageGuard::Refusal::kNone ||
                why == SubmessageGuard::Refusal::kOtherMission);
  }
}

TEST(RtpsGuard, WhatIsNotUnderstoodPassesUntouched) {
  SubmessageGuard g;
  Bytes junk = {'X', 'Y', 'Z', 'W', 1, 2, 3};
  const Bytes junk0 = junk;
  EXPECT_FALSE(g.Filter(junk.data(), junk.size()));
  EXPECT_EQ(junk, junk0);
  Message truncated(10);
  truncated.Gap(1, 1, 1000000);
  truncated.b.resize(truncated.b.size() - 6);  // its length runs past the datagram
  const Bytes t0 = truncated.b;
  EXPECT_FALSE(g.Filter(truncated.b.data(), truncated.b.size()));
  EXPECT_EQ(truncated.b, t0);
  Message secure(10);
  const auto at = secure.Begin(0x31);  // SEC_PREFIX, opaque
  secure.U32(0x08010000);
  secure.End(at);
  const Bytes s0 = secure.b;
  EXPECT_FALSE(g.Filter(secure.b.data(), secure.b.size()));
  EXPECT_EQ(secure.b, s0);
}

}  // namespace
}  // namespace vantage::dds
