// Trajectory CSV writing, the formats/ share of fg-filter's wall time: a 10,000-row,
// 13-column trajectory written by the current writer and by the writer as it was before the
// std::to_chars rewrite (kept here as `old_*`), side by side in one run, to a file (atomic
// temp+rename), to /dev/null through a stream, and through the stdout path (buffered in memory,
// then one fwrite; here the FILE* is /dev/null). A benchmark, not a test: nothing passes or fails.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "formats/io.hpp"
#include "formats/trajectory_csv.hpp"
#include "../formats/tests/reference_csv.hpp"

namespace {

constexpr std::size_t kRows = 10000, kCols = 13;

// A smooth 10 s trajectory at 1 kHz with noise in the last digits, like fg-filter's output.
const fg::Table& table() {
  static const fg::Table t = [] {
    fg::Table t;
    t.comments = {"fghocbf fg-filter method fg-hocbf"};
    t.columns = {"t", "x", "y", "z", "vx", "vy", "vz", "xr", "yr", "zr", "h_min", "fx", "fy"};
    std::mt19937_64 rng(5);
    std::normal_distribution<double> noise(0, 1e-6);
    for (std::size_t r = 0; r < kRows; ++r) {
      const double s = 0.001 * static_cast<double>(r);
      std::vector<double> row(kCols);
      row[0] = s;
      for (std::size_t c = 1; c < kCols; ++c)
        row[c] = 0.3 * std::sin(0.7 * s + static_cast<double>(c)) + noise(rng);
      t.rows.push_back(std::move(row));
    }
    return t;
  }();
  return t;
}

// The writer before the rewrite (the test's byte-for-byte reference).
using fgtest::old_csv_text;

void old_write_csv(std::ostream& out, const fg::Table& t) {
  const std::string text = old_csv_text(t);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
}

std::string bench_file() {
  return (std::filesystem::temp_directory_path() /
          ("fg_formats_bench_" + std::to_string(::getpid()) + ".csv"))
      .string();
}

void BM_File_Old(benchmark::State& st) {
  const std::string p = bench_file();
  for (auto _ : st) fg::write_atomic(p, [&](std::ostream& o) { old_write_csv(o, table()); });
  std::filesystem::remove(p);
}
void BM_File_New(benchmark::State& st) {
  const std::string p = bench_file();
  for (auto _ : st) fg::write_atomic(p, [&](std::ostream& o) { fg::write_csv(o, table()); });
  std::filesystem::remove(p);
}
void BM_DevNull_Old(benchmark::State& st) {
  std::ofstream o("/dev/null", std::ios::binary);
  for (auto _ : st) old_write_csv(o, table());
}
void BM_DevNull_New(benchmark::State& st) {
  std::ofstream o("/dev/null", std::ios::binary);
  for (auto _ : st) fg::write_csv(o, table());
}
// fd 1 pointed at /dev/null for the duration of one benchmark (results print after it returns).
struct StdoutToNull {
  int saved = ::dup(1);
  StdoutToNull() {
    std::fflush(stdout);
    std::FILE* n = std::fopen("/dev/null", "wb");
    ::dup2(::fileno(n), 1);
    std::fclose(n);
  }
  ~StdoutToNull() {
    std::fflush(stdout);
    ::dup2(saved, 1);
    ::close(saved);
  }
};

// write_atomic("-") as it was (ostringstream, str() copies the body, one fwrite) vs as it is.
void BM_StdoutPath_Old(benchmark::State& st) {
  StdoutToNull redirect;
  for (auto _ : st) {
    std::ostringstream buf(std::ios::binary);
    old_write_csv(buf, table());
    const std::string s = buf.str();
    std::fwrite(s.data(), 1, s.size(), stdout);
    std::fflush(stdout);
  }
}
void BM_StdoutPath_New(benchmark::State& st) {
  StdoutToNull redirect;
  for (auto _ : st) fg::write_atomic("-", [&](std::ostream& o) { fg::write_csv(o, table()); });
}

}  // namespace

// Interleaved old/new so that machine load hits both alike; report medians of repetitions.
BENCHMARK(BM_File_Old)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_File_New)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DevNull_Old)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DevNull_New)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StdoutPath_Old)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StdoutPath_New)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
