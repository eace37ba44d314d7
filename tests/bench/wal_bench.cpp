// The write-ahead log's record checksum (common/wal.hpp): zlib's CRC-32, which the log uses,
// beside the FNV-1a it used before (format 1), over the record sizes the logs hold (a tick's
// states: ~100 B; a cao iteration's observations: KiB; a coordinator snapshot: MiB), and one
// Append to a file (page cache, no sync) as the coordinator does per tick.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/wal.hpp"

namespace {

std::uint32_t Fnv1a(std::uint8_t type, const unsigned char* data, std::size_t size) {
  std::uint32_t h = 2166136261u;
  h = (h ^ type) * 16777619u;
  for (std::size_t i = 0; i < size; ++i) h = (h ^ data[i]) * 16777619u;
  return h;
}

std::vector<unsigned char> Bytes(std::size_t n) {
  std::vector<unsigned char> b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<unsigned char>(i * 31 + 7);
  return b;
}

void BM_WalChecksumCrc32(benchmark::State& state) {
  const auto b = Bytes(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(vantage::wal::Checksum(1, b.data(), b.size()));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
}
BENCHMARK(BM_WalChecksumCrc32)->Arg(64)->Arg(1024)->Arg(65536)->Arg(1 << 20);

void BM_WalChecksumFnv1a(benchmark::State& state) {
  const auto b = Bytes(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(Fnv1a(1, b.data(), b.size()));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
}
BENCHMARK(BM_WalChecksumFnv1a)->Arg(64)->Arg(1024)->Arg(65536)->Arg(1 << 20);

void BM_WalAppend(benchmark::State& state) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("vantage_wal_bench_" + std::to_string(getpid()) + ".wal"))
                               .string();
  vantage::wal::Encoder e;
  for (int i = 0; i < state.range(0) / 8; ++i) e.Put(static_cast<double>(i));
  {
    vantage::wal::Writer w(path, /*truncate=*/true);
    for (auto _ : state) w.Append(3, e);
  }
  std::filesystem::remove(path);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
}
BENCHMARK(BM_WalAppend)->Arg(128)->Arg(4096);

}  // namespace

BENCHMARK_MAIN();
