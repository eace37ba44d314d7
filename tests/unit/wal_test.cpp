#include "common/wal.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>

namespace vantage::wal {
namespace {

std::string TempFile(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (name + "_" + std::to_string(getpid()) + ".wal"))
      .string();
}

TEST(Wal, RecordsRoundTripInOrder) {
  const std::string path = TempFile("roundtrip");
  {
    Writer w(path, true);
    w.Append(1, Encoder().PutString("mission-7"));
    for (std::int64_t k = 0; k < 100; ++k)
      w.Append(3, Encoder().Put(k).Put(0.1 * static_cast<double>(k)));
    EXPECT_EQ(w.records(), 101u);
  }
  const ReadResult r = ReadWal(path);
  ASSERT_EQ(r.records.size(), 101u);
  EXPECT_EQ(r.ignored_bytes, 0u);
  EXPECT_EQ(r.records[0].type, 1);
  EXPECT_EQ(Decoder(r.records[0].payload).GetString(), "mission-7");
  for (std::int64_t k = 0; k < 100; ++k) {
    Decoder d(r.records[k + 1].payload);
    EXPECT_EQ(d.Get<std::int64_t>(), k);
    EXPECT_EQ(d.Get<double>(), 0.1 * static_cast<double>(k));
    EXPECT_TRUE(d.done());
    EXPECT_THROW(d.Get<std::uint8_t>(), std::runtime_error);  // nothing more in it
  }
  std::filesystem::remove(path);
}

// A process killed mid-write leaves a torn last record: every shorter file reads back as the
// whole records before the cut, and the rest is reported, never misread.
TEST(Wal, ATornTailIsIgnoredAtEveryCutPoint) {
  const std::string path = TempFile("torn");
  std::vector<std::uintmax_t> ends;
  {
    Writer w(path, true);
    for (std::int64_t k = 0; k < 5; ++k) {
      w.Append(2, Encoder().Put(k).PutString(std::string(static_cast<std::size_t>(k) * 3, 'x')));
      ends.push_back(std::filesystem::file_size(path));
    }
  }
  const std::uintmax_t full = std::filesystem::file_size(path);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string cut_path = TempFile("torn_cut");
  for (std::uintmax_t len = 0; len <= full; ++len) {
    std::ofstream(cut_path, std::ios::binary | std::ios::trunc)
        .write(bytes.data(), static_cast<std::streamsize>(len));
    const ReadResult r = ReadWal(cut_path);
    std::size_t whole = 0;
    while (whole < ends.size() && ends[whole] <= len) ++whole;
    ASSERT_EQ(r.records.size(), whole) << "cut at " << len;
    const std::uintmax_t kept = whole == 0 ? 0 : ends[whole - 1];
    ASSERT_EQ(r.ignored_bytes, len - kept) << "cut at " << len;
  }
  // Appending after the cut resumes a clean log.
  std::ofstream(cut_path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(ends[2] + 4));
  {
    const ReadResult r = ReadWal(cut_path);
    Writer w(cut_path, false, std::filesystem::file_size(cut_path) - r.ignored_bytes);
    w.Append(2, Encoder().Put(std::int64_t{99}));
  }
  const ReadResult after = ReadWal(cut_path);
  ASSERT_EQ(after.records.size(), 4u);
  EXPECT_EQ(after.ignored_bytes, 0u);
  EXPECT_EQ(Decoder(after.records[3].payload).Get<std::int64_t>(), 99);
  std::filesystem::remove(path);
  std::filesystem::remove(cut_path);
}

// The power cut of fault injection: the last N records go, a prefix of the first of them stays
// as a torn tail, and what is left reads back as exactly the records before them.
TEST(Wal, LoseTailDropsTheLastRecordsAndLeavesATornOne) {
  const std::string path = TempFile("lose_tail");
  std::vector<std::uintmax_t> ends;
  {
    Writer w(path, true);
    w.Append(kMissionRecord, Encoder().PutString("m"));
    ends.push_back(std::filesystem::file_size(path));
    for (std::int64_t k = 0; k < 20; ++k) {
      w.Append(3, Encoder().Put(k));
      ends.push_back(std::filesystem::file_size(path));
    }
  }
  EXPECT_EQ(LoseTail(path, 5, 7), 5u);
  EXPECT_EQ(std::filesystem::file_size(path),
            ends[15] + 7);  // 16 whole records, 7 bytes of the 17th
  ReadResult r = ReadWal(path);
  ASSERT_EQ(r.records.size(), 16u);
  EXPECT_EQ(r.ignored_bytes, 7u);
  EXPECT_EQ(Decoder(r.records.back().payload).Get<std::int64_t>(), 14);
  // A torn tail longer than the record is cut to one byte short of it (still torn, never whole).
  EXPECT_EQ(LoseTail(path, 1, 1000), 1u);
  r = ReadWal(path);
  ASSERT_EQ(r.records.size(), 15u);
  EXPECT_EQ(r.ignored_bytes, ends[15] - ends[14] - 1);
  // The mission record always stays.
  EXPECT_EQ(LoseTail(path, 1000), 14u);
  r = ReadWal(path);
  ASSERT_EQ(r.records.size(), 1u);
  EXPECT_EQ(r.records[0].type, kMissionRecord);
  EXPECT_EQ(LoseTail(path, 3), 0u);
  EXPECT_THROW(LoseTail(path + ".none", 1), std::runtime_error);
  std::filesystem::remove(path);
}

// One flipped byte anywhere before the last record is damage, not a torn tail: an error that
// names the file and the offset (it used to drop every later record silently).
TEST(Wal, ADamagedRecordBeforeTheLastIsAnErrorNamingFileAndOffset) {
  const std::string path = TempFile("corrupt");
  constexpr std::size_t kRec = 13 + 8;  // header + one int64
  {
    Writer w(path, true);
    for (std::int64_t k = 0; k < 5; ++k) w.Append(2, Encoder().Put(k));
  }
  ASSERT_EQ(std::filesystem::file_size(path), 5 * kRec);
  std::ifstream in(path, std::ios::binary);
  const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string copy = TempFile("corrupt_copy");
  // Every byte of records 1..4 (0-based 0..3), flipped: magic, length, checksum, type, payload.
  for (std::size_t at = 0; at < 4 * kRec; ++at) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x5a);
    std::ofstream(copy, std::ios::binary | std::ios::trunc) << bad;
    const std::size_t record = at / kRec;
    try {
      ReadWal(copy);
      ADD_FAILURE() << "byte " << at << " flipped: read without an error";
    } catch (const Corrupt& e) {
      const std::string want = copy + ": damaged record at byte " + std::to_string(record * kRec) +
                               " (record " + std::to_string(record + 1) + ")";
      ASSERT_EQ(std::string(e.what()).rfind(want, 0), 0u) << e.what();
    }
  }
  // The last record damaged is what a torn append looks like: dropped, the rest kept.
  for (std::size_t at = 4 * kRec; at < 5 * kRec; ++at) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x5a);
    std::ofstream(copy, std::ios::binary | std::ios::trunc) << bad;
    const ReadResult r = ReadWal(copy);
    ASSERT_EQ(r.records.size(), 4u) << at;
    ASSERT_EQ(r.ignored_bytes, kRec) << at;
  }
  EXPECT_THROW(ReadWal(path + ".missing"), std::runtime_error);
  std::filesystem::remove(path);
  std::filesystem::remove(copy);
}

TEST(Wal, ASyncedWriterWritesTheSameBytes) {
  const std::string a = TempFile("plain"), b = TempFile("synced");
  {
    Writer plain(a, true), synced(b, true, UINT64_MAX, true);
    for (std::int64_t k = 0; k < 20; ++k) {
      plain.Append(3, Encoder().Put(k).PutString("x"));
      synced.Append(3, Encoder().Put(k).PutString("x"));
    }
  }
  std::ifstream ia(a, std::ios::binary), ib(b, std::ios::binary);
  const std::string sa((std::istreambuf_iterator<char>(ia)), std::istreambuf_iterator<char>());
  const std::string sb((std::istreambuf_iterator<char>(ib)), std::istreambuf_iterator<char>());
  EXPECT_EQ(sa, sb);
  EXPECT_EQ(ReadWal(b).records.size(), 20u);
  std::filesystem::remove(a);
  std::filesystem::remove(b);
}

// A log of another mission (another launcher's run, even of the same scenario) is refused.
TEST(Wal, ALogOfAnotherMissionIsRefused) {
  const std::string path = TempFile("other_mission");
  {
    std::string id = "paper-00000001";
    std::optional<Writer> log;
    OpenMissionLog(path, false, "scenario text", &id, &log);
    log->Append(2, Encoder().Put(std::int64_t{7}));
  }
  std::string other = "paper-00000002";
  std::optional<Writer> log;
  try {
    OpenMissionLog(path, true, "scenario text", &other, &log);
    ADD_FAILURE() << "adopted the log of another mission";
  } catch (const MissionMismatch& e) {
    EXPECT_NE(
        std::string(e.what()).find("belongs to mission 'paper-00000001', not to 'paper-00000002'"),
        std::string::npos)
        << e.what();
  }
  std::string same = "paper-00000001";
  const ReadResult r = OpenMissionLog(path, true, "scenario text", &same, &log);
  EXPECT_EQ(r.records.size(), 2u);
  std::filesystem::remove(path);
}

// Resuming a process that died before its log existed is starting afresh: a new log, and an
// empty result (a resumed log's result always holds its mission record).
TEST(Wal, ResumingWithoutALogStartsAfresh) {
  const std::string path = TempFile("no_log_yet");
  std::filesystem::remove(path);
  std::string id = "paper-00000003";
  std::optional<Writer> log;
  EXPECT_TRUE(OpenMissionLog(path, true, "scenario text", &id, &log).records.empty());
  log.reset();
  std::optional<Writer> again;
  const ReadResult r = OpenMissionLog(path, true, "scenario text", &id, &again);
  ASSERT_EQ(r.records.size(), 1u);
  EXPECT_EQ(r.records[0].type, kMissionRecord);
  std::filesystem::remove(path);
}

TEST(Wal, ChecksumIsCrc32) {
  // CRC-32 (ISO-HDLC, zlib's) of "a" and "ab", and the standard check value of "123456789"
  // (Python's zlib.crc32 gives the same three).
  EXPECT_EQ(Checksum('a', nullptr, 0), 0xe8b7be43u);
  const unsigned char b[] = {'b'};
  EXPECT_EQ(Checksum('a', b, 1), 0x9e83486du);
  const unsigned char rest[] = {'2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(Checksum('1', rest, sizeof rest), 0xcbf43926u);
}

// A log of another format (format 1: "VWAL" and FNV-1a; or a later one) is refused by name,
// not taken for a torn tail (which would resume from nothing).
TEST(Wal, ALogOfAnotherFormatIsRefusedByName) {
  const std::string path = ::testing::TempDir() + "/vantage_wal_format.wal";
  for (const std::string& head :
       {std::string("VWAL\x05\0\0\0", 8), std::string("VWL\x03\x05\0\0\0", 8)}) {
    { std::ofstream(path, std::ios::binary) << head << "abcdefghijklmnop"; }
    try {
      ReadWal(path);
      ADD_FAILURE() << "read a log of another format";
    } catch (const Corrupt&) {
      ADD_FAILURE() << "called it damaged";
    } catch (const std::runtime_error& e) {
      const std::string want = head[2] == 'A' ? "format 1" : "format 3";
      EXPECT_NE(std::string(e.what()).find(path + ": a write-ahead log of " + want),
                std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("this build reads format 2"), std::string::npos)
          << e.what();
    }
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace vantage::wal
