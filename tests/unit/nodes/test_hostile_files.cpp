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

namespace affordflow {
namespace {

// The header checks let every format image_file_sink writes read back, at every pixel format.
TEST(ImageFiles, EveryWrittenFormatReadsBack) {
  const std::string dir = ::testing::TempDir();
  for (const char* ext : {"png", "tiff"}) {
    for (PixelFormat f : {PixelFormat::kGray8, PixelFormat::kRgb8, PixelFormat::kDepth16Mm}) {
      Image im(7, 5, f);
      for (size_t i = 0; i < im.data.size(); ++i) im.data[i] = static_cast<uint8_t>(i * 37 + 11);
      const std::string path = dir + "/image_" + std::to_string(static_cast<int>(f)) + "." + ext;
      ASSERT_EQ(write_image_file(im, path), "");
      Image back;
      ASSERT_EQ(read_image_file(path, back), "") << path;
      EXPECT_EQ(back.width, 7);
      EXPECT_EQ(back.height, 5);
      EXPECT_EQ(back.data, im.data) << path;
    }
  }
}

}  // namespace
}  // namespace affordflow
