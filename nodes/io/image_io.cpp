#include "io/image_io.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace affordflow {

std::string write_image_file(const Image& im, const std::string& path) {
  if (im.empty()) return path + ": the image is empty";
  if (im.data.size() != static_cast<size_t>(im.width) * im.height * bytes_per_pixel(im.format))
    return path + ": the image buffer does not match its size";
  cv::Mat mat;
  auto* data = const_cast<uint8_t*>(im.data.data());
  switch (im.format) {
    case PixelFormat::kGray8:
      mat = cv::Mat(im.height, im.width, CV_8UC1, data);
      break;
    case PixelFormat::kRgb8:
      cv::cvtColor(cv::Mat(im.height, im.width, CV_8UC3, data), mat, cv::COLOR_RGB2BGR);
      break;
    case PixelFormat::kDepth16Mm:
    case PixelFormat::kLabel16:
      mat = cv::Mat(im.height, im.width, CV_16UC1, data);
      break;
    case PixelFormat::kDepth32F: {
      mat = cv::Mat(im.height, im.width, CV_16UC1);
      for (int y = 0; y < im.height; ++y) {
        const float* src = im.row<float>(y);
        auto* dst = mat.ptr<uint16_t>(y);
        for (int x = 0; x < im.width; ++x)
          dst[x] = (std::isfinite(src[x]) && src[x] > 0)
                       ? static_cast<uint16_t>(std::min(65535.0f, std::round(src[x] * 1000.0f)))
                       : 0;
      }
      break;
    }
  }
  try {
    if (!cv::imwrite(path, mat)) return path + ": cannot write the image";
  } catch (const cv::Exception& e) {
    return path + ": cannot write the image: " + e.what();
  }
  return "";
}

namespace {

/// A PNG header's promises against the file's size, before OpenCV allocates the image: deflate
/// expands at most 1032 times, so a PNG of S bytes decodes to at most about 1032 S bytes; and
/// at most kMaxImagePixels pixels. "" when the file is not a PNG or can hold what it says.
std::string check_png_header(const std::string& path, uintmax_t file_size) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[26] = {};
  if (!in.read(reinterpret_cast<char*>(h), sizeof h)) return "";
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (std::memcmp(h, kSignature, 8) != 0 || std::memcmp(h + 12, "IHDR", 4) != 0) return "";
  auto be32 = [&](int at) {
    return (uint64_t{h[at]} << 24) | (uint64_t{h[at + 1]} << 16) | (uint64_t{h[at + 2]} << 8) |
           uint64_t{h[at + 3]};
  };
  const uint64_t width = be32(16), height = be32(20);
  const int bit_depth = h[24], colour = h[25];
  const uint64_t channels = colour == 2   ? 3
                            : colour == 3 ? 3
                            : colour == 4 ? 2
                            : colour == 6 ? 4
                                          : 1;
  const uint64_t bytes = width * height * channels * (bit_depth == 16 ? 2 : 1);
  if (width * height > kMaxImagePixels) {
    return "the PNG header promises " + std::to_string(width) + " x " + std::to_string(height) +
           " pixels, more than the limit of " + std::to_string(kMaxImagePixels);
  }
  if (bytes > 1100 * file_size + (64u << 10)) {
    return "the PNG header promises " + std::to_string(width) + " x " + std::to_string(height) +
           " pixels (" + std::to_string(bytes) + " bytes), more than the file's " +
           std::to_string(file_size) + " bytes can hold: it is truncated or its header is wrong";
  }
  return "";
}

}  // namespace

std::string read_image_file(const std::string& path, Image& out) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return path + ": no such file";
  if (!std::filesystem::is_regular_file(path, ec)) return path + ": not a regular file";
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) return path + ": cannot get the file size: " + ec.message();
  if (std::string e = check_png_header(path, size); !e.empty()) return path + ": " + e;
  cv::Mat mat;
  try {
    mat = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return path + ": cannot read the image: " + e.what();
  }
  if (mat.empty()) return path + ": not an image file OpenCV can read (or empty)";
  if (mat.depth() == CV_16U && mat.channels() == 1) {
    out = Image(mat.cols, mat.rows, PixelFormat::kDepth16Mm);
  } else if (mat.depth() == CV_8U && mat.channels() == 1) {
    out = Image(mat.cols, mat.rows, PixelFormat::kGray8);
  } else if (mat.depth() == CV_8U && (mat.channels() == 3 || mat.channels() == 4)) {
    cv::cvtColor(mat, mat, mat.channels() == 3 ? cv::COLOR_BGR2RGB : cv::COLOR_BGRA2RGB);
    out = Image(mat.cols, mat.rows, PixelFormat::kRgb8);
  } else {
    return path + ": unsupported pixel format (8-bit gray/colour or 16-bit gray)";
  }
  for (int y = 0; y < mat.rows; ++y) std::memcpy(out.row<uint8_t>(y), mat.ptr(y), out.stride());
  return "";
}

}  // namespace affordflow
