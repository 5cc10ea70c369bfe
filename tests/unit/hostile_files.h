// Hostile input files (tests/data/hostile/<reader>/, written by make_hostile.py): every reader
// of outside bytes must reject each with a clear error, within a second and without growing
// the process by more than 100 MB. The cost of one read is measured here: wall time, and the
// growth of the peak resident set (VmHWM, reset through /proc/self/clear_refs before the read).
#pragma once

#include <sys/resource.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#if defined(__SANITIZE_ADDRESS__)
#define AFFORDFLOW_TEST_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define AFFORDFLOW_TEST_UNDER_ASAN 1
#endif
#endif

namespace affordflow::testing {

inline constexpr double kHostileMaxSeconds = 1.0;
inline constexpr double kHostileMaxGrowthMb = 100.0;

/// The files (or, for directory readers, the directories) of tests/data/hostile/<reader>,
/// sorted; seeds (names starting with "seed_") and the generator are left out.
inline std::vector<std::filesystem::path> hostile_inputs(const std::string& reader) {
  std::vector<std::filesystem::path> out;
  const std::filesystem::path dir = std::filesystem::path("tests/data/hostile") / reader;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("seed_", 0) == 0) continue;
    out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// The bytes of a file ("" when it cannot be read).
inline std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// KB in /proc/self/status for `key` ("VmHWM", "VmRSS"); -1 when absent.
inline long proc_status_kb(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) == 0) return std::stol(line.substr(key.size() + 1));
  }
  return -1;
}

struct ReadCost {
  double seconds = 0;
  double growth_mb = 0;          ///< peak resident set during the read minus before it
  bool memory_measured = false;  ///< false under ASan (its shadow and quarantine) or without /proc
};

/// Runs `read` and measures it. Outside ASan, the address space is also capped (2 GB above what
/// the process maps now) for the read, so that a reader that trusts a header fails here with
/// bad_alloc instead of taking the machine's memory; the measured growth still tells.
template <class F>
ReadCost measure_read(F&& read) {
  ReadCost cost;
#ifndef AFFORDFLOW_TEST_UNDER_ASAN
  {
    std::ofstream clear("/proc/self/clear_refs");
    clear << "5";  // resets VmHWM to the current resident set
  }
  const long before = proc_status_kb("VmRSS");
  rlimit old{};
  getrlimit(RLIMIT_AS, &old);
  const long mapped_kb = proc_status_kb("VmSize");
  rlimit capped = old;
  if (mapped_kb > 0) {
    capped.rlim_cur = static_cast<rlim_t>(mapped_kb) * 1024 + (rlim_t{2} << 30);
    if (old.rlim_cur != RLIM_INFINITY) capped.rlim_cur = std::min(capped.rlim_cur, old.rlim_cur);
    setrlimit(RLIMIT_AS, &capped);
  }
#endif
  const auto t0 = std::chrono::steady_clock::now();
  read();
  cost.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
#ifndef AFFORDFLOW_TEST_UNDER_ASAN
  setrlimit(RLIMIT_AS, &old);
  const long peak = proc_status_kb("VmHWM");
  if (before > 0 && peak > 0) {
    cost.growth_mb = std::max(0L, peak - before) / 1024.0;
    cost.memory_measured = true;
  }
#endif
  return cost;
}

/// The checks every hostile input must pass: an error that names the input, within the time
/// and memory bounds. Inputs named accept_* are valid, if odd (a zlib bomb behind a small image
/// header, a table without rows): they must read, within the same bounds.
inline void expect_clear_rejection(const std::filesystem::path& input, const std::string& error,
                                   const ReadCost& cost, bool names_input = true) {
  SCOPED_TRACE(input.string());
  std::printf("  %-40s %6.3f s %7.1f MB  %s\n", input.filename().c_str(), cost.seconds,
              cost.growth_mb, error.substr(0, 160).c_str());
  if (input.filename().string().rfind("accept_", 0) == 0) {
    EXPECT_EQ(error, "") << "a valid input was rejected";
  } else {
    EXPECT_FALSE(error.empty()) << "accepted";
    if (names_input) {
      EXPECT_NE(error.find(input.filename().string()), std::string::npos)
          << "the error does not name the file: " << error;
    }
  }
  EXPECT_LT(cost.seconds, kHostileMaxSeconds) << error;
  if (cost.memory_measured) {
    EXPECT_LT(cost.growth_mb, kHostileMaxGrowthMb) << error;
  }
}

/// Every input of tests/data/hostile/<reader> through `read` (path -> error, "" = accepted; an
/// exception is a failure). `names_input`: the error must name the file (readers of bytes
/// without a file, such as message decoders, cannot).
template <class Read>
void check_hostile_inputs(const std::string& reader, Read read, bool names_input = true) {
  const auto inputs = hostile_inputs(reader);
  ASSERT_GE(inputs.size(), 11u) << "tests/data/hostile/" << reader << ": at least 11 inputs";
  for (const auto& input : inputs) {
    std::string error;
    bool threw = false;
    const auto cost = measure_read([&] {
      try {
        error = read(input.string());
      } catch (const std::exception& e) {
        threw = true;
        error = std::string("exception: ") + e.what();
      }
    });
    EXPECT_FALSE(threw) << input << ": " << error;
    expect_clear_rejection(input, error, cost, names_input);
  }
}

}  // namespace affordflow::testing
