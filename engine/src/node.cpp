#include "affordflow/engine/node.h"

#include <filesystem>
#include <stdexcept>

namespace affordflow {

const char* queue_policy_name(QueuePolicy p) {
  return p == QueuePolicy::kBlock ? "block" : "drop_oldest";
}

const char* sync_policy_name(SyncPolicy p) {
  switch (p) {
    case SyncPolicy::kSameTimestamp:
      return "same_timestamp";
    case SyncPolicy::kLatest:
      return "latest";
    case SyncPolicy::kMerge:
      return "merge";
  }
  return "?";
}

int NodeDecl::input_index(std::string_view name) const {
  for (size_t i = 0; i < inputs_.size(); ++i)
    if (inputs_[i].name == name) return static_cast<int>(i);
  return -1;
}

int NodeDecl::output_index(std::string_view name) const {
  for (size_t i = 0; i < outputs_.size(); ++i)
    if (outputs_[i].name == name) return static_cast<int>(i);
  return -1;
}

namespace {
std::string anchored(const std::string& dir, const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty() || fs::path(path).is_absolute() || dir.empty()) return path;
  return (fs::path(dir) / path).lexically_normal().string();
}
}  // namespace

std::string NodeEnvironment::read_path(const std::string& path) const {
  return anchored(graph_dir, path);
}

std::string NodeEnvironment::write_path(const std::string& path) const {
  if (std::string why = write_path_problem(path, run_dir, allowed_write_dirs, true); !why.empty())
    throw std::runtime_error(why +
                             " (a run writes outside it only to a directory it allows, "
                             "--allow-write DIR)");
  return anchored(run_dir, path);
}

}  // namespace affordflow
