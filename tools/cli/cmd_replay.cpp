// `affordflow replay FILE.mcap GRAPH [--rate R | --fast] [--map channel=node.port]...`: plays a
// recording through a graph. Without --map the graph's own mcap_source nodes play FILE; with
// --map the graph is included as `g` and a source node `replay` feeds the named inputs
// (`--map /camera/view=depth2cloud.view`).
#include <atomic>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "affordflow/engine/graph.h"
#include "affordflow/engine/scheduler.h"
#include "affordflow/engine/stop_signal.h"
#include "affordflow/mcap/reader.h"
#include "cli/commands.h"

namespace affordflow::cli {

namespace fs = std::filesystem;

namespace {

std::string quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

std::string number_text(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  std::string s = o.str();
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

/// Most channels of one type an mcap_source plays (its list parameters' bound).
constexpr int kMaxChannelsPerType = 256;

/// Slot list of mcap_source for a schema name ("" when the type cannot be played).
const char* slot_of(const std::string& schema, const char** prefix) {
  static const std::map<std::string, std::pair<const char*, const char*>> kSlots = {
      {"sensor_msgs/msg/PointCloud2", {"clouds", "cloud"}},
      {"sensor_msgs/msg/Image", {"images", "image"}},
      {"affordflow_msgs/msg/Record", {"records", "record"}},
      {"affordflow_msgs/msg/FeatureVector", {"features", "features"}},
      {"affordflow_msgs/msg/CameraView", {"views", "view"}}};
  auto it = kSlots.find(schema);
  if (it == kSlots.end()) return nullptr;
  *prefix = it->second.second;
  return it->second.first;
}

}  // namespace

void add_replay_command(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("replay", "play an MCAP recording through a graph");
  struct Opts {
    std::string file, graph, out;
    double rate = 0;
    bool fast = false, quiet = false;
    int threads = 0;
    std::vector<std::string> maps, sets, allowed;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("file", o->file, "MCAP recording")->required();
  cmd->add_option("graph", o->graph, "graph file (YAML)")->required();
  auto* rate = cmd->add_option("--rate", o->rate, "play at R times the recorded pace")
                   ->check(CLI::Range(1e-6, 1e6));
  cmd->add_flag("--fast", o->fast,
                "lock-step: as fast as the graph takes the packets (the default; outputs are "
                "identical on every replay)")
      ->excludes(rate);
  cmd->add_option("--map", o->maps,
                  "recorded channel = graph input, e.g. /views/view=cloud.view (the graph is "
                  "then included as g: name its nodes g/NODE in --set)");
  cmd->add_option("--set", o->sets, "override: param=value or node.param=value");
  cmd->add_option("--out", o->out, "run directory (default: runs/replay-<graph>-<date>-<time>)");
  cmd->add_option("--threads", o->threads, "worker threads (default: the number of cores)")
      ->check(CLI::Range(0, 256));
  cmd->add_flag("--quiet", o->quiet, "no summary table");
  cmd->add_option("--allow-write", o->allowed,
                  "a directory outside the run directory that nodes may write to (repeatable)");
  cmd->callback([=]() {
    if (!check_registry_or_report()) {
      *exit_code = 3;
      return;
    }
    const double play_rate = o->fast ? 0.0 : o->rate;
    std::error_code ec;
    const std::string file = fs::absolute(o->file, ec).string();
    mcap::Reader reader;
    if (mcap::Result r = reader.open(file); !r.ok()) {
      std::cerr << "error: " << r.message() << "\n";
      *exit_code = 1;
      return;
    }
    std::vector<std::string> sets = o->sets;
    std::string wrapper;
    if (!o->maps.empty()) {
      // A wrapper graph: the user's graph as `g`, fed by one mcap_source.
      std::map<std::string, std::vector<std::string>> lists;
      std::string edges;
      std::map<std::string, int> next;
      for (const std::string& m : o->maps) {
        const auto eq = m.find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 == m.size()) {
          std::cerr << "error: --map " << m << ": expected CHANNEL=NODE.PORT\n";
          *exit_code = 2;
          return;
        }
        const std::string topic = m.substr(0, eq), target = m.substr(eq + 1);
        const mcap::Channel* ch = nullptr;
        std::string names;
        for (const auto& [id, c] : reader.summary().channels) {
          names += (names.empty() ? "" : ", ") + c.topic;
          if (c.topic == topic) ch = &c;
        }
        if (!ch) {
          std::cerr << "error: --map " << m << ": " << file << " has no channel '" << topic
                    << "' (channels: " << names << ")\n";
          *exit_code = 1;
          return;
        }
        const auto sc = reader.summary().schemas.find(ch->schema_id);
        const std::string schema = sc == reader.summary().schemas.end() ? "" : sc->second.name;
        const char* prefix = nullptr;
        const char* list = slot_of(schema, &prefix);
        if (!list) {
          std::cerr << "error: --map " << m << ": channel '" << topic << "' holds '" << schema
                    << "', which replay cannot decode\n";
          *exit_code = 1;
          return;
        }
        const int slot = next[list]++;
        if (slot >= kMaxChannelsPerType) {
          std::cerr << "error: --map: more than " << kMaxChannelsPerType << " channels of "
                    << schema << " (mcap_source plays at most " << kMaxChannelsPerType
                    << " per type)\n";
          *exit_code = 2;
          return;
        }
        lists[list].push_back(topic);
        edges += "  - {from: replay." + std::string(prefix) + std::to_string(slot) + ", to: g/" +
                 target + "}\n";
      }
      wrapper = "name: replay\ninclude:\n  - {file: " + quote(fs::absolute(o->graph, ec).string()) +
                ", as: g}\nnodes:\n  replay:\n    type: mcap_source\n    params:\n      path: " +
                quote(file) + "\n      rate: " + number_text(play_rate) + "\n";
      for (const auto& [list, topics] : lists) {
        wrapper += "      " + list + ": [";
        for (size_t i = 0; i < topics.size(); ++i) wrapper += (i ? ", " : "") + quote(topics[i]);
        wrapper += "]\n";
      }
      wrapper += "edges:\n" + edges;
    } else {
      // The graph's own mcap_source nodes play the file.
      LoadResult probe = load_graph_file(o->graph);
      if (!probe.ok()) {
        std::cerr << format_diagnostics(probe.diagnostics);
        std::cerr << "hint: without an mcap_source node in the graph, wire the recorded "
                     "channels with --map CHANNEL=NODE.PORT\n";
        *exit_code = 1;
        return;
      }
      int sources = 0;
      for (const auto& n : probe.graph->nodes) {
        if (n.type != "mcap_source") continue;
        ++sources;
        sets.push_back(n.name + ".path=" + file);
        sets.push_back(n.name + ".rate=" + number_text(play_rate));
      }
      if (sources == 0) {
        std::cerr << "error: " << o->graph << " has no mcap_source node; wire the recorded "
                  << "channels with --map CHANNEL=NODE.PORT\n";
        *exit_code = 2;
        return;
      }
    }
    std::vector<Override> overrides;
    if (!parse_overrides(sets, overrides)) {
      *exit_code = 2;
      return;
    }
    LoadResult r =
        wrapper.empty()
            ? load_graph_file(o->graph, overrides)
            : load_graph_text(wrapper,
                              (fs::path(o->graph).parent_path() / "replay.generated.yaml").string(),
                              overrides);
    if (!r.ok()) {
      std::cerr << format_diagnostics(r.diagnostics);
      std::cerr << o->graph << ": " << r.diagnostics.size() << " error(s); nothing was run\n";
      *exit_code = 1;
      return;
    }
    const Graph& graph = *r.graph;
    std::string run_dir = o->out;
    if (run_dir.empty()) {
      std::time_t t = std::time(nullptr);
      std::tm tm{};
      localtime_r(&t, &tm);
      char stamp[32];
      std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
      run_dir = "runs/replay-" + graph.name + "-" + stamp;
      for (int i = 2; fs::exists(run_dir); ++i)
        run_dir = "runs/replay-" + graph.name + "-" + stamp + "-" + std::to_string(i);
    }
    if (!writes_stay_inside(graph, o->graph, run_dir, o->allowed)) {
      *exit_code = 1;
      return;
    }
    fs::create_directories(run_dir, ec);
    std::ofstream(fs::path(run_dir) / "graph.resolved.yaml") << graph_to_yaml(graph);
    if (ec || !fs::exists(fs::path(run_dir) / "graph.resolved.yaml")) {
      std::cerr << "error: cannot write to run directory '" << run_dir << "'\n";
      *exit_code = 1;
      return;
    }
    RunOptions options;
    options.threads = o->threads;
    options.run_dir = run_dir;
    options.allowed_write_dirs = o->allowed;
    options.stop_requests = install_stop_signals();
    RunSummary summary = run_graph(graph, options);
    std::ofstream(fs::path(run_dir) / "summary.json") << summary.to_json() << "\n";
    if (!o->quiet) {
      std::cout << summary.to_table();
      std::cout << "run directory: " << run_dir << "\n";
    }
    if (!summary.ok) {
      std::cerr << "error: " << summary.error << "\n";
      *exit_code = 1;
      return;
    }
    *exit_code = 0;
  });
}

}  // namespace affordflow::cli
