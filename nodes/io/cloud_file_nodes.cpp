// cloud_file_source / cloud_file_sink: point clouds from and to .pcd/.ply files.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/types/point_cloud.h"
#include "io/cloud_io.h"

namespace affordflow {
namespace {

namespace fs = std::filesystem;

struct CloudFileSourceParams {
  std::string path;
  std::string frame = "hand";
  double period_s = 0.033;
  std::string non_finite = "drop";

  template <class V>
  void visit(V& v) {
    v("path", path,
      "a .pcd/.ply file, or a directory whose *.pcd and *.ply files are read in name order "
      "(relative to the graph file)",
      non_empty());
    v("frame", frame, "frame the clouds are expressed in (not stored in the files)");
    v("period_s", period_s, "timestamp step in seconds: cloud i has timestamp i * period_s",
      at_least(0.0));
    v("non_finite", non_finite, "points with a NaN/inf coordinate: drop them, or fail the read",
      one_of({"drop", "error"}));
  }
};

class CloudFileSource : public Node {
 public:
  static constexpr const char* kType = "cloud_file_source";
  using Params = CloudFileSourceParams;

  struct Ports {
    OutputPort<PointCloud> cloud;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("io");
    d.doc(
        "Reads point clouds from a .pcd/.ply file or a directory of them, one per packet; "
        "cloud i has timestamp i * period_s.");
    return {
        d.output<PointCloud>("cloud", "points in metres, with normals/rgb when the file has them")
            .frame_from_param("frame")};
  }

  CloudFileSource(const Params& p, Ports ports)
      : p_(p), ports_(ports), period_ns_(static_cast<int64_t>(std::llround(p.period_s * 1e9))) {}

  Status open(const NodeEnvironment& env) override {
    env_ = env;
    files_.clear();
    next_ = 0;
    const std::string path = env_.read_path(p_.path);
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (!fs::exists(status)) return Status::Error(path + ": no such file or directory");
    if (!fs::is_directory(status)) {
      if (!has_cloud_extension(path)) {
        return Status::Error(path + ": not a cloud file (expected .pcd or .ply)");
      }
      files_.push_back(path);
      return Status::Ok();
    }
    for (fs::directory_iterator it(path, ec), end; !ec && it != end; it.increment(ec)) {
      std::error_code type_ec;
      if (it->is_regular_file(type_ec) && has_cloud_extension(it->path().string())) {
        files_.push_back(it->path().string());
      }
    }
    if (ec) return Status::Error(path + ": cannot list the directory: " + ec.message());
    if (files_.empty()) return Status::Error(path + ": directory has no .pcd or .ply files");
    std::sort(files_.begin(), files_.end(), [](const std::string& a, const std::string& b) {
      return fs::path(a).filename().string() < fs::path(b).filename().string();
    });
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    if (ctx.stop_requested() || next_ >= files_.size()) {
      ctx.end_of_stream();
      return Status::Ok();
    }
    const size_t index = next_++;  // advance first: a skipped error must not repeat forever
    CloudReadResult read = read_cloud_file(files_[index], p_.non_finite == "drop");
    if (!read.error.empty()) return Status::Error(read.error);
    read.cloud.frame = p_.frame;
    const int64_t timestamp_ns = static_cast<int64_t>(index) * period_ns_;
    ctx.emit(ports_.cloud, std::make_shared<PointCloud>(std::move(read.cloud)), timestamp_ns);
    if (next_ >= files_.size()) ctx.end_of_stream();
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
  int64_t period_ns_;
  NodeEnvironment env_;
  std::vector<std::string> files_;
  size_t next_ = 0;
};

struct CloudFileSinkParams {
  std::string directory = "clouds";
  std::string format = "pcd";
  bool binary = true;
  std::string prefix = "cloud_";

  template <class V>
  void visit(V& v) {
    v("directory", directory, "output directory (relative to the run directory); created",
      non_empty().written());
    v("format", format, "file format", one_of({"pcd", "ply"}));
    v("binary", binary, "binary files (true) or ASCII");
    v("prefix", prefix, "file name prefix; files are <prefix><6-digit number>.<format>");
  }
};

class CloudFileSink : public Node {
 public:
  static constexpr const char* kType = "cloud_file_sink";
  using Params = CloudFileSinkParams;

  struct Ports {
    InputPort<PointCloud> cloud;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("io");
    d.doc(
        "Writes every cloud to <directory>/<prefix><number>.<format>, numbered from 000000 "
        "in arrival order; normals and rgb are written when present.");
    return {d.input<PointCloud>("cloud", "clouds to write (the frame is not stored)")};
  }

  CloudFileSink(const Params& p, Ports ports) : p_(p), ports_(ports) {}

  Status open(const NodeEnvironment& env) override {
    dir_ = env.write_path(p_.directory);
    next_ = 0;
    std::error_code ec;
    fs::create_directories(dir_, ec);
    if (ec) return Status::Error(dir_ + ": cannot create the directory: " + ec.message());
    if (!fs::is_directory(dir_, ec)) return Status::Error(dir_ + ": exists and is not a directory");
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.cloud)) return Status::Ok();
    const PointCloud& cloud = ctx.get(ports_.cloud);
    char number[32];
    std::snprintf(number, sizeof number, "%06llu", static_cast<unsigned long long>(next_++));
    const std::string path = (fs::path(dir_) / (p_.prefix + number + "." + p_.format)).string();
    const std::string error = write_cloud_file(cloud, path, p_.binary);
    if (!error.empty()) return Status::Error(error);
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
  std::string dir_;
  uint64_t next_ = 0;
};

}  // namespace

AFFORDFLOW_REGISTER_NODE(CloudFileSource);
AFFORDFLOW_REGISTER_NODE(CloudFileSink);

}  // namespace affordflow
