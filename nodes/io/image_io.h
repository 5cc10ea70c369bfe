// Image files (PNG, JPEG, TIFF, PGM/PPM through OpenCV): plain functions, no engine types.
#pragma once

#include <cstdint>
#include <string>

#include "affordflow/types/image.h"

namespace affordflow {

/// Writes an image; float depth is written as 16-bit millimetres (0 = no measurement).
/// Returns "" or an error naming the file.
std::string write_image_file(const Image& image, const std::string& path);
/// The most pixels an image file may hold (2^26, e.g. 8192 x 8192): a larger one is an error
/// before anything is allocated.
inline constexpr uint64_t kMaxImagePixels = uint64_t{1} << 26;

/// Reads a PNG, JPEG, TIFF or PGM/PPM file: 8-bit gray, 8-bit colour (as RGB) or 16-bit (as depth
/// in mm). Returns "" or an error naming the file. A header that promises more pixels than the file
/// can hold (or more than kMaxImagePixels) is an error before any allocation; other formats
/// (which OpenCV would also read, whatever the extension) are refused.
std::string read_image_file(const std::string& path, Image& out);

}  // namespace affordflow
