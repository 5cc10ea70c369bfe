// Tool files in the frame they were written in: the canonical hand frame, the thesis
// simulator's mesh frame, or any frame (canonized from the shape). The simulator's own loader
// (load_tool_file) takes files as canonical; this puts the others there first.
#pragma once

#include <string>
#include <vector>

#include "affordflow/sim/tool_model.h"

namespace affordflow::sim {

enum class ToolFileFrame {
  Canonical,  ///< the file is in the canonical hand frame already
  Thesis,     ///< the thesis simulator's .x meshes: handle along the file's -Z, effector +Y
  Shape,      ///< any frame: the tool frame is found from the shape (canonize_model)
  Auto,       ///< canonical when it looks canonical (handle along -Y from the origin), else shape
};

/// "canonical", "thesis", "shape" or "auto"; throws std::invalid_argument naming the choices.
ToolFileFrame parse_tool_file_frame(const std::string& name);

/// The rigid transform from the thesis simulator's mesh files (as assimp reads them) to the
/// canonical hand frame: x = file y, y = file z, z = file x (methods.md 6; its clouds of the same
/// tools are in the canonical frame and match the meshes after this to within a millimetre).
Eigen::Isometry3d thesis_mesh_to_canonical();

/// Moves a tool's geometry (mesh, boxes, cloud with normals) by `t` and recomputes its tooltip
/// with the tooltip rule.
void transform_tool(ToolModel& tool, const Eigen::Isometry3d& t);

/// load_tool_file, then the tool in the canonical hand frame. Throws std::runtime_error naming
/// the file when it cannot be read or canonized.
ToolModel load_tool_in_frame(const std::string& path, ToolFileFrame frame);
/// A file, or every regular file of a directory (sorted by name), as load_tool_in_frame.
std::vector<ToolModel> load_tools_in_frame(const std::string& path, ToolFileFrame frame);

/// The thesis's family of one of its tool names (hoe3 -> hoe, hok3 -> hook, rak3 -> rake,
/// sho3 -> shovel, sti3 -> stick, flaT -> flat_top, star -> star, Lstk -> l_stick); "" for any
/// other name.
std::string thesis_family(const std::string& name);

/// The thesis's tools from `dir`/meshes, held as the thesis's simulator held them
/// (thesis_mesh_to_canonical), with the thesis's names and families: the 50 of its final
/// experiments (hoe0-9, hok0-9, rak0-9, sho0-9, sti0-9, in that order) and, with `extras`, the
/// three shapes of its earlier study (flaT, star, Lstk). Throws std::runtime_error naming the
/// directory or file when the set is incomplete.
std::vector<ToolModel> thesis_tool_set(const std::string& dir, bool extras = false);

}  // namespace affordflow::sim
