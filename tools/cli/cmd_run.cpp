// `affordflow run GRAPH [--set k=v]... [--out DIR] [--threads N]`. A graph whose nodes name
// several processes (`process:`) runs as one child per extra process (this executable with the
// hidden --process NAME), supervised by this one, which runs the nodes of process "main".
#include <spdlog/spdlog.h>
#include <sys/ioctl.h>
#include <unistd.h>
#include <cstdlib>

#include <atomic>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#ifdef AFFORDFLOW_WITH_DDS
#include "affordflow/dds/placement.h"
#endif
#include "affordflow/engine/graph.h"
#include "affordflow/engine/scheduler.h"
#include "affordflow/engine/stop_signal.h"
#include "cli/commands.h"
#include "cli/supervisor.h"

namespace affordflow::cli {

namespace fs = std::filesystem;

namespace {

bool write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  return static_cast<bool>(out);
}

}  // namespace

void add_run_command(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("run", "validate and run a graph");
  auto file = std::make_shared<std::string>();
  auto sets = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto threads = std::make_shared<int>(0);
  auto quiet = std::make_shared<bool>(false);
  cmd->add_option("graph", *file, "graph file (YAML)")->required();
  cmd->add_option("--set", *sets, "override: param=value (graph) or node.param=value (node)");
  cmd->add_option("--out", *out, "run directory (default: runs/<graph>-<date>-<time>)");
  cmd->add_option("--threads", *threads, "worker threads (default: the number of cores)")
      ->check(CLI::Range(0, 256));
  cmd->add_flag("--quiet", *quiet, "no progress output and no summary table");
  auto allowed = std::make_shared<std::vector<std::string>>();
  cmd->add_option("--allow-write", *allowed,
                  "a directory outside the run directory that nodes may write to (repeatable); "
                  "without it, a written path that leaves the run directory is an error");
  auto dds_profile = std::make_shared<std::string>();
  auto dds_domain = std::make_shared<int>(-1);
  cmd->add_option("--dds-profile", *dds_profile,
                  "participant profile of the graph's DDS nodes that set none: local (default: "
                  "shared memory + UDP on 127.0.0.1 only), network (discovery on every "
                  "interface, for several machines), secure (network with DDS Security: "
                  "AFFORDFLOW_DDS_SECURITY_DIR, AFFORDFLOW_DDS_IDENTITY) or a Fast DDS XML "
                  "profiles file");
  cmd->add_option("--dds-domain", *dds_domain,
                  "DDS domain id of the graph's DDS nodes that set none (default 0)")
      ->check(CLI::Range(0, 232));
  auto process = std::make_shared<std::string>();
  auto run_id = std::make_shared<std::string>();
  // Hidden: how the supervisor starts the other processes of a graph.
  cmd->add_option("--process", *process, "run only this process's nodes")->group("");
  cmd->add_option("--run-id", *run_id, "names the run's edge topics")->group("");
  cmd->callback([=]() {
    if (!check_registry_or_report()) {
      *exit_code = 3;
      return;
    }
    // The DDS nodes resolve their participant from these when their own parameters are unset.
    if (!dds_profile->empty()) {
      std::string profile = *dds_profile;
      if (profile != "local" && profile != "network" && profile != "secure") {
        std::error_code fec;
        if (!fs::is_regular_file(profile, fec)) {
          std::cerr << "error: --dds-profile: '" << profile
                    << "' is neither local, network, secure nor an XML profiles file\n";
          *exit_code = 2;
          return;
        }
        profile = fs::absolute(profile).string();
      }
      ::setenv("AFFORDFLOW_DDS_PROFILE", profile.c_str(), 1);
    }
    if (*dds_domain >= 0) ::setenv("AFFORDFLOW_DDS_DOMAIN", std::to_string(*dds_domain).c_str(), 1);
    std::vector<Override> overrides;
    if (!parse_overrides(*sets, overrides)) {
      *exit_code = 2;
      return;
    }
    LoadResult r = load_graph_file(*file, overrides);
    if (!r.ok()) {
      std::cerr << format_diagnostics(r.diagnostics);
      std::cerr << *file << ": " << r.diagnostics.size() << " error(s); nothing was run\n";
      *exit_code = 1;
      return;
    }
    const Graph& graph = *r.graph;
    if (!graph.inputs.empty()) {
      // Nothing would feed them: the nodes behind an interface input would wait forever.
      std::string names;
      for (const auto& in : graph.inputs) names += (names.empty() ? "" : ", ") + in.name;
      std::cerr << *file << ": the graph declares inputs (" << names
                << ") that only an including graph can feed; nothing was run\n"
                << "  hint: include it from another graph (include: [{file: ..., as: NAME}]) "
                   "and wire NAME.INPUT; 'affordflow validate' checks it alone\n";
      *exit_code = 1;
      return;
    }
    const std::vector<std::string> processes = graph.processes();
    const bool child = !process->empty();
    const bool supervising = !child && processes.size() > 1;
    std::string id = *run_id;
    if (id.empty())
      id = std::to_string(::getpid()) + "_" + std::to_string(std::time(nullptr) % 1000000);
    Graph part;
    const std::string own = child ? *process : std::string(kMainProcess);
    if (child || supervising) {
#ifdef AFFORDFLOW_WITH_DDS
      Status s = dds::graph_for_process(graph, own, id, &part);
#else
      // Unreachable in practice: without a transport the loader rejects edges between processes.
      Status s = Status::Error("this build has no DDS area: every node must run in process main");
#endif
      if (!s.ok()) {
        std::cerr << "error: " << *file << ": " << s.message() << "\n";
        *exit_code = 2;
        return;
      }
    } else {
      part = graph;
    }
    std::string run_dir = out->empty() ? default_run_dir(graph.name) : *out;
    if (!writes_stay_inside(part, *file, run_dir, *allowed)) {
      *exit_code = 1;
      return;
    }
    std::error_code ec;
    fs::create_directories(run_dir, ec);
    if (ec) {
      std::cerr << "error: cannot create run directory '" << run_dir << "': " << ec.message()
                << "\n";
      *exit_code = 1;
      return;
    }
    if (!child && !write_file(fs::path(run_dir) / "graph.resolved.yaml", graph_to_yaml(graph))) {
      std::cerr << "error: cannot write to run directory '" << run_dir << "'\n";
      *exit_code = 1;
      return;
    }

    Supervisor supervisor;
    if (supervising) {
      std::vector<ChildProcess> children;
      for (size_t i = 1; i < processes.size(); ++i) {
        ChildProcess c;
        c.name = processes[i];
        c.args = {"run", *file, "--process", c.name, "--run-id", id, "--out", run_dir};
        for (const auto& set : *sets) c.args.insert(c.args.end(), {"--set", set});
        if (*threads > 0) c.args.insert(c.args.end(), {"--threads", std::to_string(*threads)});
        if (*quiet) c.args.push_back("--quiet");
        for (const auto& dir : *allowed) c.args.insert(c.args.end(), {"--allow-write", dir});
        if (const char* p = std::getenv("AFFORDFLOW_DDS_PROFILE"))
          c.args.insert(c.args.end(), {"--dds-profile", p});
        if (const char* d = std::getenv("AFFORDFLOW_DDS_DOMAIN"))
          c.args.insert(c.args.end(), {"--dds-domain", d});
        children.push_back(std::move(c));
      }
      std::string error;
      if (!supervisor.start(std::move(children), &error)) {
        std::cerr << "error: " << error << "\n";
        *exit_code = 1;
        return;
      }
      if (!*quiet) {
        std::cerr << "processes:";
        for (const auto& c : supervisor.children())
          std::cerr << " " << c.name << " (pid " << c.pid << ")";
        std::cerr << ", and " << kMainProcess << " (this one, pid " << ::getpid() << ")\n";
      }
    }
    std::atomic<int>* stop_requests = install_stop_signals();
    RunOptions options;
    options.threads = *threads;
    options.run_dir = run_dir;
    options.allowed_write_dirs = *allowed;
    options.stop_requests = stop_requests;
    const bool tty = isatty(STDERR_FILENO) != 0;
    options.progress_period_s = tty ? 0.25 : 5.0;
    bool progress_shown = false;
    if (!*quiet) {
      options.progress = [&](const RunSummary& s) {
        if (s.wall_s < 1.0) return;  // short runs print only the summary
        uint64_t fired = 0, drops = 0;
        for (const auto& n : s.nodes) {
          fired += n.fired;
          drops += n.drops();
        }
        char line[512];
        int used = std::snprintf(line, sizeof line, "%8.1f s | %llu firings | %llu drops", s.wall_s,
                                 static_cast<unsigned long long>(fired),
                                 static_cast<unsigned long long>(drops));
        // Nodes that report where their long work is (report_progress): name, stage, percent.
        for (const auto& n : s.nodes) {
          if (n.stage.empty() || used < 0 || used >= static_cast<int>(sizeof line)) continue;
          used += std::snprintf(line + used, sizeof line - static_cast<size_t>(used),
                                " | %s: %s %.0f %%", n.name.c_str(), n.stage.c_str(),
                                100.0 * n.fraction);
        }
        if (tty) {
          static const char spin[] = "|/-\\";
          // \033[K clears what a longer line before left; the line is cut to the terminal's width
          // so that redrawing it never scrolls.
          winsize ws{};
          const size_t width = ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 4
                                   ? static_cast<size_t>(ws.ws_col) - 3
                                   : 200;
          std::string text(line);
          if (text.size() > width) text.resize(width);
          std::cerr << "\r" << spin[static_cast<int>(s.wall_s * 4) % 4] << " " << text << "\033[K"
                    << std::flush;
          progress_shown = true;
        } else {
          std::cerr << "progress: " << line << "\n";
        }
      };
    }
    std::thread supervision;
    if (supervising)
      supervision =
          std::thread([&] { supervisor.run(stop_requests, std::chrono::milliseconds(10000)); });
    RunSummary summary = run_graph(part, options);
    if (progress_shown) std::cerr << "\n";
    if (supervising) {
      if (!summary.ok) supervisor.stop_others();
      supervision.join();
    }
    const std::string summary_name = child ? "summary." + own + ".json" : "summary.json";
    std::string summary_text = summary.to_json();
    if (supervising) {
      nlohmann::json j = nlohmann::json::parse(summary_text);
      nlohmann::json procs = nlohmann::json::array();
      procs.push_back({{"name", kMainProcess}, {"ok", summary.ok}, {"pid", ::getpid()}});
      for (const auto& c : supervisor.children())
        procs.push_back({{"name", c.name},
                         {"ok", !c.failed()},
                         {"pid", c.pid},
                         {"exit_code", c.exit_code},
                         {"signal", c.signal},
                         {"summary", "summary." + c.name + ".json"}});
      j["processes"] = procs;
      summary_text = j.dump(2);
    }
    write_file(fs::path(run_dir) / summary_name, summary_text + "\n");
    if (!*quiet) {
      std::cout << summary.to_table();
      if (supervising) {
        std::cout << "processes: " << kMainProcess << " " << (summary.ok ? "ok" : "failed");
        for (const auto& c : supervisor.children())
          std::cout << ", " << c.name << " " << (c.failed() ? c.status_text() : "ok");
        std::cout << "\n";
      }
      std::cout << "run directory: " << run_dir << "\n";
    }
    bool children_ok = true;
    for (const auto& c : supervisor.children()) children_ok = children_ok && !c.failed();
    if (!summary.ok || !children_ok) {
      // The cause first: the first process that failed on its own.
      if (supervisor.any_failed()) {
        std::cerr << "error: process '" << supervisor.first_failure() << "' failed";
        for (const auto& c : supervisor.children())
          if (c.name == supervisor.first_failure()) std::cerr << " (" << c.status_text() << ")";
        std::cerr << "\n";
      } else if (!summary.ok) {
        std::cerr << "error: " << (supervising ? "process '" + own + "': " : "") << summary.error
                  << "\n";
      }
      if (supervising && !summary.ok && supervisor.any_failed())
        std::cerr << "error: process '" << own << "': " << summary.error << "\n";
      for (const auto& c : supervisor.children())
        if (c.failed() && c.name != supervisor.first_failure())
          std::cerr << "error: process '" << c.name << "' " << c.status_text() << "\n";
      *exit_code = 1;
      return;
    }
    *exit_code = 0;
  });
}

}  // namespace affordflow::cli
