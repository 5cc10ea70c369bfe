#include "features/feature_scaler.h"

#include <cmath>

namespace affordflow {

bool parse_scale_by(const std::string& name, ScaleBy* out) {
  if (name == "std") {
    *out = ScaleBy::kStd;
    return true;
  }
  if (name == "variance") {
    *out = ScaleBy::kVariance;
    return true;
  }
  return false;
}

ScalerFit fit_feature_scaler(const std::vector<const std::vector<float>*>& training, ScaleBy by) {
  ScalerFit fit;
  fit.scaler.by = by;
  if (training.empty()) {
    fit.error = "no training vectors to fit the feature scaler on";
    return fit;
  }
  const size_t length = training.front()->size();
  for (size_t i = 0; i < training.size(); ++i) {
    const std::vector<float>& x = *training[i];
    if (x.size() != length) {
      fit.error = "training vector " + std::to_string(i) + " has " + std::to_string(x.size()) +
                  " values; the first has " + std::to_string(length);
      return fit;
    }
    for (size_t j = 0; j < length; ++j) {
      if (!std::isfinite(x[j])) {
        fit.error = "training vector " + std::to_string(i) + " has a non-finite value at " +
                    std::to_string(j);
        return fit;
      }
    }
  }
  const double n = static_cast<double>(training.size());
  std::vector<double> mean(length, 0.0), spread(length, 0.0);
  for (const auto* x : training)
    for (size_t j = 0; j < length; ++j) mean[j] += (*x)[j];
  for (double& m : mean) m /= n;
  for (const auto* x : training) {  // two passes: no cancellation
    for (size_t j = 0; j < length; ++j) {
      const double d = (*x)[j] - mean[j];
      spread[j] += d * d;
    }
  }
  for (size_t j = 0; j < length; ++j) {
    const double variance = spread[j] / n;
    const double s = by == ScaleBy::kStd ? std::sqrt(variance) : variance;
    spread[j] = s > 0.0 && std::isfinite(s) ? s : 1.0;
  }
  fit.scaler.mean = std::move(mean);
  fit.scaler.scale = std::move(spread);
  fit.scaler.samples = training.size();
  return fit;
}

std::vector<float> apply_feature_scaler(const FeatureScaler& scaler, const std::vector<float>& x,
                                        std::string* error) {
  if (x.size() != scaler.mean.size()) {
    *error = "vector has " + std::to_string(x.size()) + " values; the scaler was fitted on " +
             std::to_string(scaler.mean.size());
    return {};
  }
  std::vector<float> out(x.size());
  for (size_t j = 0; j < x.size(); ++j) {
    const double v = (x[j] - scaler.mean[j]) / scaler.scale[j];
    if (!std::isfinite(v) || !std::isfinite(static_cast<float>(v))) {
      *error = "value " + std::to_string(j) + " is not finite (input " + std::to_string(x[j]) + ")";
      return {};
    }
    out[j] = static_cast<float>(v);
  }
  error->clear();
  return out;
}

}  // namespace affordflow
