// Where nodes may write: inside the run directory, or in directories the run allows.
#include <ctime>
#include <filesystem>

#include "affordflow/engine/graph.h"
#include "affordflow/engine/registry.h"

namespace affordflow {

namespace {
// `inner` is `outer` or below it; both absolute and normalised ("dir/" ends in an empty element).
bool is_within(const std::filesystem::path& inner, const std::filesystem::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) break;
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}
}  // namespace

std::string write_path_problem(const std::string& path, const std::string& run_dir,
                               const std::vector<std::string>& allowed, bool follow_symlinks) {
  namespace fs = std::filesystem;
  if (path.empty()) return "";
  const fs::path p(path);
  const fs::path base = run_dir.empty() ? fs::path(".") : fs::path(run_dir);
  auto inside = [&](bool canonical) {
    std::error_code ec;
    auto resolve = [&](const fs::path& q) {
      fs::path a = fs::absolute(q, ec).lexically_normal();
      if (canonical) {
        fs::path c = fs::weakly_canonical(a, ec);
        if (!ec) a = c;
      }
      return a;
    };
    const fs::path target = resolve(p.is_absolute() ? p : base / p);
    if (is_within(target, resolve(base))) return std::string();
    for (const auto& dir : allowed)
      if (is_within(target, resolve(dir))) return std::string();
    return target.string();
  };
  if (!inside(false).empty()) return "'" + path + "' leads outside the run directory";
  if (follow_symlinks) {
    if (std::string to = inside(true); !to.empty())
      return "'" + path + "' leads outside the run directory through a symlink (to '" + to + "')";
  }
  return "";
}

std::vector<Diagnostic> check_write_paths(const Graph& graph, const std::string& run_dir,
                                          const std::vector<std::string>& allowed) {
  std::vector<Diagnostic> out;
  const auto& registry = NodeRegistry::instance();
  for (const auto& node : graph.nodes) {
    const NodeTypeInfo* info = registry.find(node.type);
    if (!info) continue;
    for (const auto& p : info->params) {
      if (!p.constraint.written_path || p.kind != ParamKind::kString) continue;
      auto it = node.params.find(p.name);
      if (it == node.params.end()) continue;
      const std::string why =
          write_path_problem(std::get<std::string>(it->second), run_dir, allowed, false);
      if (!why.empty())
        out.push_back({node.where, "write-outside-run",
                       "node '" + node.name + "': parameter '" + p.name + "': " + why,
                       "written paths are relative to the run directory; give one inside it, or "
                       "allow a directory with --allow-write DIR"});
    }
  }
  return out;
}

std::string default_run_dir(const std::string& graph_name) {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
  const std::string base = "runs/" + graph_name + "-" + stamp;
  std::string dir = base;
  for (int i = 2; std::filesystem::exists(dir); ++i) dir = base + "-" + std::to_string(i);
  return dir;
}

}  // namespace affordflow
