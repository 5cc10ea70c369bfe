// Per-feature standardisation by training-set statistics (thesis 5.2: "normalized by
// subtracting the corresponding training data mean and dividing by the training data
// variance"). Fitted on training vectors only, then applied unchanged to any vector, so test
// data never influences the statistics.
//
// scaled_i = (x_i - mean_i) / scale_i, with mean_i the training mean and scale_i
//   - kStd (default): the population standard deviation sqrt(sum (x - mean)^2 / n), the usual
//     z-score (scikit-learn's StandardScaler), so every scaled training feature has variance 1;
//   - kVariance: the population variance, as the thesis's text says (features then do not share
//     one range: a feature with variance v ends with variance 1 / v).
// A feature with zero spread on the training set gets scale 1 (it becomes x - mean), never a
// division by zero. Statistics in double precision.
#pragma once

#include <string>
#include <vector>

namespace affordflow {

enum class ScaleBy { kStd, kVariance };

/// "std" / "variance"; false for an unknown name.
bool parse_scale_by(const std::string& name, ScaleBy* out);

struct FeatureScaler {
  ScaleBy by = ScaleBy::kStd;
  std::vector<double> mean;   ///< per feature
  std::vector<double> scale;  ///< per feature, > 0
  size_t samples = 0;         ///< training vectors fitted on
};

struct ScalerFit {
  FeatureScaler scaler;
  std::string error;  ///< "" on success
};

/// Fits on training vectors of one length. No vectors, unequal lengths, or a non-finite value
/// are errors (naming the vector and the feature).
ScalerFit fit_feature_scaler(const std::vector<const std::vector<float>*>& training, ScaleBy by);

/// (x - mean) / scale; "" or an error (length mismatch, non-finite value) in *error.
std::vector<float> apply_feature_scaler(const FeatureScaler& scaler, const std::vector<float>& x,
                                        std::string* error);

}  // namespace affordflow
