// Trained affordance models as files: a model directory holds model.json (the manifest) and one
// NumPy .npy file per array, so a model trained once is used later (prediction, action choice)
// and can be read without affordflow. The format is versioned and documented in
// nodes/learning/README.md#model-files; loading checks the version, every array's size and
// checksum and every dimension against the manifest, and prediction checks the input's feature
// layout against the model's.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "affordflow/types/affordance_dataset.h"
#include "learning/architectures.h"

namespace affordflow::learning {

inline constexpr const char* kModelFormat = "affordflow-affordance-model";
inline constexpr int kModelFormatVersion = 1;

/// What a model knows about its inputs, outputs and origin.
struct ModelInfo {
  std::string architecture;  ///< "som-grnn", "multi-model", "effect-categories"
  std::string preset;        ///< the dataset preset it reads, e.g. "BALAN", "BALAN_CANON"
  int feature_dim = 0;
  std::string action = "drag";
  std::vector<double> action_values;  ///< one predicted effect per value
  std::string action_unit;            ///< of the action values ("deg" for drag directions)
  std::string effect_unit = "m";
  std::vector<TrialInfo> tool_poses;  ///< the tool-poses it was trained on (trial unused)
  // Provenance.
  std::string dataset_fingerprint;  ///< crc32 of the training rows (features, effects, grasps)
  size_t trials = 0;
  uint64_t seed = 0;
  std::map<std::string, std::string> parameters;  ///< the configuration, as text
  std::string software;                           ///< "affordflow X.Y.Z"
};

class AffordanceModel {
 public:
  AffordanceModel(ModelInfo info, SomGrnnModel model);
  AffordanceModel(ModelInfo info, MultiModel model);
  AffordanceModel(ModelInfo info, EffectCategoriesModel model);

  const ModelInfo& info() const { return info_; }
  /// The FeatureVector descriptor the model reads ("omsegi:BALAN", "omsegi:BALAN:canonical").
  std::string descriptor() const;
  /// "" when a feature vector of `descriptor` with `dim` values is the model's input, else why not.
  std::string check_input(const std::string& descriptor, size_t dim) const;

  /// One predicted affordance vector (effect of each action value, effect_unit) per row of
  /// `features` (n x feature_dim; throws std::invalid_argument for another width or non-finite
  /// values). The canonical multi-model also needs each row's grasp (`grasps`, phi and delta).
  Eigen::MatrixXd predict(const Eigen::MatrixXd& features,
                          const std::vector<TrialInfo>& grasps = {}) const;

  const SomGrnnModel* som_grnn() const { return std::get_if<SomGrnnModel>(&model_); }
  const MultiModel* multi_model() const { return std::get_if<MultiModel>(&model_); }
  const EffectCategoriesModel* effect_categories() const {
    return std::get_if<EffectCategoriesModel>(&model_);
  }

 private:
  ModelInfo info_;
  std::variant<SomGrnnModel, MultiModel, EffectCategoriesModel> model_;
};

/// Writes model.json and the arrays into `dir` (created; existing model files replaced). "" or
/// an error naming the path.
std::string save_model(const AffordanceModel& model, const std::string& dir);

struct ModelLoadResult {
  std::shared_ptr<const AffordanceModel> model;
  std::string error;  ///< "" on success; else names the file and the field
};
ModelLoadResult load_model(const std::string& dir);

/// The dataset preset of a FeatureVector descriptor: "omsegi:BALAN" -> "BALAN",
/// "omsegi:BALAN:canonical" -> "BALAN_CANON", "omsegi:D2N3" -> "D2N3", "shape2d" -> "SHAPE2D".
std::string preset_of_descriptor(const std::string& descriptor);

/// crc32 of a dataset's rows as a model reads them (preset features, effects, grasps), as
/// "crc32:XXXXXXXX".
std::string dataset_fingerprint(const AffordanceDataset& dataset, const std::string& preset);

}  // namespace affordflow::learning
