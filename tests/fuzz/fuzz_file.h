// Helpers of the file-reader fuzz targets: the readers take paths (PCL, OpenCV and assimp read
// files themselves), so each input is written to a scratch file first.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace affordflow::fuzz {

/// This process's scratch directory (in /dev/shm: memory, not the disk), removed at exit.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path d =
        std::filesystem::path("/dev/shm") / ("affordflow-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    static const std::string keep = d.string();
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(keep, ec);
    });
    return d;
  }();
  return dir;
}

/// Writes the input to scratch_dir()/name and returns the path.
inline std::string write_input(const std::string& name, const uint8_t* data, size_t size) {
  const std::filesystem::path path = scratch_dir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path.string();
}

/// A reader's verdict must be an error naming the file or a success: an empty error on failure
/// or an error that does not say which file is a finding.
inline void check_names(const std::string& error, const std::string& path) {
  if (!error.empty() &&
      error.find(std::filesystem::path(path).filename().string()) == std::string::npos) {
    std::fprintf(stderr, "error without the file's name: %s\n", error.c_str());
    std::abort();
  }
}

}  // namespace affordflow::fuzz
