#include "provenance.h"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <iterator>
#include <sstream>

namespace affordflow::mcap_nodes {

std::string process_command_line() {
  std::ifstream f("/proc/self/cmdline", std::ios::binary);
  const std::string raw((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::string out, arg;
  auto flush = [&] {
    const bool quote = arg.empty() || arg.find_first_of(" \t\"'$\\") != std::string::npos;
    if (!out.empty()) out += ' ';
    if (quote) {
      out += '\'';
      for (char c : arg) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
      out += '\'';
    } else {
      out += arg;
    }
    arg.clear();
  };
  for (char c : raw) {
    if (c == '\0')
      flush();
    else
      arg += c;
  }
  if (!arg.empty()) flush();
  return out;
}

const char* software_version() {
  return AFFORDFLOW_VERSION;
}

namespace {

std::string scalar_text(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

}  // namespace

mcap::Result write_provenance(mcap::Writer& writer, const std::string& graph_yaml,
                              const mcap::KeyValues& extra) {
  mcap::KeyValues md = extra;
  md["command_line"] = process_command_line();
  md["software"] = std::string("affordflow ") + software_version();
  if (!graph_yaml.empty()) {
    mcap::Attachment a;
    a.name = "graph.resolved.yaml";
    a.media_type = "application/yaml";
    a.data = graph_yaml;
    mcap::Result r = writer.attach(a);
    if (!r.ok()) return r;
    // Graph parameters and seeds, read back from the resolved graph.
    try {
      const YAML::Node g = YAML::Load(graph_yaml);
      if (g["name"]) md["graph"] = g["name"].Scalar();
      std::string params, seeds;
      if (g["params"] && g["params"].IsMap()) {
        for (const auto& kv : g["params"]) {
          const YAML::Node v =
              kv.second.IsMap() && kv.second["default"] ? kv.second["default"] : kv.second;
          params += (params.empty() ? "" : "; ") + kv.first.Scalar() + "=" + scalar_text(v);
        }
      }
      if (g["nodes"] && g["nodes"].IsMap()) {
        for (const auto& node : g["nodes"]) {
          const YAML::Node p = node.second["params"];
          if (!p || !p.IsMap()) continue;
          for (const auto& kv : p) {
            const std::string key = kv.first.Scalar();
            if (key == "seed" || key.ends_with("_seed"))
              seeds += (seeds.empty() ? "" : "; ") + node.first.Scalar() + "." + key + "=" +
                       scalar_text(kv.second);
          }
        }
      }
      md["parameters"] = params;
      md["seeds"] = seeds;
    } catch (const YAML::Exception& e) {
      md["parameters"] = std::string("(graph YAML unreadable: ") + e.what() + ")";
    }
  }
  return writer.add_metadata({"affordflow", md});
}

}  // namespace affordflow::mcap_nodes
