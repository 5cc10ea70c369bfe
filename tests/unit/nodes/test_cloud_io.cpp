#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <system_error>
#include <tuple>

#include "io/cloud_io.h"

namespace affordflow {
namespace {

namespace fs = std::filesystem;

/// A fresh directory under the system temp dir, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("affordflow_cloud_io_") + (info ? info->name() : "test") + "_" +
                       std::to_string(rd()) + std::to_string(rd());
    for (char& c : name)
      if (c == '/') c = '_';
    path_ = fs::temp_directory_path() / name;
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

PointCloud sample_cloud(bool with_rgb) {
  PointCloud cloud;
  for (int i = 0; i < 25; ++i) {
    const float f = static_cast<float>(i);
    cloud.points.emplace_back(0.0123456789f * f, 0.5f - 0.0217f * f, -0.1f + 0.00731f * f * f);
    cloud.normals.push_back(Eigen::Vector3f(1.0f, 0.1f * f, -0.2f * f).normalized());
    if (with_rgb) cloud.rgb.push_back((0x010203u * static_cast<uint32_t>(i) + 7u) & 0xFFFFFFu);
  }
  return cloud;
}

void expect_same_cloud(const PointCloud& expected, const PointCloud& actual, float tolerance) {
  ASSERT_EQ(expected.size(), actual.size());
  ASSERT_EQ(expected.has_normals(), actual.has_normals());
  ASSERT_EQ(expected.has_colors(), actual.has_colors());
  for (size_t i = 0; i < expected.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (tolerance == 0.0f) {
        EXPECT_EQ(expected.points[i][k], actual.points[i][k]) << "point " << i << " axis " << k;
        if (expected.has_normals()) {
          EXPECT_EQ(expected.normals[i][k], actual.normals[i][k]);
        }
      } else {
        EXPECT_NEAR(expected.points[i][k], actual.points[i][k], tolerance) << "point " << i;
        if (expected.has_normals()) {
          EXPECT_NEAR(expected.normals[i][k], actual.normals[i][k], tolerance);
        }
      }
    }
    if (expected.has_colors()) {
      EXPECT_EQ(expected.rgb[i], actual.rgb[i]) << "point " << i;
    }
  }
}

class CloudRoundTrip : public ::testing::TestWithParam<std::tuple<std::string, bool>> {};

TEST_P(CloudRoundTrip, WritesAndReadsBackEqual) {
  const auto& [ext, binary] = GetParam();
  TempDir dir;
  for (bool with_rgb : {false, true}) {
    const PointCloud cloud = sample_cloud(with_rgb);
    const std::string path = dir.file(std::string("cloud") + (with_rgb ? "_rgb" : "") + ext);
    ASSERT_EQ(write_cloud_file(cloud, path, binary), "");
    const CloudReadResult read = read_cloud_file(path, /*drop_non_finite=*/false);
    ASSERT_EQ(read.error, "");
    EXPECT_EQ(read.dropped_non_finite, 0u);
    EXPECT_EQ(read.cloud.frame, "");
    expect_same_cloud(cloud, read.cloud, binary ? 0.0f : 1e-6f);
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, CloudRoundTrip,
                         ::testing::Combine(::testing::Values(".pcd", ".ply"), ::testing::Bool()));

TEST(CloudIo, NonFinitePointsAreDroppedAndCounted) {
  TempDir dir;
  PointCloud cloud = sample_cloud(true);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  cloud.points[3].x() = nan;
  cloud.points[7].z() = inf;
  cloud.points[8].y() = -inf;
  const std::string path = dir.file("nan.pcd");
  ASSERT_EQ(write_cloud_file(cloud, path, true), "");

  const CloudReadResult read = read_cloud_file(path, /*drop_non_finite=*/true);
  ASSERT_EQ(read.error, "");
  EXPECT_EQ(read.dropped_non_finite, 3u);
  PointCloud expected;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (i == 3 || i == 7 || i == 8) continue;
    expected.points.push_back(cloud.points[i]);
    expected.normals.push_back(cloud.normals[i]);
    expected.rgb.push_back(cloud.rgb[i]);
  }
  expect_same_cloud(expected, read.cloud, 0.0f);
}

TEST(CloudIo, NonFinitePointIsAnErrorWhenNotDropping) {
  TempDir dir;
  PointCloud cloud = sample_cloud(false);
  cloud.points[5].y() = std::numeric_limits<float>::quiet_NaN();
  const std::string path = dir.file("nan.pcd");
  ASSERT_EQ(write_cloud_file(cloud, path, true), "");
  const CloudReadResult read = read_cloud_file(path, /*drop_non_finite=*/false);
  EXPECT_NE(read.error.find(path), std::string::npos) << read.error;
  EXPECT_NE(read.error.find("point 5"), std::string::npos) << read.error;
  EXPECT_TRUE(read.cloud.empty());
}

TEST(CloudIo, AllNonFiniteIsAnError) {
  TempDir dir;
  PointCloud cloud;
  cloud.points.assign(4, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  const std::string path = dir.file("all_nan.pcd");
  ASSERT_EQ(write_cloud_file(cloud, path, true), "");
  EXPECT_NE(read_cloud_file(path, true).error, "");
}

TEST(CloudIo, EmptyFileIsAnError) {
  TempDir dir;
  for (const char* name : {"empty.pcd", "empty.ply"}) {
    const std::string path = dir.file(name);
    write_bytes(path, "");
    const CloudReadResult read = read_cloud_file(path, true);
    EXPECT_NE(read.error.find(path), std::string::npos) << read.error;
    EXPECT_NE(read.error.find("empty"), std::string::npos) << read.error;
  }
}

TEST(CloudIo, GarbageBytesAreAnError) {
  TempDir dir;
  std::mt19937 rng(42);
  std::string bytes(4096, '\0');
  for (char& c : bytes) c = static_cast<char>(rng() & 0xFF);
  for (const char* name : {"garbage.pcd", "garbage.ply"}) {
    const std::string path = dir.file(name);
    write_bytes(path, bytes);
    const CloudReadResult read = read_cloud_file(path, true);
    EXPECT_NE(read.error.find(path), std::string::npos) << read.error;
    EXPECT_TRUE(read.cloud.empty());
  }
}

TEST(CloudIo, TruncatedBinaryPcdIsAnError) {
  TempDir dir;
  const std::string path = dir.file("truncated.pcd");
  ASSERT_EQ(write_cloud_file(sample_cloud(true), path, true), "");
  // PCL pads binary files after the data, so cut inside the data: half-way through the points.
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t data_start = bytes.find("DATA binary\n") + 12;
  ASSERT_NE(data_start, std::string::npos + 12);
  fs::resize_file(path, data_start + 25 * 28 / 2);
  const CloudReadResult read = read_cloud_file(path, true);
  // (The file's own name holds "truncated": look for the message after it.)
  EXPECT_NE(read.error.find(path + ": the PCD header promises 25 points of 7 values (binary)"),
            std::string::npos)
      << read.error;
  EXPECT_NE(read.error.find("bytes can hold: it is truncated"), std::string::npos) << read.error;
}

// A header that promises more than the file holds is an error before anything is allocated
// for it (PCL reserves what the header says: 10^9 vertices took 5 GB and kept growing).
TEST(CloudIo, AHeaderPromisingMoreThanTheFileHoldsIsAnError) {
  TempDir dir;
  const std::string ply = dir.file("bomb.ply");
  write_bytes(ply,
              "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\n"
              "property float x\nproperty float y\nproperty float z\nend_header\n0123456789");
  CloudReadResult read = read_cloud_file(ply, true);
  EXPECT_NE(read.error.find(ply + ": the PLY header promises 1000000000 vertex (at least "
                                  "12000000000 bytes of data), the file holds 10"),
            std::string::npos)
      << read.error;
  const std::string ascii_ply = dir.file("bomb_ascii.ply");
  write_bytes(ascii_ply,
              "ply\nformat ascii 1.0\nelement vertex 400\nproperty float x\nproperty float y\n"
              "property float z\nelement face 0\nproperty list uchar int vertex_indices\n"
              "end_header\n0 0 0\n");
  read = read_cloud_file(ascii_ply, true);
  EXPECT_NE(read.error.find("promises 400 vertex, 0 face"), std::string::npos) << read.error;
  const std::string pcd = dir.file("bomb.pcd");
  write_bytes(pcd,
              "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
              "WIDTH 1000000000\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1000000000\n"
              "DATA ascii\n0 0 0\n");
  read = read_cloud_file(pcd, true);
  // (PCL sizes the cloud at the POINTS line, before it sees DATA.)
  EXPECT_NE(read.error.find(pcd + ": the PCD header promises 1000000000 points of 12 bytes, more "
                                  "than the file's 156 bytes can hold"),
            std::string::npos)
      << read.error;
  // The tightest ASCII file that holds what it promises: one point, no final newline.
  const std::string tight = dir.file("tight.pcd");
  write_bytes(tight,
              "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
              "WIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3");
  read = read_cloud_file(tight, true);
  EXPECT_EQ(read.error, "");
  EXPECT_EQ(read.cloud.size(), 1u);
  // Files that hold what they promise still read, in every layout PCL writes.
  for (const char* name : {"ok.ply", "ok.pcd"}) {
    for (bool binary : {false, true}) {
      const std::string path = dir.file(std::string(binary ? "b_" : "a_") + name);
      ASSERT_EQ(write_cloud_file(sample_cloud(true), path, binary), "");
      read = read_cloud_file(path, true);
      EXPECT_EQ(read.error, "") << path;
      EXPECT_EQ(read.cloud.size(), 25u) << path;
    }
  }
}

TEST(CloudIo, ZeroPointFileIsAnError) {
  TempDir dir;
  const std::string path = dir.file("zero.pcd");
  write_bytes(path,
              "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
              "WIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n");
  const CloudReadResult read = read_cloud_file(path, true);
  EXPECT_NE(read.error.find("no points"), std::string::npos) << read.error;
}

TEST(CloudIo, MissingFileIsAnError) {
  TempDir dir;
  const std::string path = dir.file("missing.pcd");
  const CloudReadResult read = read_cloud_file(path, true);
  EXPECT_NE(read.error.find(path), std::string::npos) << read.error;
  EXPECT_NE(read.error.find("no such file"), std::string::npos) << read.error;
}

TEST(CloudIo, UnsupportedExtensionIsAnError) {
  TempDir dir;
  const std::string path = dir.file("cloud.xyz");
  write_bytes(path, "1 2 3\n");
  EXPECT_NE(read_cloud_file(path, true).error, "");
  EXPECT_NE(write_cloud_file(sample_cloud(false), path, true), "");
}

TEST(CloudIo, WritingAnEmptyCloudIsAnError) {
  TempDir dir;
  EXPECT_NE(write_cloud_file(PointCloud(), dir.file("empty.pcd"), true), "");
}

TEST(CloudIo, WritingIntoAMissingDirectoryIsAnError) {
  TempDir dir;
  const std::string error =
      write_cloud_file(sample_cloud(false), dir.file("no/such/dir/cloud.pcd"), true);
  EXPECT_NE(error, "");
}

}  // namespace
}  // namespace affordflow
