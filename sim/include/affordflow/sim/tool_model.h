// Tool models of the simulator, in the canonical hand frame H (metres): handle base at the origin,
// handle along -Y, effector towards +X, Z = X x Y (the thesis's convention, methods.md 0 and 6).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "affordflow/types/point_cloud.h"

namespace affordflow::sim {

/// An oriented box: centre, half extents along its own axes, rotation (box axes in H).
struct Box {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half = Eigen::Vector3d::Constant(0.005);
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();

  std::array<Eigen::Vector3d, 8> corners() const;
  bool contains(const Eigen::Vector3d& p, double margin = 0.0) const;
  double area() const {
    return 8.0 * (half.x() * half.y() + half.y() * half.z() + half.x() * half.z());
  }
};

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;  ///< indices into vertices, counter-clockwise outside

  void append_box(const Box& b);
  /// An upright cylinder standing on `base` (the centre of its bottom disc), as a prism of
  /// `segments` sides wound counter-clockwise outside.
  void append_cylinder(const Eigen::Vector3d& base, double radius, double height,
                       int segments = 32);
  void append(const TriangleMesh& other);
  double area() const;
};

/// A tool: collision/render geometry, a surface cloud with normals, and its tooltip.
struct ToolModel {
  std::string name;    ///< e.g. "rake3"
  std::string family;  ///< rake, hoe, hook, shovel, stick, flat_top, star; "file" when loaded
  std::map<std::string, double> shape;  ///< the generator's parameters (metres, degrees)
  std::vector<Box> boxes;  ///< collision geometry (procedural tools, clouds loaded from files)
  TriangleMesh mesh;       ///< render geometry (boxes as triangles, or a loaded mesh)
  bool collide_with_mesh = false;  ///< loaded meshes collide as a triangle mesh
  PointCloud cloud;                ///< canonical surface cloud, frame "tool", with normals
  Eigen::Vector3d tooltip = Eigen::Vector3d::Zero();  ///< canonical frame, metres
  std::string source;  ///< "procedural" or the file it was loaded from
};

/// The families of the thesis's final experiment, in library order.
const std::vector<std::string>& experiment_families();
/// Every family the generator knows (experiment families + flat_top, star).
const std::vector<std::string>& all_families();

/// Variant `index` (0-based, any value) of a family; deterministic. Throws std::invalid_argument
/// for an unknown family.
ToolModel make_tool(const std::string& family, int index);
/// Replaces the surface cloud of a procedural tool by `points` points (with normals) drawn
/// uniformly over its boxes' visible surface with `seed`, e.g. a denser model for a benchmark.
/// Throws std::invalid_argument for a tool without boxes or points < 1.
void resample_cloud(ToolModel& tool, int points, uint64_t seed);
/// The default library: 10 variants of each experiment family (50 tools), names family0..9.
std::vector<ToolModel> default_library();
/// A tool of the default library (or any family+index name such as "star2"); throws
/// std::invalid_argument naming the known tools when `name` is not one.
ToolModel tool_by_name(const std::string& name);

/// Tools this process has built or loaded for a sweep (sim_tool_poses remembers each), by name:
/// later stages, such as the simulator's action executor in action selection, act with a tool
/// a dataset names. Thread-safe; a later tool of the same name replaces the earlier one.
void remember_tool(std::shared_ptr<const ToolModel> tool);
/// The remembered tool of that name, else the built-in one (tool_by_name, cached); throws like
/// tool_by_name for an unknown name.
std::shared_ptr<const ToolModel> find_tool(const std::string& name);

/// Loads a tool from a mesh (.x .obj .ply .stl .off .dae: assimp) or a cloud (.pcd; a .ply
/// without faces is read as a cloud) in the canonical hand frame. Throws std::runtime_error with
/// the file name and the problem (missing, empty, corrupt, no geometry).
ToolModel load_tool_file(const std::string& path);

/// The tooltip rule of the thesis's code on a canonical cloud (symmetry plane z = 0): among the
/// effector-half points (lower y), the one maximising 0.8 * (distance in front of the centroid
/// along +X) + 0.2 * (distance from the hand origin), projected onto the symmetry plane.
Eigen::Vector3d tooltip_by_rule(const PointCloud& canonical);

/// Loads a tool file, or every regular file of a directory (sorted by name), as load_tool_file
/// does. Throws std::runtime_error naming the file, or an empty directory.
std::vector<ToolModel> load_tool_files(const std::string& path);

/// 16 hex digits identifying a tool's geometry (its cloud, boxes and tooltip, bit for bit): two
/// processes that know a tool by the same name can check that they mean the same tool.
std::string tool_fingerprint(const ToolModel& tool);

/// Writes the tool's mesh as .obj/.ply/.stl (by extension) through assimp, or its cloud as .pcd.
void export_tool(const ToolModel& tool, const std::string& path);

}  // namespace affordflow::sim
