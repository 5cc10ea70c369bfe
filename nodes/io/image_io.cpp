#include "io/image_io.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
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

std::string dims_text(uint64_t width, uint64_t height) {
  return std::to_string(width) + " x " + std::to_string(height) + " pixels";
}

/// The pixel count and decoded bytes a header states, against the limits: at most
/// kMaxImagePixels, and no more bytes than the file can expand to (`most`).
std::string check_dims(const std::string& format, uint64_t width, uint64_t height,
                       long double bytes, long double most, uintmax_t file_size) {
  if (width == 0 || height == 0)
    return "the " + format + " header states " + dims_text(width, height);
  if (static_cast<long double>(width) * height > static_cast<long double>(kMaxImagePixels))
    return "the " + format + " header promises " + dims_text(width, height) +
           ", more than the limit of " + std::to_string(kMaxImagePixels);
  if (bytes > most)
    return "the " + format + " header promises " + dims_text(width, height) + " (" +
           std::to_string(static_cast<uint64_t>(bytes)) + " bytes), more than the file's " +
           std::to_string(file_size) + " bytes can hold: it is truncated or its header is wrong";
  return "";
}

/// Which of the read formats the file is, and whether its header's promises fit the file,
/// before OpenCV allocates the image (OpenCV sizes it by the header, whatever the extension):
/// PNG (IHDR; deflate expands at most 1032 times), JPEG (the frame header; entropy-coded blocks
/// expand less than PNG), TIFF (the first directory; uncompressed strips are stored plainly),
/// binary and ASCII PGM/PPM (samples stored plainly). Anything else is refused. "" when the file
/// can hold what it says.
std::string check_image_header(const std::string& path, uintmax_t file_size) {
  std::ifstream in(path, std::ios::binary);
  std::string head(static_cast<size_t>(std::min<uintmax_t>(file_size, 1 << 16)), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  auto byte = [&](size_t at) {
    return static_cast<uint64_t>(static_cast<unsigned char>(head[at]));
  };
  auto be16 = [&](size_t at) { return (byte(at) << 8) | byte(at + 1); };
  auto be32 = [&](size_t at) { return (be16(at) << 16) | be16(at + 2); };
  const long double compressed_most = 1100.0L * file_size + (64 << 10);
  if (head.size() >= 26 && head.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0) {
    if (head.compare(12, 4, "IHDR") != 0) return "a PNG without an IHDR header";
    const uint64_t width = be32(16), height = be32(20);
    const uint64_t bit_depth = byte(24), colour = byte(25);
    const uint64_t channels = colour == 2 || colour == 3 ? 3
                              : colour == 4              ? 2
                              : colour == 6              ? 4
                                                         : 1;
    return check_dims(
        "PNG", width, height,
        static_cast<long double>(width) * height * channels * (bit_depth == 16 ? 2 : 1),
        compressed_most, file_size);
  }
  // Each signature as strict as OpenCV's own: OpenCV picks its decoder by content, and a file
  // that one decoder refuses may match another's (a "P5#" that is no PGM but a DICOM file to
  // GDCM, which then allocated 4 GB).
  if (head.size() >= 4 && byte(0) == 0xFF && byte(1) == 0xD8 && byte(2) == 0xFF) {
    // Segments up to the first frame header (SOF0..SOF15 but DHT, JPG and DAC).
    for (size_t at = 2; at + 4 <= head.size();) {
      if (byte(at) != 0xFF) return "a JPEG with a damaged segment list";
      const uint64_t marker = byte(at + 1);
      if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {
        at += 2;
        continue;
      }
      if (marker == 0xD9 || marker == 0xDA) break;
      const uint64_t length = be16(at + 2);
      const bool frame =
          marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
      if (frame && at + 10 <= head.size()) {
        const uint64_t height = be16(at + 5), width = be16(at + 7), components = byte(at + 9);
        return check_dims(
            "JPEG", width, height,
            static_cast<long double>(width) * height * std::max<uint64_t>(components, 1),
            compressed_most, file_size);
      }
      if (length < 2) return "a JPEG with a damaged segment list";
      at += 2 + length;
    }
    return "a JPEG without a frame header in its first 64 KiB";
  }
  if (head.size() >= 3 && head[0] == 'P' && std::isspace(static_cast<unsigned char>(head[2])) &&
      (head[1] == '2' || head[1] == '3' || head[1] == '5' || head[1] == '6')) {
    // Netpbm: magic, width, height, maxval, each a decimal number; '#' starts a comment.
    size_t at = 2;
    uint64_t values[3] = {0, 0, 0};
    for (uint64_t& v : values) {
      while (at < head.size() &&
             (std::isspace(static_cast<unsigned char>(head[at])) || head[at] == '#')) {
        if (head[at] == '#') {
          while (at < head.size() && head[at] != '\n') ++at;
        } else {
          ++at;
        }
      }
      if (at >= head.size() || !std::isdigit(static_cast<unsigned char>(head[at])))
        return "a PGM/PPM header that is not magic, width, height and maxval";
      int digits = 0;
      while (at < head.size() && std::isdigit(static_cast<unsigned char>(head[at]))) {
        if (++digits > 12) return "a PGM/PPM header number with more than 12 digits";
        v = v * 10 + static_cast<uint64_t>(head[at++] - '0');
      }
    }
    const bool binary = head[1] == '5' || head[1] == '6';
    const uint64_t channels = head[1] == '3' || head[1] == '6' ? 3 : 1;
    const long double samples = static_cast<long double>(values[0]) * values[1] * channels;
    // Binary: every sample stored (2 bytes past maxval 255); ASCII: a digit and a space each.
    const long double need = binary ? samples * (values[2] > 255 ? 2 : 1) : 2 * samples - 1;
    return check_dims(binary ? "binary PGM/PPM" : "ASCII PGM/PPM", values[0], values[1], need,
                      static_cast<long double>(file_size), file_size);
  }
  if (head.size() >= 8 && (head.compare(0, 4, std::string("II*\0", 4)) == 0 ||
                           head.compare(0, 4, std::string("MM\0*", 4)) == 0)) {
    // TIFF (image_file_sink writes it): the first IFD's width, height, samples and compression.
    const bool little = head[0] == 'I';
    auto u16 = [&](size_t at) { return little ? (byte(at + 1) << 8) | byte(at) : be16(at); };
    auto u32 = [&](size_t at) { return little ? (u16(at + 2) << 16) | u16(at) : be32(at); };
    const uint64_t ifd = u32(4);
    if (ifd + 2 > head.size()) return "a TIFF whose first directory is not in its first 64 KiB";
    const uint64_t entries = u16(ifd);
    uint64_t width = 0, height = 0, bits = 8, samples = 1, compression = 1;
    for (uint64_t k = 0; k < entries && ifd + 2 + 12 * k + 12 <= head.size(); ++k) {
      const size_t e = static_cast<size_t>(ifd + 2 + 12 * k);
      const uint64_t tag = u16(e), type = u16(e + 2);
      const uint64_t value = type == 3 ? u16(e + 8) : u32(e + 8);
      if (tag == 256) width = value;
      if (tag == 257) height = value;
      if (tag == 258 && u32(e + 4) == 1) bits = value;
      if (tag == 277) samples = value;
      if (tag == 259) compression = value;
    }
    const long double bytes = static_cast<long double>(width) * height *
                              std::max<uint64_t>(samples, 1) * std::max<uint64_t>(bits, 1) / 8;
    return check_dims("TIFF", width, height, bytes,
                      compression == 1 ? static_cast<long double>(file_size) : compressed_most,
                      file_size);
  }
  return "not a PNG, JPEG, TIFF or PGM/PPM file (the image formats read)";
}

}  // namespace

std::string read_image_file(const std::string& path, Image& out) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return path + ": no such file";
  if (!std::filesystem::is_regular_file(path, ec)) return path + ": not a regular file";
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) return path + ": cannot get the file size: " + ec.message();
  if (size == 0) return path + ": the file is empty";
  if (std::string e = check_image_header(path, size); !e.empty()) return path + ": " + e;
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
