// libFuzzer target of the tool-file reader (meshes through assimp, clouds through the PCD/PLY
// reader): the first byte picks the extension (.x, .obj, .stl, .ply, .off, .dae, .pcd), the rest
// is the file. A tool or a std::runtime_error naming the file; never a crash, a hang, a leak or
// an allocation the file cannot justify.
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "affordflow/sim/tool_model.h"
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const char* kExtensions[] = {".x", ".obj", ".stl", ".ply", ".off", ".dae", ".pcd"};
  if (size < 1) return 0;
  const std::string ext = kExtensions[data[0] % (sizeof kExtensions / sizeof *kExtensions)];
  const std::string path = affordflow::fuzz::write_input("tool" + ext, data + 1, size - 1);
  try {
    (void)affordflow::sim::load_tool_file(path);
  } catch (const std::runtime_error& e) {
    affordflow::fuzz::check_names(e.what(), path);
  }
  return 0;
}
