// Image files (PNG and anything else OpenCV writes): plain functions, no engine types.
#pragma once

#include <cstdint>
#include <string>

#include "affordflow/types/image.h"

namespace affordflow {

/// Writes an image; float depth is written as 16-bit millimetres (0 = no measurement).
/// Returns "" or an error naming the file.
std::string write_image_file(const Image& image, const std::string& path);
/// The most pixels a PNG file may hold (2^26, e.g. 8192 x 8192): a larger one is an error before
/// anything is allocated. Other formats are bounded by OpenCV's own limit (2^30 pixels).
inline constexpr uint64_t kMaxImagePixels = uint64_t{1} << 26;

/// Reads a PNG/JPEG: 8-bit gray, 8-bit colour (as RGB) or 16-bit (as depth in mm).
/// Returns "" or an error naming the file. A PNG header that promises more pixels than the file
/// can hold (or more than kMaxImagePixels) is an error before any allocation.
std::string read_image_file(const std::string& path, Image& out);

}  // namespace affordflow
