// Image files (PNG and anything else OpenCV writes): plain functions, no engine types.
#pragma once

#include <string>

#include "affordflow/types/image.h"

namespace affordflow {

/// Writes an image; float depth is written as 16-bit millimetres (0 = no measurement).
/// Returns "" or an error naming the file.
std::string write_image_file(const Image& image, const std::string& path);
/// Reads a PNG/JPEG: 8-bit gray, 8-bit colour (as RGB) or 16-bit (as depth in mm).
/// Returns "" or an error naming the file.
std::string read_image_file(const std::string& path, Image& out);

}  // namespace affordflow
