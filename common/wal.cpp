#include "common/wal.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>

namespace vantage::wal {

std::uint32_t Checksum(std::uint8_t type, const unsigned char* data, std::size_t size) {
  uLong crc = crc32(0L, &type, 1);
  if (size > 0) crc = crc32(crc, data, static_cast<uInt>(size));
  return static_cast<std::uint32_t>(crc);
}

namespace {
constexpr std::size_t kHeader = 4 + 4 + 4 + 1;  // magic, length, checksum, type

// True when a whole record with a good checksum starts at `at`.
bool WholeRecordAt(const std::vector<unsigned char>& all, std::size_t at) {
  if (all.size() - at < kHeader || std::memcmp(all.data() + at, kMagic, 4) != 0) return false;
  std::uint32_t len = 0, sum = 0;
  std::memcpy(&len, all.data() + at + 4, 4);
  std::memcpy(&sum, all.data() + at + 8, 4);
  if (all.size() - at - kHeader < len) return false;
  return Checksum(all[at + 12], all.data() + at + kHeader, len) == sum;
}

// Where the first whole record at or after `from` starts (found by its magic), if any.
std::optional<std::size_t> NextWholeRecord(const std::vector<unsigned char>& all,
                                           std::size_t from) {
  const unsigned char* end = all.data() + all.size();
  for (const unsigned char* hit = all.data() + std::min(from, all.size());
       (hit = static_cast<const unsigned char*>(
            memmem(hit, static_cast<std::size_t>(end - hit), kMagic, 4))) != nullptr;
       ++hit) {
    const auto offset = static_cast<std::size_t>(hit - all.data());
    if (WholeRecordAt(all, offset)) return offset;
  }
  return std::nullopt;
}
}  // namespace

ReadResult ReadWal(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open the write-ahead log " + path);
  const std::vector<unsigned char> all((std::istreambuf_iterator<char>(in)),
                                       std::istreambuf_iterator<char>());
  // Another format's log (another vantage version wrote it) is no torn tail: say so. (Only when
  // no record of this format follows: a damaged first record of this format is damage.)
  if (all.size() >= 4 && all[0] == 'V' && all[1] == 'W' &&
      std::memcmp(all.data(), kMagic, 4) != 0 &&
      ((all[2] == 'A' && all[3] == 'L') || all[2] == 'L') && !NextWholeRecord(all, 0)) {
    const int format = all[2] == 'A' ? 1 : static_cast<int>(all[3]);
    throw std::runtime_error(path + ": a write-ahead log of format " + std::to_string(format) +
                             " (another vantage version wrote it); this build reads format " +
                             std::to_string(static_cast<int>(kFormat)) +
                             ": resume it with the build that wrote it, or start the run afresh");
  }
  ReadResult r;
  std::size_t at = 0;
  while (at < all.size()) {
    if (WholeRecordAt(all, at)) {
      std::uint32_t len = 0;
      std::memcpy(&len, all.data() + at + 4, 4);
      const unsigned char* payload = all.data() + at + kHeader;
      r.records.push_back({all[at + 12], std::vector<unsigned char>(payload, payload + len)});
      at += kHeader + len;
      continue;
    }
    // A bad record. A process killed mid-append leaves a prefix of its last record, with
    // nothing after it; whole records after the damage mean the file itself was damaged.
    if (const auto next = NextWholeRecord(all, at + 1)) {
      throw Corrupt(path + ": damaged record at byte " + std::to_string(at) + " (record " +
                    std::to_string(r.records.size() + 1) +
                    ") with whole records after it (the next at byte " + std::to_string(*next) +
                    " of " + std::to_string(all.size()) +
                    "): the log cannot be trusted past byte " + std::to_string(at) +
                    "; not resuming from it");
    }
    break;  // a torn tail
  }
  r.ignored_bytes = all.size() - at;
  return r;
}

Writer::Writer(const std::string& path, bool truncate, std::uint64_t keep_bytes, bool sync)
    : sync_(sync), path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | (truncate ? O_TRUNC : 0), 0644);
  if (fd_ < 0)
    throw std::runtime_error("cannot open " + path + " for writing: " + std::strerror(errno));
  if (!truncate && keep_bytes != UINT64_MAX &&
      ::ftruncate(fd_, static_cast<off_t>(keep_bytes)) != 0) {
    throw std::runtime_error("cannot cut the torn tail of " + path + ": " + std::strerror(errno));
  }
}

Writer::~Writer() {
  if (fd_ >= 0) ::close(fd_);
}

void Writer::Append(std::uint8_t type, const Encoder& payload) {
  const auto& p = payload.bytes();
  const auto len = static_cast<std::uint32_t>(p.size());
  const std::uint32_t sum = Checksum(type, p.data(), p.size());
  buffer_.resize(kHeader + p.size());
  std::memcpy(buffer_.data(), kMagic, 4);
  std::memcpy(buffer_.data() + 4, &len, 4);
  std::memcpy(buffer_.data() + 8, &sum, 4);
  buffer_[12] = type;
  if (!p.empty()) std::memcpy(buffer_.data() + kHeader, p.data(), p.size());
  std::size_t done = 0;
  while (done < buffer_.size()) {  // one write in practice; a short write is finished here
    const ssize_t w = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw std::runtime_error("cannot append to " + path_ + ": " + std::strerror(errno));
    done += static_cast<std::size_t>(w);
  }
  if (sync_ && ::fdatasync(fd_) != 0)
    throw std::runtime_error("cannot sync " + path_ + ": " + std::strerror(errno));
  ++records_;
}

std::uint64_t LoseTail(const std::string& path, std::uint64_t records, std::uint64_t torn_bytes) {
  std::vector<std::uint64_t> starts;  // of every whole record, then the end of the last
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot open the write-ahead log " + path);
    const std::vector<unsigned char> all((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
    std::size_t at = 0;
    while (at < all.size() && WholeRecordAt(all, at)) {
      std::uint32_t len = 0;
      std::memcpy(&len, all.data() + at + 4, 4);
      starts.push_back(at);
      at += kHeader + len;
    }
    starts.push_back(at);
  }
  const std::uint64_t whole = starts.size() - 1;
  const std::uint64_t lost =
      std::min<std::uint64_t>(records, whole > 0 ? whole - 1 : 0);  // the mission record stays
  std::uint64_t size = starts[whole - lost];
  if (lost > 0)
    size +=
        std::min<std::uint64_t>(torn_bytes, starts[whole - lost + 1] - starts[whole - lost] - 1);
  if (::truncate(path.c_str(), static_cast<off_t>(size)) != 0) {
    throw std::runtime_error("cannot cut " + path + ": " + std::strerror(errno));
  }
  return lost;
}

ReadResult OpenMissionLog(const std::string& path, bool resume, const std::string& scenario_text,
                          std::string* mission_id, std::optional<Writer>* log, bool sync) {
  // A process killed before its log existed published nothing that depends on it: resuming
  // it is starting afresh.
  if (!resume || !std::filesystem::exists(path)) {
    log->emplace(path, true, UINT64_MAX, sync);
    (*log)->Append(kMissionRecord, Encoder().PutString(*mission_id).PutString(scenario_text));
    return {};
  }
  ReadResult r = ReadWal(path);
  if (r.records.empty() || r.records.front().type != kMissionRecord)
    throw MissionMismatch(path + " has no mission record");
  Decoder d(r.records.front().payload);
  std::string id = d.GetString();
  if (!mission_id->empty() && id != *mission_id) {
    throw MissionMismatch(path + " belongs to mission '" + id + "', not to '" + *mission_id + "'");
  }
  if (d.GetString() != scenario_text)
    throw MissionMismatch(path + " was written for another scenario");
  *mission_id = std::move(id);
  log->emplace(path, false, std::filesystem::file_size(path) - r.ignored_bytes, sync);
  return r;
}

}  // namespace vantage::wal
