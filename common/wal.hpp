// A write-ahead log: an append-only file of checksummed records, for the coordinator and the
// simulator to survive being killed (DESIGN.md, Faults).
//
// Record on disk: the magic "VWL" and the format version (one byte, kFormat), u32 payload
// length, u32 CRC-32 (zlib's) of (type, payload), u8 type, payload (little-endian, as this host
// writes it: the log is read back by a build of the same format on the same machine). A log of
// another format (format 1: the magic "VWAL" and an FNV-1a checksum) is refused by name, never
// read as a torn tail. The payload codec stays this header's memcpy of trivially copyable
// values: the records are read back only by this program on this host, so Fast CDR's
// portability buys nothing here, and the format byte says when the layout changes. A record is
// written with one write(2), so a process killed at any moment leaves the file with whole records
// and at most one torn record at the end. ReadWal accepts exactly that: a bad record with no whole
// record after it is a torn tail (reported in ignored_bytes and cut on resume); a bad record with a
// whole record after it (found by its magic) is damage to the file, and ReadWal throws Corrupt
// naming the file and the byte offset rather than silently dropping the rest of the log.
// Durability: records survive the process once write returns (the kernel's page cache). With
// `sync` (scenario run.wal_sync: power) each Append is also fdatasync'ed before it returns, so
// it survives a power cut too — ~150 µs a record on this machine's disk, hence not the default.
#pragma once

#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace vantage::wal {

/// Builds a record payload.
class Encoder {
 public:
  template <typename T>
  Encoder& Put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::size_t at = bytes_.size();
    bytes_.resize(at + sizeof(T));
    std::memcpy(bytes_.data() + at, &v, sizeof(T));
    return *this;
  }
  Encoder& PutString(const std::string& s) {
    Put(static_cast<std::uint32_t>(s.size()));
    const std::size_t at = bytes_.size();
    bytes_.resize(at + s.size());
    if (!s.empty()) std::memcpy(bytes_.data() + at, s.data(), s.size());
    return *this;
  }
  /// A length (u64) and the elements, bit for bit.
  template <typename T>
  Encoder& PutVector(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    Put(static_cast<std::uint64_t>(v.size()));
    const std::size_t at = bytes_.size();
    bytes_.resize(at + v.size() * sizeof(T));
    if (!v.empty()) std::memcpy(bytes_.data() + at, v.data(), v.size() * sizeof(T));
    return *this;
  }
  const std::vector<unsigned char>& bytes() const { return bytes_; }

 private:
  std::vector<unsigned char> bytes_;
};

/// Reads a record payload back; throws std::runtime_error when it runs out.
class Decoder {
 public:
  explicit Decoder(const std::vector<unsigned char>& bytes) : bytes_(bytes) {}
  template <typename T>
  T Get() {
    static_assert(std::is_trivially_copyable_v<T>);
    Need(sizeof(T));
    T v;
    std::memcpy(&v, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  std::string GetString() {
    const auto n = Get<std::uint32_t>();
    Need(n);
    std::string s(reinterpret_cast<const char*>(bytes_.data() + at_), n);
    at_ += n;
    return s;
  }
  template <typename T>
  std::vector<T> GetVector() {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto n = Get<std::uint64_t>();
    if (n > (bytes_.size() - at_) / sizeof(T))
      throw std::runtime_error("write-ahead log record is shorter than its contents");
    std::vector<T> v(static_cast<std::size_t>(n));
    if (n > 0) std::memcpy(v.data(), bytes_.data() + at_, static_cast<std::size_t>(n) * sizeof(T));
    at_ += static_cast<std::size_t>(n) * sizeof(T);
    return v;
  }
  bool done() const { return at_ == bytes_.size(); }

 private:
  void Need(std::size_t n) const {
    if (bytes_.size() - at_ < n)
      throw std::runtime_error("write-ahead log record is shorter than its contents");
  }
  const std::vector<unsigned char>& bytes_;
  std::size_t at_ = 0;
};

struct Record {
  std::uint8_t type = 0;
  std::vector<unsigned char> payload;
};

struct ReadResult {
  std::vector<Record> records;
  std::uint64_t ignored_bytes = 0;  ///< a torn or corrupt tail
};

/// The record layout's version, the magic's last byte.
inline constexpr char kFormat = 2;
/// Marks the start of every record.
inline constexpr char kMagic[4] = {'V', 'W', 'L', kFormat};

/// A log damaged before its last record.
class Corrupt : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads every whole record of `path`. Throws std::runtime_error when it cannot be opened and
/// Corrupt when a record other than the last is damaged.
ReadResult ReadWal(const std::string& path);

/// Appends records to a log. Throws std::runtime_error when the file cannot be written.
class Writer {
 public:
  /// Opens `path` for appending; `truncate` starts a new log. With `keep_bytes`, the file is
  /// first cut to that length (drops a torn tail found by ReadWal).
  Writer(const std::string& path, bool truncate, std::uint64_t keep_bytes = UINT64_MAX,
         bool sync = false);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  void Append(std::uint8_t type, const Encoder& payload);
  std::uint64_t records() const { return records_; }

 private:
  int fd_ = -1;
  bool sync_ = false;
  std::string path_;
  std::uint64_t records_ = 0;
  std::vector<unsigned char> buffer_;
};

/// A log that belongs to another mission, or has no mission record.
class MissionMismatch : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The first record of every process's log: the mission id and the scenario text.
inline constexpr std::uint8_t kMissionRecord = 1;

/// Opens the write-ahead log of a mission at `path` into `log`. Fresh (`resume` false, or no log
/// at `path` yet): a new log whose first record holds `*mission_id` and `scenario_text`, and an
/// empty result (a resumed log's result always holds its mission record). Resume: reads the log,
/// checks that it was written for mission `*mission_id` (when not empty) and `scenario_text`
/// (else MissionMismatch), sets `*mission_id` to the logged id, cuts a torn tail and opens the log
/// for appending; returns what was read (records[0] is the mission record). Throws
/// std::runtime_error when it cannot read or write.
ReadResult OpenMissionLog(const std::string& path, bool resume, const std::string& scenario_text,
                          std::string* mission_id, std::optional<Writer>* log, bool sync = false);

/// Fault injection: what a power cut does to a log written without fdatasync (run.wal_sync:
/// process). Drops the last `records` whole records of `path` (never its mission record) and
/// leaves `torn_bytes` of the first dropped one behind as a torn tail (fewer than the whole
/// record). Returns the records dropped. Throws std::runtime_error when it cannot.
std::uint64_t LoseTail(const std::string& path, std::uint64_t records,
                       std::uint64_t torn_bytes = 0);

/// CRC-32 (zlib's crc32) over the type byte and the payload.
std::uint32_t Checksum(std::uint8_t type, const unsigned char* data, std::size_t size);

}  // namespace vantage::wal
