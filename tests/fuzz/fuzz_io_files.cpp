// libFuzzer targets of the io readers, one executable per format (AFFORDFLOW_FUZZ_FORMAT: pcd,
// ply, image, csv, json): arbitrary bytes give a result or an error naming the file, never a
// crash, a hang, a leak or an allocation the file cannot justify.
#include <pcl/console/print.h>

#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_file.h"
#include "io/cloud_io.h"
#include "io/image_io.h"
#include "io/table_io.h"

#ifndef AFFORDFLOW_FUZZ_FORMAT
#error "define AFFORDFLOW_FUZZ_FORMAT"
#endif

// PCL prints every malformed line to stderr; that costs most of the time of a run.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace affordflow;
  const std::string format = AFFORDFLOW_FUZZ_FORMAT;
  if (format == "pcd" || format == "ply") {
    const std::string path = fuzz::write_input("input." + format, data, size);
    const CloudReadResult r = read_cloud_file(path, true);
    fuzz::check_names(r.error, path);
    if (r.error.empty() && r.cloud.points.empty()) std::abort();  // success means points
  } else if (format == "image") {
    const std::string path = fuzz::write_input("input.png", data, size);
    Image image;
    const std::string error = read_image_file(path, image);
    fuzz::check_names(error, path);
    if (error.empty() && image.data.size() != image.stride() * static_cast<size_t>(image.height))
      std::abort();
  } else if (format == "csv" || format == "json") {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const TableReadResult r =
        format == "csv" ? parse_csv(text, "input.csv") : parse_json_table(text, "input.json");
    fuzz::check_names(r.error, "input." + format);
    if (r.error.empty()) {
      if (!r.columns) std::abort();
      for (const auto& row : r.rows)
        if (row.size() != r.columns->size()) std::abort();
    }
  }
  return 0;
}
