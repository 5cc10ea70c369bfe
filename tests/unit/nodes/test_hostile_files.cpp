// The io readers on hostile files (tests/data/hostile/{pcd,ply,image,csv,json}): each is a
// clear error naming the file, within a second and 100 MB.
#include <gtest/gtest.h>

#include "../hostile_files.h"
#include "io/cloud_io.h"
#include "io/image_io.h"
#include "io/table_io.h"

namespace affordflow {
namespace {

using testing::check_hostile_inputs;

TEST(HostileFiles, PcdFilesAreClearErrors) {
  check_hostile_inputs("pcd", [](const std::string& p) { return read_cloud_file(p, true).error; });
}

TEST(HostileFiles, PlyFilesAreClearErrors) {
  check_hostile_inputs("ply", [](const std::string& p) { return read_cloud_file(p, true).error; });
}

TEST(HostileFiles, ImageFilesAreClearErrors) {
  check_hostile_inputs("image", [](const std::string& p) {
    Image image;
    return read_image_file(p, image);
  });
}

TEST(HostileFiles, CsvTablesAreClearErrors) {
  check_hostile_inputs("csv", [](const std::string& p) { return read_csv_file(p).error; });
}

TEST(HostileFiles, JsonTablesAreClearErrors) {
  check_hostile_inputs("json", [](const std::string& p) { return read_json_file(p).error; });
}

}  // namespace
}  // namespace affordflow
