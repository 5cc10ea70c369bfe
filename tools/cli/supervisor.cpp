#include "cli/supervisor.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>

#ifdef AFFORDFLOW_WITH_DDS
#include "affordflow/dds/shm_cleanup.h"
#endif

namespace affordflow::cli {

std::string ChildProcess::status_text() const {
  if (!exited) return "still running";
  if (signal != 0)
    return std::string("killed by signal ") + std::to_string(signal) + " (" + strsignal(signal) +
           ")";
  return "exit code " + std::to_string(exit_code);
}

namespace {

std::string self_exe() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "";
  buf[n] = '\0';
  return buf;
}

void write_all(int fd, const std::string& s) {
  size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = ::write(fd, s.data() + off, s.size() - off);
    if (n <= 0) return;
    off += static_cast<size_t>(n);
  }
}

}  // namespace

bool Supervisor::start(std::vector<ChildProcess> children, std::string* error) {
  children_ = std::move(children);
  const std::string exe = self_exe();
  if (exe.empty()) {
    *error = "cannot find this executable (/proc/self/exe) to start the other processes";
    return false;
  }
  const pid_t parent = ::getpid();
  std::fflush(nullptr);
  for (auto& c : children_) {
    int out[2], err[2];
    if (::pipe2(out, O_CLOEXEC) != 0 || ::pipe2(err, O_CLOEXEC) != 0) {
      *error = std::string("pipe: ") + std::strerror(errno);
      terminate_all("start failed");
      return false;
    }
    std::vector<std::string> args{exe};
    args.insert(args.end(), c.args.begin(), c.args.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0) {
      *error = std::string("fork: ") + std::strerror(errno);
      ::close(out[0]), ::close(out[1]), ::close(err[0]), ::close(err[1]);
      terminate_all("start failed");
      return false;
    }
    if (pid == 0) {
      // Own process group: a terminal's Ctrl-C reaches the supervisor only, which forwards it
      // once. Ends with the supervisor if that dies.
      ::setpgid(0, 0);
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(125);
      // Its output goes to the supervisor through pipes: once the supervisor is gone, a write
      // must fail (EPIPE) rather than kill the child before it has closed its participant and
      // removed its shared-memory files.
      ::signal(SIGPIPE, SIG_IGN);
      ::dup2(out[1], STDOUT_FILENO);
      ::dup2(err[1], STDERR_FILENO);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(out[1]);
    ::close(err[1]);
    c.pid = pid;
    c.out_fd = out[0];
    c.err_fd = err[0];
  }
  return true;
}

void Supervisor::drain(ChildProcess& c, bool final) {
  for (int k = 0; k < 2; ++k) {
    int& fd = k == 0 ? c.out_fd : c.err_fd;
    std::string& buf = k == 0 ? c.out_buf : c.err_buf;
    const int target = k == 0 ? STDOUT_FILENO : STDERR_FILENO;
    if (fd >= 0) {
      char tmp[65536];
      for (;;) {
        pollfd p{fd, POLLIN, 0};
        if (::poll(&p, 1, 0) <= 0) break;
        const ssize_t n = ::read(fd, tmp, sizeof tmp);
        if (n <= 0) {
          ::close(fd);
          fd = -1;
          break;
        }
        buf.append(tmp, static_cast<size_t>(n));
      }
    }
    std::string lines;
    size_t start = 0;
    for (size_t nl; (nl = buf.find('\n', start)) != std::string::npos; start = nl + 1)
      lines += "[" + c.name + "] " + buf.substr(start, nl - start + 1);
    buf.erase(0, start);
    if ((final || fd < 0) && !buf.empty()) {
      lines += "[" + c.name + "] " + buf + "\n";
      buf.clear();
    }
    if (!lines.empty()) {
      if (target == STDOUT_FILENO) std::cout.flush();
      if (target == STDERR_FILENO) std::cerr.flush();
      write_all(target, lines);
    }
  }
}

void Supervisor::terminate_all(const char* why) {
  bool any = false;
  for (auto& c : children_) {
    if (c.pid > 0 && !c.exited) {
      ::kill(c.pid, SIGTERM);
      c.terminated = true;
      any = true;
    }
  }
  if (any && !terminating_) std::cerr << "stopping the other processes: " << why << "\n";
  terminating_ = true;
}

bool Supervisor::any_failed() const {
  return !first_failure_.empty();
}

void Supervisor::run(std::atomic<int>* stop_requests, std::chrono::milliseconds grace) {
  int forwarded = 0;
  for (;;) {
    std::vector<pollfd> fds;
    for (auto& c : children_) {
      if (c.out_fd >= 0) fds.push_back({c.out_fd, POLLIN, 0});
      if (c.err_fd >= 0) fds.push_back({c.err_fd, POLLIN, 0});
    }
    if (!fds.empty())
      ::poll(fds.data(), fds.size(), 20);
    else
      ::usleep(20000);
    bool all_done = true;
    for (auto& c : children_) {
      drain(c, false);
      if (!c.exited && c.pid > 0) {
        int st = 0;
        if (::waitpid(c.pid, &st, WNOHANG) == c.pid) {
          c.exited = true;
          if (WIFEXITED(st)) c.exit_code = WEXITSTATUS(st);
          if (WIFSIGNALED(st)) c.signal = WTERMSIG(st);
          drain(c, true);
          if (c.failed() && first_failure_.empty() && !c.terminated) {
            first_failure_ = c.name;
            std::cerr << "error: process '" << c.name << "' failed (" << c.status_text() << ")\n";
            // Our own part stops cleanly; the others get one SIGTERM below (not a second one
            // for this request, which would abort them).
            if (stop_requests && stop_requests->load() == 0) stop_requests->store(1);
            if (stop_requests) forwarded = std::max(forwarded, stop_requests->load());
          }
        }
      }
      all_done = all_done && c.exited && c.out_fd < 0 && c.err_fd < 0;
    }
    if (all_done) break;
    const int requests = stop_requests ? stop_requests->load() : 0;
    const bool want_stop = !first_failure_.empty() || stop_others_.load();
    if (want_stop && !terminating_) {
      terminate_all(first_failure_.empty() ? "this process failed"
                                           : ("process '" + first_failure_ + "' failed").c_str());
      kill_at_ = std::chrono::steady_clock::now() + grace;
    }
    if (requests > forwarded) {
      // Each stop request once more to every child: a second one aborts them as it aborts us.
      for (auto& c : children_)
        if (c.pid > 0 && !c.exited) {
          ::kill(c.pid, SIGTERM);
          c.terminated = true;
        }
      if (!terminating_) kill_at_ = std::chrono::steady_clock::now() + grace;
      terminating_ = true;
      forwarded = requests;
    }
    if (terminating_ && std::chrono::steady_clock::now() >= kill_at_) {
      for (auto& c : children_) {
        if (c.pid > 0 && !c.exited) {
          std::cerr << "process '" << c.name << "' did not stop within " << grace.count()
                    << " ms: killing it\n";
          ::kill(c.pid, SIGKILL);
        }
      }
      kill_at_ = std::chrono::steady_clock::time_point::max();
    }
  }
#ifdef AFFORDFLOW_WITH_DDS
  // A child killed by a signal could not remove its shared-memory files.
  bool signalled = false;
  for (const auto& c : children_) signalled = signalled || c.signal != 0;
  if (signalled) dds::clean_dead_shm_files();
#endif
}

}  // namespace affordflow::cli
