// FeatureVector: a named descriptor of one tool-pose (e.g. OMS-EGI BALAN, 296 values).
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace affordflow {

struct FeatureVector {
  std::string descriptor;  ///< e.g. "omsegi:BALAN", "shape2d"
  std::vector<float> values;
  std::shared_ptr<const std::vector<std::string>> names;  ///< optional, one per value
};

}  // namespace affordflow
