#include "common/wal.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace vantage::wal {

std::uint32_t Checksum(std::uint8_t type, const unsigned char* data, std::size_t size) {
  std::uint32_t h = 2166136261u;
  auto mix = [&](unsigned char c) {
    h ^= c;
    h *= 16777619u;
  };
  mix(type);
  for (std::size_t i = 0; i < size; ++i) mix(data[i]);
  return h;
}

ReadResult ReadWal(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open the write-ahead log " + path);
  const std::vector<unsigned char> all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ReadResult r;
  std::size_t at = 0;
  constexpr std::size_t kHeader = 4 + 4 + 1;
  while (all.size() - at >= kHeader) {
    std::uint32_t len = 0, sum = 0;
    std::memcpy(&len, all.data() + at, 4);
    std::memcpy(&sum, all.data() + at + 4, 4);
    const std::uint8_t type = all[at + 8];
    if (all.size() - at - kHeader < len) break;  // torn: the process died mid-write
    const unsigned char* payload = all.data() + at + kHeader;
    if (Checksum(type, payload, len) != sum) break;
    r.records.push_back({type, std::vector<unsigned char>(payload, payload + len)});
    at += kHeader + len;
  }
  r.ignored_bytes = all.size() - at;
  return r;
}

Writer::Writer(const std::string& path, bool truncate, std::uint64_t keep_bytes) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | (truncate ? O_TRUNC : 0), 0644);
  if (fd_ < 0) throw std::runtime_error("cannot open " + path + " for writing: " + std::strerror(errno));
  if (!truncate && keep_bytes != UINT64_MAX && ::ftruncate(fd_, static_cast<off_t>(keep_bytes)) != 0) {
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
  buffer_.resize(9 + p.size());
  std::memcpy(buffer_.data(), &len, 4);
  std::memcpy(buffer_.data() + 4, &sum, 4);
  buffer_[8] = type;
  if (!p.empty()) std::memcpy(buffer_.data() + 9, p.data(), p.size());
  std::size_t done = 0;
  while (done < buffer_.size()) {  // one write in practice; a short write is finished here
    const ssize_t w = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw std::runtime_error("cannot append to " + path_ + ": " + std::strerror(errno));
    done += static_cast<std::size_t>(w);
  }
  ++records_;
}

ReadResult OpenMissionLog(const std::string& path, bool resume, const std::string& scenario_text,
                          std::string* mission_id, std::optional<Writer>* log) {
  if (!resume) {
    log->emplace(path, true);
    (*log)->Append(kMissionRecord, Encoder().PutString(*mission_id).PutString(scenario_text));
    return {};
  }
  ReadResult r = ReadWal(path);
  if (r.records.empty() || r.records.front().type != kMissionRecord) throw MissionMismatch(path + " has no mission record");
  Decoder d(r.records.front().payload);
  std::string id = d.GetString();
  if (d.GetString() != scenario_text) throw MissionMismatch(path + " was written for another scenario");
  *mission_id = std::move(id);
  log->emplace(path, false, std::filesystem::file_size(path) - r.ignored_bytes);
  return r;
}

}  // namespace vantage::wal
