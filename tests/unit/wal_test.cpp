#include "common/wal.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace vantage::wal {
namespace {

std::string TempFile(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (name + "_" + std::to_string(getpid()) + ".wal")).string();
}

TEST(Wal, RecordsRoundTripInOrder) {
  const std::string path = TempFile("roundtrip");
  {
    Writer w(path, true);
    w.Append(1, Encoder().PutString("mission-7"));
    for (std::int64_t k = 0; k < 100; ++k) w.Append(3, Encoder().Put(k).Put(0.1 * static_cast<double>(k)));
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
    std::ofstream(cut_path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(len));
    const ReadResult r = ReadWal(cut_path);
    std::size_t whole = 0;
    while (whole < ends.size() && ends[whole] <= len) ++whole;
    ASSERT_EQ(r.records.size(), whole) << "cut at " << len;
    const std::uintmax_t kept = whole == 0 ? 0 : ends[whole - 1];
    ASSERT_EQ(r.ignored_bytes, len - kept) << "cut at " << len;
  }
  // Appending after the cut resumes a clean log.
  std::ofstream(cut_path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(ends[2] + 4));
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

TEST(Wal, ACorruptRecordEndsTheLogThere) {
  const std::string path = TempFile("corrupt");
  {
    Writer w(path, true);
    for (std::int64_t k = 0; k < 3; ++k) w.Append(2, Encoder().Put(k));
  }
  std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
  f.seekp(9 + 8 + 9 + 2);  // inside the second record's payload
  f.put('\x7f');
  f.close();
  const ReadResult r = ReadWal(path);
  EXPECT_EQ(r.records.size(), 1u);
  EXPECT_EQ(r.ignored_bytes, 2u * (9 + 8));
  EXPECT_THROW(ReadWal(path + ".missing"), std::runtime_error);
  std::filesystem::remove(path);
}

TEST(Wal, ChecksumIsFnv1a) {
  // FNV-1a of the single byte 'a' (0x61) is 0xe40c292c (the published test vector).
  EXPECT_EQ(Checksum('a', nullptr, 0), 0xe40c292cu);
  const unsigned char b[] = {'b'};
  // "ab": 0x4d2505ca.
  EXPECT_EQ(Checksum('a', b, 1), 0x4d2505cau);
}

}  // namespace
}  // namespace vantage::wal
