// Image file sink.
#include <filesystem>

#include "affordflow/engine/registry.h"
#include "io/image_io.h"

namespace affordflow {
namespace {

struct ImageSinkParams {
  std::string directory = "images";
  std::string prefix = "image_";
  std::string format = "png";
  template <class V>
  void visit(V& v) {
    v("directory", directory, "output directory (relative to the run directory); created",
      written_path());
    v("prefix", prefix, "file name prefix; files are <prefix><6-digit number>.<format>");
    v("format", format, "file format", one_of({"png", "tiff"}));
  }
};

class ImageFileSink : public Node {
 public:
  static constexpr const char* kType = "image_file_sink";
  using Params = ImageSinkParams;
  struct Ports {
    InputPort<Image> image;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("io").doc(
        "Writes every image as a file: 8-bit gray/colour as they are, labels as 16-bit, float "
        "depth as 16-bit millimetres (0 = no measurement). Numbered from 000000 in arrival "
        "order.");
    return {d.input<Image>("image", "images to write")};
  }
  ImageFileSink(const Params& p, Ports ports) : p_(p), ports_(ports) {}
  Status open(const NodeEnvironment& env) override {
    dir_ = env.write_path(p_.directory);
    std::error_code ec;
    std::filesystem::create_directories(dir_, ec);
    if (ec) return Status::Error(dir_ + ": cannot create the directory: " + ec.message());
    return Status::Ok();
  }
  Status process(ProcessContext& ctx) override {
    char name[32];
    std::snprintf(name, sizeof name, "%06llu", static_cast<unsigned long long>(n_++));
    const std::string path = dir_ + "/" + p_.prefix + name + "." + p_.format;
    std::string err = write_image_file(ctx.get(ports_.image), path);
    return err.empty() ? Status::Ok() : Status::Error(err);
  }

 private:
  Params p_;
  Ports ports_;
  std::string dir_;
  uint64_t n_ = 0;
};
AFFORDFLOW_REGISTER_NODE(ImageFileSink);

}  // namespace
}  // namespace affordflow
