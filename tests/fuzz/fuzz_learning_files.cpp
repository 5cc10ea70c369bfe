// libFuzzer targets of the learning readers, one executable per format (AFFORDFLOW_FUZZ_FORMAT:
// dataset, a trials CSV read as a dataset; npy; model, the bytes as model.json beside the arrays
// of tests/data/hostile/model/seed_model). A result or an error naming the file, never a crash,
// a hang, a leak or an allocation the file cannot justify.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "fuzz_file.h"
#include "learning/dataset_io.h"
#include "learning/model.h"
#include "learning/npy.h"

#ifndef AFFORDFLOW_FUZZ_FORMAT
#error "define AFFORDFLOW_FUZZ_FORMAT"
#endif

namespace {
// Where the model target's seed arrays are copied from (the source tree; set by CMake).
#ifndef AFFORDFLOW_SOURCE_DIR
#define AFFORDFLOW_SOURCE_DIR "."
#endif
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace affordflow;
  using namespace affordflow::learning;
  const std::string format = AFFORDFLOW_FUZZ_FORMAT;
  if (format == "dataset") {
    const std::string path = fuzz::write_input("trials.csv", data, size);
    const DatasetReadResult r = read_dataset(path);
    fuzz::check_names(r.error, path);
    if (r.error.empty() && !check_dataset(r.dataset).empty()) std::abort();
  } else if (format == "npy") {
    const std::string path = fuzz::write_input("input.npy", data, size);
    const NpyReadResult r = read_npy(path);
    fuzz::check_names(r.error, path);
  } else if (format == "model") {
    static const std::filesystem::path dir = [] {
      const auto d = fuzz::scratch_dir() / "model";
      std::filesystem::create_directories(d);
      const std::filesystem::path seed =
          std::filesystem::path(AFFORDFLOW_SOURCE_DIR) / "tests/data/hostile/model/seed_model";
      for (const auto& e : std::filesystem::directory_iterator(seed))
        if (e.path().extension() == ".npy")
          std::filesystem::copy_file(e.path(), d / e.path().filename(),
                                     std::filesystem::copy_options::overwrite_existing);
      return d;
    }();
    fuzz::write_input("model/model.json", data, size);
    const ModelLoadResult r = load_model(dir.string());
    if (!r.error.empty() && r.error.find(dir.string()) == std::string::npos) std::abort();
    if (r.error.empty() && !r.model) std::abort();
  }
  return 0;
}
