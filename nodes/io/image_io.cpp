#include "io/image_io.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>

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

std::string read_image_file(const std::string& path, Image& out) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return path + ": no such file";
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
