#include "tool_loading.h"

#include <filesystem>
#include <stdexcept>

#include "perception/cloud_filters.h"
#include "perception/incorporation.h"
#include "perception/tool_frame.h"

namespace affordflow::sim {

namespace fs = std::filesystem;

ToolFileFrame parse_tool_file_frame(const std::string& name) {
  if (name == "canonical") return ToolFileFrame::Canonical;
  if (name == "thesis") return ToolFileFrame::Thesis;
  if (name == "shape") return ToolFileFrame::Shape;
  if (name == "auto") return ToolFileFrame::Auto;
  throw std::invalid_argument("unknown tool file frame '" + name +
                              "' (choices: canonical, thesis, shape, auto)");
}

Eigen::Isometry3d thesis_mesh_to_canonical() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  return t;
}

void transform_tool(ToolModel& tool, const Eigen::Isometry3d& t) {
  for (auto& v : tool.mesh.vertices) v = t * v;
  for (auto& b : tool.boxes) {
    b.center = t * b.center;
    b.rotation = t.linear() * b.rotation;
  }
  tool.cloud = transform_cloud(tool.cloud, t, "tool");
  tool.tooltip = tooltip_by_rule(tool.cloud);
}

ToolModel load_tool_in_frame(const std::string& path, ToolFileFrame frame) {
  ToolModel tool = load_tool_file(path);
  if (frame == ToolFileFrame::Canonical) return tool;
  if (frame == ToolFileFrame::Thesis) {
    transform_tool(tool, thesis_mesh_to_canonical());
    return tool;
  }
  if (frame == ToolFileFrame::Auto && check_canonical(tool.cloud).empty()) return tool;
  const Canonization c = canonize_model(tool.cloud);
  if (!c.ok) throw std::runtime_error(path + ": cannot find the tool's frame: " + c.error);
  transform_tool(tool, c.to_canonical);
  return tool;
}

std::vector<ToolModel> load_tools_in_frame(const std::string& path, ToolFileFrame frame) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return {load_tool_in_frame(path, frame)};
  std::vector<ToolModel> tools;
  for (ToolModel& t : load_tool_files(path)) {
    if (frame != ToolFileFrame::Canonical) {
      const std::string file = t.source;
      t = load_tool_in_frame(file, frame);
    }
    tools.push_back(std::move(t));
  }
  return tools;
}

std::string thesis_family(const std::string& name) {
  static const std::pair<const char*, const char*> kFamilies[] = {
      {"hoe", "hoe"}, {"hok", "hook"}, {"rak", "rake"}, {"sho", "shovel"}, {"sti", "stick"}};
  for (const auto& [prefix, family] : kFamilies)
    if (name.size() == 4 && name.rfind(prefix, 0) == 0 && name[3] >= '0' && name[3] <= '9')
      return family;
  if (name == "flaT") return "flat_top";
  if (name == "star") return "star";
  if (name == "Lstk") return "l_stick";
  return "";
}

std::vector<ToolModel> thesis_tool_set(const std::string& dir, bool extras) {
  const fs::path meshes = fs::path(dir) / "meshes";
  std::error_code ec;
  if (!fs::is_directory(meshes, ec))
    throw std::runtime_error(
        "the thesis's tool set is not at " + dir + " (no meshes/ folder): it is the folder " +
        "data/thesis-tools of the project's shared data (see docs/simulator.md#tools)");
  std::vector<std::string> names;
  for (const char* prefix : {"hoe", "hok", "rak", "sho", "sti"})
    for (int i = 0; i < 10; ++i) names.push_back(prefix + std::to_string(i));
  if (extras) names.insert(names.end(), {"flaT", "star", "Lstk"});
  std::vector<ToolModel> tools;
  for (const std::string& name : names) {
    const fs::path file = meshes / (name + ".x");
    if (!fs::exists(file, ec))
      throw std::runtime_error(file.string() + ": missing (the thesis's set has 50 tools and " +
                               "3 earlier shapes)");
    ToolModel t = load_tool_in_frame(file.string(), ToolFileFrame::Thesis);
    t.family = thesis_family(name);
    tools.push_back(std::move(t));
  }
  return tools;
}

}  // namespace affordflow::sim
