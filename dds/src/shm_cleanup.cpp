#include "affordflow/dds/shm_cleanup.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <spdlog/spdlog.h>
#include <cctype>
#include <ctime>
#include <filesystem>
#include <mutex>
#include <system_error>

namespace affordflow::dds {

namespace {

enum class LockKind { kNone, kSegment, kPort };

// `fastrtps_` + 16 lower-case letters or digits, or `fastrtps_port` + 1..5 digits; then `_el` or
// `_sl`. `base` gets the name without the suffix.
LockKind lock_kind(const std::string& name, std::string* base) {
  static const std::string prefix = "fastrtps_";
  if (name.size() < prefix.size() + 4 || name.compare(0, prefix.size(), prefix) != 0)
    return LockKind::kNone;
  const std::string suffix = name.substr(name.size() - 3);
  if (suffix != "_el" && suffix != "_sl") return LockKind::kNone;
  const std::string id = name.substr(prefix.size(), name.size() - prefix.size() - 3);
  *base = name.substr(0, name.size() - 3);
  if (id.size() > 4 && id.compare(0, 4, "port") == 0) {
    const std::string digits = id.substr(4);
    if (digits.size() > 5) return LockKind::kNone;
    for (char c : digits)
      if (!std::isdigit(static_cast<unsigned char>(c))) return LockKind::kNone;
    return LockKind::kPort;
  }
  if (id.size() != 16) return LockKind::kNone;
  for (char c : id)
    if (!std::isdigit(static_cast<unsigned char>(c)) &&
        !std::islower(static_cast<unsigned char>(c)))
      return LockKind::kNone;
  return LockKind::kSegment;
}

}  // namespace

ShmCleanup clean_dead_shm_files(const std::string& dir, double min_age_s) {
  namespace fs = std::filesystem;
  ShmCleanup result;
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  if (ec) return result;
  const std::time_t now = std::time(nullptr);
  for (const auto& entry : it) {
    std::string base;
    const std::string name = entry.path().filename().string();
    const LockKind kind = lock_kind(name, &base);
    if (kind == LockKind::kNone) continue;
    const std::string lock = entry.path().string();
    struct stat st {};
    if (::lstat(lock.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    if (static_cast<double>(now - st.st_mtime) < min_age_s) {
      ++result.in_use;
      continue;
    }
    const int fd = ::open(lock.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {  // held: its owner lives
      ::close(fd);
      ++result.in_use;
      continue;
    }
    // Ours now: nobody else holds it. The data file first, so that a file left by an
    // interruption here is a lock file that the next clean finds again.
    const fs::path d(dir);
    fs::remove(d / base, ec);
    if (kind == LockKind::kPort) fs::remove(d / ("sem." + base + "_mutex"), ec);
    fs::remove(lock, ec);
    ::close(fd);
    ++(kind == LockKind::kPort ? result.ports : result.segments);
  }
  return result;
}

const ShmCleanup& clean_dead_shm_files_once() {
  static std::once_flag once;
  static ShmCleanup result;
  std::call_once(once, [] {
    result = clean_dead_shm_files();
    if (result.segments + result.ports > 0)
      spdlog::debug(
          "dds: removed the shared-memory files of {} segment(s) and {} port(s) left in "
          "/dev/shm by processes that are gone",
          result.segments, result.ports);
  });
  return result;
}

}  // namespace affordflow::dds
