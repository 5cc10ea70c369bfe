// Fast DDS's shared-memory files of killed processes are removed: by the rule (a lock file
// nobody holds) on a directory of made-up files, then for real, a CLI process SIGKILLed while
// its participant is open.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "affordflow/dds/participant.h"
#include "affordflow/dds/shm_cleanup.h"

extern char** environ;

namespace affordflow::dds {
namespace {

namespace fs = std::filesystem;

void touch(const fs::path& p, int age_s) {
  std::ofstream(p) << "x";
  fs::last_write_time(p, fs::file_time_type::clock::now() - std::chrono::seconds(age_s));
}

TEST(ShmCleanup, RemovesTheFilesOfLockFilesNobodyHolds) {
  const fs::path d = fs::path(::testing::TempDir()) / "shm_cleanup_rule";
  fs::remove_all(d);
  fs::create_directories(d);
  // A dead segment and a dead port (with its semaphore): removed.
  touch(d / "fastrtps_0123456789abcdef", 60);
  touch(d / "fastrtps_0123456789abcdef_el", 60);
  touch(d / "fastrtps_port7411", 60);
  touch(d / "fastrtps_port7411_el", 60);
  touch(d / "sem.fastrtps_port7411_mutex", 60);
  // A segment and a port whose lock files are held (exclusive, shared): kept.
  touch(d / "fastrtps_aaaaaaaaaaaaaaaa", 60);
  touch(d / "fastrtps_aaaaaaaaaaaaaaaa_el", 60);
  touch(d / "fastrtps_port7412", 60);
  touch(d / "fastrtps_port7412_sl", 60);
  const int held_ex = ::open((d / "fastrtps_aaaaaaaaaaaaaaaa_el").c_str(), O_RDONLY);
  const int held_sh = ::open((d / "fastrtps_port7412_sl").c_str(), O_RDONLY);
  ASSERT_EQ(::flock(held_ex, LOCK_EX | LOCK_NB), 0);
  ASSERT_EQ(::flock(held_sh, LOCK_SH | LOCK_NB), 0);
  // A port without lock files: kept (nothing shows whether a process still writes to it).
  touch(d / "fastrtps_port7413", 60);
  // A lock file too young to judge (its owner may be about to lock it): kept.
  touch(d / "fastrtps_bbbbbbbbbbbbbbbb", 0);
  touch(d / "fastrtps_bbbbbbbbbbbbbbbb_el", 0);
  // Names that are not Fast DDS lock files, and a symlink with a lock file's name: kept.
  for (const char* other : {"fastrtps_notalock", "other_el", "fastrtps_ABCDEFGHIJKLMNOP_el",
                            "fastrtps_port123456_el", "fastrtps_short_el"})
    touch(d / other, 60);
  fs::create_symlink(d / "other_el", d / "fastrtps_cccccccccccccccc_el");

  const ShmCleanup r = clean_dead_shm_files(d.string(), 5.0);
  EXPECT_EQ(r.segments, 1);
  EXPECT_EQ(r.ports, 1);
  EXPECT_EQ(r.in_use, 3);
  std::set<std::string> left;
  for (const auto& e : fs::directory_iterator(d)) left.insert(e.path().filename().string());
  const std::set<std::string> expected = {"fastrtps_aaaaaaaaaaaaaaaa",
                                          "fastrtps_aaaaaaaaaaaaaaaa_el",
                                          "fastrtps_port7412",
                                          "fastrtps_port7412_sl",
                                          "fastrtps_bbbbbbbbbbbbbbbb",
                                          "fastrtps_bbbbbbbbbbbbbbbb_el",
                                          "fastrtps_notalock",
                                          "other_el",
                                          "fastrtps_ABCDEFGHIJKLMNOP_el",
                                          "fastrtps_port123456_el",
                                          "fastrtps_short_el",
                                          "fastrtps_cccccccccccccccc_el",
                                          "fastrtps_port7413"};
  EXPECT_EQ(left, expected);
  ::close(held_ex);
  ::close(held_sh);
  EXPECT_TRUE(fs::exists(d / "fastrtps_aaaaaaaaaaaaaaaa")) << "closing is not cleaning";
  EXPECT_EQ(clean_dead_shm_files((d / "missing").string()).segments, 0) << "no directory: nothing";
}

// The Fast DDS lock files in /dev/shm that process `pid` holds (/proc/locks names the holder's
// pid and the file's inode): the files of that process only, whatever other tests run beside.
std::set<std::string> locks_held_by(pid_t pid) {
  std::set<unsigned long> inodes;
  std::ifstream locks("/proc/locks");
  for (std::string line; std::getline(locks, line);) {
    std::istringstream in(line);
    std::string id, kind, mode, access, holder, device;
    if (!(in >> id >> kind >> mode >> access >> holder >> device) || kind != "FLOCK") continue;
    if (holder != std::to_string(pid)) continue;
    inodes.insert(std::stoul(device.substr(device.rfind(':') + 1)));
  }
  std::set<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec)) {
    const std::string n = e.path().filename().string();
    struct stat st {};
    if (n.rfind("fastrtps_", 0) == 0 && ::stat(e.path().c_str(), &st) == 0 &&
        inodes.count(static_cast<unsigned long>(st.st_ino)))
      out.insert(n);
  }
  return out;
}

TEST(ShmCleanup, AKilledProcessesFilesGoWhenTheNextParticipantStarts) {
  if (!fs::exists(AFFORDFLOW_CLI)) GTEST_SKIP() << "the affordflow CLI is not built";
  if (!fs::is_directory("/dev/shm") || !fs::exists("/proc/locks"))
    GTEST_SKIP() << "needs /dev/shm and /proc/locks";
  // A process with an open participant (it waits for messages that never come).
  const std::string cli = AFFORDFLOW_CLI;
  std::vector<std::string> args = {cli,        "topics", "echo",      "/affordflow_test/shm_kill",
                                   "--domain", "187",    "--timeout", "60"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  ASSERT_EQ(::posix_spawn(&pid, cli.c_str(), nullptr, nullptr, argv.data(), environ), 0);
  std::set<std::string> theirs;
  for (int i = 0; i < 100 && theirs.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    theirs = locks_held_by(pid);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // its ports open after it
  theirs = locks_held_by(pid);
  ::kill(pid, SIGKILL);
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_FALSE(theirs.empty()) << "the process opened no shared-memory files";
  std::set<std::string> dead;
  for (const auto& n : theirs)
    if (fs::exists("/dev/shm/" + n)) dead.insert(n);
  ASSERT_FALSE(dead.empty()) << "SIGKILL left nothing behind: nothing to clean";
  // Old enough for the cleaner's age rule (2 s after their creation).
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  Status s;
  auto p = Participant::create(ParticipantOptions{188, "local"}, &s);
  ASSERT_TRUE(p) << s.message();
  for (const auto& n : dead) {
    EXPECT_FALSE(fs::exists("/dev/shm/" + n)) << n;
    EXPECT_FALSE(fs::exists("/dev/shm/" + n.substr(0, n.size() - 3))) << n;
  }
}

}  // namespace
}  // namespace affordflow::dds
