// Files the run record and recovery rely on, written so that a failure is never silent:
// every write, flush and close is checked, and an error names the path and the reason
// (a full disk, a read-only directory). Whole files (summary.json, processes.json, the
// snapshot index) are written aside, fsync'ed and renamed over the old one, so a reader or
// a crash sees the old file or the new one, never half of one.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace vantage::io {

/// Checks that `path` names a regular file (symbolic links followed) of at most `max_bytes`, before
/// anything reads it: a FIFO would block the reader forever, /dev/zero or /dev/urandom would
/// grow it without end. Throws std::runtime_error("PATH: why"), `what` naming the file's role
/// ("the scenario file", "the terrain file").
void RequireRegularFile(const std::string& path, std::uintmax_t max_bytes, const std::string& what);

/// Writes `content` to `path` atomically and durably: PATH.tmp, fsync, rename, fsync of the
/// directory. Throws std::runtime_error("cannot write PATH: reason").
void WriteFileAtomic(const std::string& path, std::string_view content);

/// An append-only text file (metrics.csv): buffered, every write checked. Throws
/// std::runtime_error naming the path when the file cannot be opened, written or closed.
class OutputFile {
 public:
  OutputFile() = default;
  /// `append`: keep what is there (after a resume); otherwise start empty.
  OutputFile(const std::string& path, bool append);
  ~OutputFile();
  OutputFile(OutputFile&& other) noexcept;
  OutputFile& operator=(OutputFile&& other) noexcept;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void Write(std::string_view text);
  /// Pushes the buffer to the kernel (it then survives the process); `durable` also fsyncs.
  void Flush(bool durable = false);
  /// Flushes, fsyncs and closes; throws on failure. The destructor closes without throwing.
  void Close();
  /// Bytes written since the file was opened, plus what it held when opened for appending.
  long long size() const { return size_; }
  bool is_open() const { return file_ != nullptr; }
  const std::string& path() const { return path_; }

 private:
  [[noreturn]] void Fail(const char* what) const;
  std::FILE* file_ = nullptr;
  std::string path_;
  long long size_ = 0;
};

}  // namespace vantage::io
