// Tools from files: meshes through assimp, clouds through the project's PCD/PLY reader.
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <stdexcept>
#include <tuple>

#include "affordflow/sim/tool_model.h"
#include "io/cloud_io.h"

namespace affordflow::sim {

namespace fs = std::filesystem;

namespace {

std::string lower_ext(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

uint64_t name_seed(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (char c : s) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h;
}

void cloud_from_mesh(ToolModel& t, int n) {
  std::vector<double> cumulative;
  double total = 0;
  for (const auto& tri : t.mesh.triangles) {
    const auto& a = t.mesh.vertices[tri[0]];
    total += 0.5 * (t.mesh.vertices[tri[1]] - a).cross(t.mesh.vertices[tri[2]] - a).norm();
    cumulative.push_back(total);
  }
  std::mt19937_64 rng(name_seed(t.name));
  auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  t.cloud = PointCloud{};
  t.cloud.frame = "tool";
  for (int i = 0; i < n; ++i) {
    const double pick = u() * total;
    size_t k = std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin();
    k = std::min(k, cumulative.size() - 1);
    const auto& tri = t.mesh.triangles[k];
    const Eigen::Vector3d a = t.mesh.vertices[tri[0]], b = t.mesh.vertices[tri[1]],
                          c = t.mesh.vertices[tri[2]];
    double r1 = std::sqrt(u()), r2 = u();
    Eigen::Vector3d p = (1 - r1) * a + r1 * (1 - r2) * b + r1 * r2 * c;
    Eigen::Vector3d nrm = (b - a).cross(c - a);
    if (nrm.norm() > 0) nrm.normalize();
    t.cloud.points.push_back(p.cast<float>());
    t.cloud.normals.push_back(nrm.cast<float>());
  }
}

/// Boxes covering a cloud's voxels, merged into runs along Y (the handle axis).
std::vector<Box> voxel_boxes(const PointCloud& cloud, double voxel) {
  std::map<std::tuple<int, int, int>, bool> occupied;
  for (const auto& p : cloud.points)
    occupied[{static_cast<int>(std::floor(p.x() / voxel)),
              static_cast<int>(std::floor(p.z() / voxel)),
              static_cast<int>(std::floor(p.y() / voxel))}] = true;
  // Keys are ordered (x, z, y): runs of consecutive y within one (x, z) column become one box.
  std::vector<Box> boxes;
  auto it = occupied.begin();
  while (it != occupied.end()) {
    auto [x, z, y0] = it->first;
    int y1 = y0;
    auto next = std::next(it);
    while (next != occupied.end() && std::get<0>(next->first) == x &&
           std::get<1>(next->first) == z && std::get<2>(next->first) == y1 + 1) {
      ++y1;
      ++next;
    }
    Box b;
    b.half = Eigen::Vector3d(voxel / 2, (y1 - y0 + 1) * voxel / 2, voxel / 2);
    b.center = Eigen::Vector3d((x + 0.5) * voxel, (y0 + y1 + 1) * voxel / 2, (z + 0.5) * voxel);
    boxes.push_back(b);
    it = next;
  }
  return boxes;
}

/// A cloud's geometry: collision boxes of 1 cm voxels (few boxes for ODE), and a render mesh
/// of 4 mm voxels, so the simulated camera sees a surface within 2 mm of the cloud's points
/// rather than the 1 cm blocks (pose estimation against the cloud was off by the blocks).
void boxes_from_cloud(ToolModel& t) {
  t.boxes = voxel_boxes(t.cloud, 0.01);
  for (const auto& b : voxel_boxes(t.cloud, 0.004)) t.mesh.append_box(b);
}

/// Mesh formats read through assimp: the thesis's DirectX .x, and what URDF descriptions and mesh
/// tools write. Assimp's other importers are left out: each trusts its file's counts in its own
/// way, and these are the ones checked below.
constexpr const char* kMeshFormats[] = {".x", ".obj", ".stl", ".ply", ".off", ".dae"};
constexpr uintmax_t kMaxMeshFileBytes = uintmax_t{256} << 20;

/// "" or why assimp must not read the file: the importers size their arrays by the counts a file
/// states (a 50-byte OFF or .x file saying 10^9 vertices made assimp allocate gigabytes), so in
/// a text file no integer may exceed what the file can hold: one element takes at least a byte.
/// In binary PLY files the header is checked (their data has no text), binary STL files state a
/// triangle count that must match their size; binary and compressed .x files are refused.
std::string check_mesh_file(const std::string& path, const std::string& ext, uintmax_t size) {
  bool known = false;
  for (const char* f : kMeshFormats) known = known || ext == f;
  if (!known) {
    std::string list;
    for (const char* f : kMeshFormats) list += (list.empty() ? "" : ", ") + std::string(f);
    return "unsupported mesh format '" + ext + "' (meshes: " + list + "; clouds: .pcd, .ply)";
  }
  if (size > kMaxMeshFileBytes)
    return "file is " + std::to_string(size) + " bytes; the limit for meshes is " +
           std::to_string(kMaxMeshFileBytes);
  std::ifstream in(path, std::ios::binary);
  std::string text(static_cast<size_t>(size), '\0');
  if (!in.read(text.data(), static_cast<std::streamsize>(size))) return "cannot read the file";
  if (ext == ".x" &&
      (text.size() < 16 || text.compare(0, 4, "xof ") != 0 || text.compare(8, 4, "txt ") != 0))
    return "not a text DirectX file (the header must start 'xof 0303txt'; binary and "
           "compressed .x files are not read)";
  // assimp's PLY reader loops for a minute over a header without end_header.
  if (ext == ".ply" &&
      (text.compare(0, 3, "ply") != 0 || text.find("\nend_header") == std::string::npos))
    return "not a PLY file with a complete header (ply ... end_header)";
  // The counts stated as text: a PLY's header; a binary STL (84 bytes, then 50 a triangle, as
  // its header says) has none; the other formats are text throughout, NUL bytes refused.
  if (ext == ".ply") {
    text.resize(text.find("\nend_header"));
  } else if (ext == ".stl" && text.size() >= 84) {
    uint32_t triangles = 0;
    std::memcpy(&triangles, text.data() + 80, 4);
    if (text.size() == 84 + 50 * uint64_t{triangles}) text.clear();
  }
  if (text.find('\0') != std::string::npos)
    return "a NUL byte in a text " + ext + " file (binary " + ext + " files are not read)";
  const uint64_t limit = std::max<uint64_t>(size, 65536);
  for (size_t i = 0; i < text.size();) {
    if (!std::isdigit(static_cast<unsigned char>(text[i]))) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j]))) ++j;
    const bool part_of_real =
        (i > 0 && (text[i - 1] == '.' || text[i - 1] == 'e' || text[i - 1] == 'E' ||
                   std::isalpha(static_cast<unsigned char>(text[i - 1])))) ||
        (j < text.size() && (text[j] == '.' || text[j] == 'e' || text[j] == 'E'));
    if (!part_of_real) {
      uint64_t value = 0;
      bool overflow = j - i > 18;
      for (size_t k = i; k < j && !overflow; ++k)
        value = value * 10 + static_cast<uint64_t>(text[k] - '0');
      if (overflow || value > limit)
        return "the number " + text.substr(i, std::min<size_t>(j - i, 24)) + " at byte " +
               std::to_string(i) + " is more elements than a file of " + std::to_string(size) +
               " bytes can hold: it is truncated or its counts are wrong";
    }
    i = j;
  }
  return "";
}

}  // namespace

ToolModel load_tool_file(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::runtime_error(path + ": no such file");
  if (fs::is_directory(path, ec)) throw std::runtime_error(path + ": is a directory");
  if (fs::file_size(path, ec) == 0) throw std::runtime_error(path + ": file is empty (0 bytes)");
  ToolModel t;
  t.name = fs::path(path).stem().string();
  t.family = "file";
  t.source = path;
  const std::string ext = lower_ext(path);
  bool as_cloud = ext == ".pcd";
  if (!as_cloud) {
    if (std::string e = check_mesh_file(path, ext, fs::file_size(path, ec)); !e.empty())
      throw std::runtime_error(path + ": " + e);
    Assimp::Importer importer;
    const aiScene* scene =
        // ValidateDataStructure runs first and refuses face indices past the vertices, which
        // the other steps would follow (a binary PLY face crashed JoinIdenticalVertices).
        importer.ReadFile(path, aiProcess_ValidateDataStructure | aiProcess_Triangulate |
                                    aiProcess_JoinIdenticalVertices |
                                    aiProcess_PreTransformVertices);
    if (!scene && ext == ".ply") {
      as_cloud = true;  // a PLY cloud without faces
    } else if (!scene) {
      throw std::runtime_error(path + ": cannot read the mesh: " + importer.GetErrorString());
    } else {
      for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
        const aiMesh* mesh = scene->mMeshes[m];
        const int base = static_cast<int>(t.mesh.vertices.size());
        for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
          const aiVector3D& q = mesh->mVertices[v];
          if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
            throw std::runtime_error(path + ": vertex " + std::to_string(v) + " is not finite");
          t.mesh.vertices.emplace_back(q.x, q.y, q.z);
        }
        for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
          const aiFace& face = mesh->mFaces[f];
          if (face.mNumIndices != 3) continue;
          t.mesh.triangles.emplace_back(base + static_cast<int>(face.mIndices[0]),
                                        base + static_cast<int>(face.mIndices[1]),
                                        base + static_cast<int>(face.mIndices[2]));
        }
      }
      if (t.mesh.triangles.empty()) {
        if (ext == ".ply") {
          as_cloud = true;
          t.mesh = TriangleMesh{};
        } else {
          throw std::runtime_error(path + ": the file holds no triangles");
        }
      } else if (t.mesh.area() <= 0) {
        throw std::runtime_error(path + ": the mesh has zero surface area");
      }
    }
  }
  if (as_cloud) {
    CloudReadResult r = read_cloud_file(path, true);
    if (!r.error.empty()) throw std::runtime_error(r.error);
    if (r.cloud.size() < 10)
      throw std::runtime_error(path + ": only " + std::to_string(r.cloud.size()) +
                               " points; a tool needs at least 10");
    t.cloud = std::move(r.cloud);
    t.cloud.frame = "tool";
    boxes_from_cloud(t);
  } else {
    t.collide_with_mesh = true;
    cloud_from_mesh(t, 3000);
  }
  t.tooltip = tooltip_by_rule(t.cloud);
  return t;
}

std::vector<ToolModel> load_tool_files(const std::string& path) {
  std::error_code ec;
  std::vector<ToolModel> tools;
  if (fs::is_directory(path, ec)) {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(path))
      if (e.is_regular_file()) files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw std::runtime_error(path + ": no tool files in this directory");
    for (const auto& f : files) tools.push_back(load_tool_file(f));
  } else {
    tools.push_back(load_tool_file(path));
  }
  return tools;
}

std::string tool_fingerprint(const ToolModel& tool) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a over the bytes of the geometry
  const auto mix = [&h](const void* data, size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  for (const auto& p : tool.cloud.points) mix(p.data(), 3 * sizeof(float));
  for (const auto& b : tool.boxes) {
    mix(b.center.data(), 3 * sizeof(double));
    mix(b.half.data(), 3 * sizeof(double));
    mix(b.rotation.data(), 9 * sizeof(double));
  }
  mix(tool.tooltip.data(), 3 * sizeof(double));
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

void export_tool(const ToolModel& tool, const std::string& path) {
  const std::string ext = lower_ext(path);
  if (ext == ".pcd") {
    std::string err = write_cloud_file(tool.cloud, path, false);
    if (!err.empty()) throw std::runtime_error(err);
    return;
  }
  const char* format = ext == ".obj"   ? "obj"
                       : ext == ".ply" ? "ply"
                       : ext == ".stl" ? "stl"
                                       : nullptr;
  if (!format)
    throw std::runtime_error(path + ": export as .obj, .ply, .stl (mesh) or .pcd (cloud)");
  aiScene scene;
  scene.mRootNode = new aiNode();
  scene.mMaterials = new aiMaterial* [1] { new aiMaterial() };
  scene.mNumMaterials = 1;
  scene.mMeshes = new aiMesh* [1] { new aiMesh() };
  scene.mNumMeshes = 1;
  scene.mRootNode->mMeshes = new unsigned[1]{0};
  scene.mRootNode->mNumMeshes = 1;
  aiMesh* m = scene.mMeshes[0];
  m->mMaterialIndex = 0;
  m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  m->mNumVertices = static_cast<unsigned>(tool.mesh.vertices.size());
  m->mVertices = new aiVector3D[m->mNumVertices];
  for (unsigned i = 0; i < m->mNumVertices; ++i) {
    const auto& v = tool.mesh.vertices[i];
    m->mVertices[i] =
        aiVector3D(static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()));
  }
  m->mNumFaces = static_cast<unsigned>(tool.mesh.triangles.size());
  m->mFaces = new aiFace[m->mNumFaces];
  for (unsigned i = 0; i < m->mNumFaces; ++i) {
    m->mFaces[i].mNumIndices = 3;
    m->mFaces[i].mIndices = new unsigned[3];
    for (int k = 0; k < 3; ++k)
      m->mFaces[i].mIndices[k] = static_cast<unsigned>(tool.mesh.triangles[i][k]);
  }
  Assimp::Exporter exporter;
  if (exporter.Export(&scene, format, path) != AI_SUCCESS)
    throw std::runtime_error(path + ": export failed: " + exporter.GetErrorString());
}

}  // namespace affordflow::sim
