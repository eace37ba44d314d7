// The RTPS filter (common/dds/rtps_guard.hpp) on datagrams built here byte by byte from the RTPS
// 2.3 layout (OMG DDSI-RTPS 9.4.5): which GAPs it PADs, what it learns from DATA and HEARTBEAT,
// and that whatever it does not understand passes untouched.
#include "common/dds/rtps_guard.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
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
  std::size_t Data(std::uint8_t writer, std::int64_t sn) {
    const auto at = Begin(kData, 0x04);
    b.insert(b.end(), {0, 0, 0, 16});  // extraFlags, octetsToInlineQos
    U32(0);                            // readerId
    b.insert(b.end(), {0, 0, writer, 0x02});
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
