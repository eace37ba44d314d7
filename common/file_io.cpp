#include "common/file_io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <utility>

namespace vantage::io {
namespace {

[[noreturn]] void Throw(const std::string& path, const char* what, int err) {
  // Appended piece by piece: g++ 12 -O3 warns (falsely, -Wrestrict) on the operator+ chain.
  std::string msg = "cannot write ";
  msg.append(path).append(": ").append(what).append(": ").append(std::strerror(err));
  throw std::runtime_error(msg);
}

void SyncDirectoryOf(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  const char* dir = parent.empty() ? "." : parent.c_str();
  const int fd = ::open(dir, O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;  // the rename is done; a directory we cannot open cannot be synced either
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void RequireRegularFile(const std::string& path, std::uintmax_t max_bytes,
                        const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw std::runtime_error(path + ": cannot open " + what + " (" + std::strerror(errno) + ")");
  }
  if (!S_ISREG(st.st_mode)) {
    const char* kind = S_ISDIR(st.st_mode)    ? "a directory"
                       : S_ISFIFO(st.st_mode) ? "a FIFO"
                       : S_ISCHR(st.st_mode)  ? "a character device"
                       : S_ISBLK(st.st_mode)  ? "a block device"
                       : S_ISSOCK(st.st_mode) ? "a socket"
                                              : "not a file";
    throw std::runtime_error(path + ": " + what + " is " + kind + ", not a regular file");
  }
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes) {
    throw std::runtime_error(path + ": " + what + " has " + std::to_string(st.st_size) +
                             " bytes, more than the " + std::to_string(max_bytes) + " it may have");
  }
}

void WriteFileAtomic(const std::string& path, std::string_view content) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) Throw(path, "open", errno);
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t w = ::write(fd, content.data() + done, content.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const int err = w < 0 ? errno : ENOSPC;
      ::close(fd);
      ::unlink(tmp.c_str());
      Throw(path, "write", err);
    }
    done += static_cast<std::size_t>(w);
  }
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    Throw(path, "fsync", err);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    Throw(path, "close", err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    Throw(path, "rename", err);
  }
  SyncDirectoryOf(path);
}

OutputFile::OutputFile(const std::string& path, bool append) : path_(path) {
  file_ = std::fopen(path.c_str(), append ? "a" : "w");
  if (file_ == nullptr) Throw(path_, "open", errno);
  if (append) {
    std::error_code ec;
    const auto n = std::filesystem::file_size(path, ec);
    size_ = ec ? 0 : static_cast<long long>(n);
  }
}

OutputFile::~OutputFile() {
  if (file_ != nullptr) std::fclose(file_);
}

OutputFile::OutputFile(OutputFile&& other) noexcept
    : file_(std::exchange(other.file_, nullptr)),
      path_(std::move(other.path_)),
      size_(other.size_) {}

OutputFile& OutputFile::operator=(OutputFile&& other) noexcept {
  if (this != &other) {
    if (file_ != nullptr) std::fclose(file_);
    file_ = std::exchange(other.file_, nullptr);
    path_ = std::move(other.path_);
    size_ = other.size_;
  }
  return *this;
}

void OutputFile::Fail(const char* what) const { Throw(path_, what, errno != 0 ? errno : EIO); }

void OutputFile::Write(std::string_view text) {
  if (file_ == nullptr) throw std::runtime_error("cannot write " + path_ + ": not open");
  errno = 0;
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) Fail("write");
  size_ += static_cast<long long>(text.size());
}

void OutputFile::Flush(bool durable) {
  if (file_ == nullptr) return;
  errno = 0;
  if (std::fflush(file_) != 0) Fail("flush");
  if (durable && ::fsync(fileno(file_)) != 0) Fail("fsync");
}

void OutputFile::Close() {
  if (file_ == nullptr) return;
  Flush(true);
  std::FILE* f = std::exchange(file_, nullptr);
  errno = 0;
  if (std::fclose(f) != 0) Fail("close");
}

}  // namespace vantage::io
