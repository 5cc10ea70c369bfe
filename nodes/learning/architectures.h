// The thesis's three affordance-learning architectures (thesis 6.2-6.4) as models trained on
// the rows of a dataset. Every model predicts an affordance vector (one effect per action,
// metres) from a tool-pose's feature vector, and can produce its own no-learning baseline: the
// same unsupervised stages with the pairing between tool-poses and effects broken.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "affordflow/types/affordance_dataset.h"
#include "learning/grnn.h"
#include "learning/kmeans.h"
#include "learning/som.h"
#include "learning/svm.h"

namespace affordflow::learning {

/// The training rows of one split.
struct TrainingData {
  Eigen::MatrixXd features;  ///< n x S, one tool-pose feature vector per trial
  Eigen::MatrixXd effects;   ///< n x K affordance vectors, metres
  std::vector<TrialInfo> info;
  Eigen::MatrixXd augmented;          ///< extra feature rows (tool-pose SOM only); 0 rows when none
  std::vector<double> action_values;  ///< K values (drag: theta, degrees)
};

// ---- 3.1 Effect categories: K-means over affordance vectors + one-vs-all SVMs ----------------

struct EffectCategoriesOptions {
  int k_min = 2;
  /// 0 = the thesis's tool-poses / 2, capped at 12 to bound the sweep.
  int k_max = 0;
  KMeansOptions kmeans;
  SvmGridOptions svm;
};

class EffectCategoriesModel {
 public:
  /// K sweep by Davies-Bouldin over the training affordance vectors; the clusters are the
  /// categories and their centroids the prototype affordance vectors; SVMs map z-scored features
  /// to categories.
  static EffectCategoriesModel train(const TrainingData& data,
                                     const EffectCategoriesOptions& options, uint64_t seed);
  /// Same categories, SVMs trained on labels shuffled across the training samples.
  EffectCategoriesModel with_shuffled_labels(uint64_t seed) const;

  std::vector<int> predict_category(const Eigen::MatrixXd& features) const;
  /// The centroid of each row's predicted category.
  Eigen::MatrixXd predict(const Eigen::MatrixXd& features) const;
  /// The category an observed affordance vector belongs to (nearest centroid).
  std::vector<int> categories_of(const Eigen::MatrixXd& effects) const;

  int categories() const { return static_cast<int>(centroids_.rows()); }
  const Eigen::MatrixXd& centroids() const { return centroids_; }
  /// The K sweep of training (empty for a model made from parts).
  const KSweepResult& sweep() const { return *sweep_; }

  /// What prediction needs (model files): the categories' centroids, the feature scaler and the
  /// SVMs.
  struct Parts {
    Eigen::MatrixXd centroids;  ///< categories x actions
    Eigen::RowVectorXd mean, scale;
    OneVsAllSvm::Saved svm;
  };
  Parts parts() const;
  /// Predicts exactly as the model whose parts() these are; throws std::invalid_argument for
  /// inconsistent parts.
  static EffectCategoriesModel from_parts(const Parts& parts);
  const SvmGridReport& svm_report() const { return svm_report_; }

 private:
  Eigen::MatrixXd normalise(const Eigen::MatrixXd& features) const;
  std::shared_ptr<const KSweepResult> sweep_;
  Eigen::MatrixXd centroids_;
  std::vector<int> labels_;
  Eigen::MatrixXd train_normalised_;
  Eigen::RowVectorXd mean_;
  Eigen::RowVectorXd scale_;
  EffectCategoriesOptions options_;
  OneVsAllSvm svm_;
  SvmGridReport svm_report_;
};

// ---- 3.2 Multi-model: SOM + K-means tool-pose categories, one GRNN per category --------------

enum class MultiModelVariant {
  kOriented,   ///< features of the oriented model; each category's GRNN maps theta -> effect
  kCanonical,  ///< canonical features; GRNNs map (theta, phi, delta) -> effect
};

struct MultiModelOptions {
  MultiModelVariant variant = MultiModelVariant::kOriented;
  /// The parallel SOMs' size (the thesis gives none for 6.3; graphs/experiments/multi_model.yaml
  /// uses 8 x 10).
  SomShape som{15, 20, Lattice::kHexagonal};
  SomTrainOptions som_training;
  int k_min = 2;
  int k_max = 12;
  double balance_weight = 2.0;  ///< the thesis's weight of b in Q = DB + 2 b
  KMeansOptions kmeans;
  SigmaSearchOptions sigma;
};

class MultiModel {
 public:
  static MultiModel train(const TrainingData& data, const MultiModelOptions& options,
                          uint64_t seed);
  /// Same SOM and categories, each GRNN trained on the data of randomly reassigned tool-poses
  /// (the category indices of the training samples shuffled).
  MultiModel with_shuffled_categories(uint64_t seed) const;

  /// info supplies the grasp (phi, delta) of each row for the canonical variant.
  Eigen::MatrixXd predict(const Eigen::MatrixXd& features,
                          const std::vector<TrialInfo>& info) const;
  std::vector<int> categories_of(const Eigen::MatrixXd& features) const;

  int categories() const { return static_cast<int>(models_.size()); }
  const Som& som() const { return *som_; }
  MultiModelVariant variant() const { return options_.variant; }

  /// What prediction needs (model files): the SOM, the category of each unit, one GRNN per
  /// category (none: the category had no training sample, it predicts `fallback`).
  struct Parts {
    MultiModelVariant variant = MultiModelVariant::kOriented;
    Som som;
    std::vector<int> unit_category;
    std::vector<double> action_values;
    Eigen::RowVectorXd input_scale;
    std::vector<std::shared_ptr<const Grnn>> grnns;
    Eigen::RowVectorXd fallback;
    double quality = 0.0;
  };
  Parts parts() const;
  /// Predicts exactly as the model whose parts() these are; throws std::invalid_argument for
  /// inconsistent parts.
  static MultiModel from_parts(Parts parts);
  const std::vector<int>& unit_category() const { return unit_category_; }
  double quality() const { return quality_; }

 private:
  void fit_category_models(const std::vector<int>& sample_category, uint64_t seed);
  Eigen::MatrixXd inputs_for(const std::vector<TrialInfo>& info, size_t row) const;

  MultiModelOptions options_;
  std::shared_ptr<const Som> som_;
  std::vector<int> unit_category_;
  double quality_ = 0.0;
  std::vector<double> action_values_;
  Eigen::RowVectorXd input_scale_;  ///< theta (, phi, delta) scales
  std::shared_ptr<const TrainingData> data_;
  std::vector<int> sample_category_;
  std::vector<std::shared_ptr<const Grnn>> models_;  ///< null: no training data, use fallback
  Eigen::RowVectorXd fallback_;                      ///< mean training affordance vector
};

// ---- 3.3 Parallel SOMs + GRNN ----------------------------------------------------------------

struct SomGrnnOptions {
  SomShape tool_pose_som{15, 20, Lattice::kHexagonal};
  SomShape affordance_som{15, 20, Lattice::kHexagonal};
  SomTrainOptions som_training;  ///< both SOMs (the seed is derived per SOM)
  SigmaSearchOptions sigma;      ///< 5-fold CV by default, as in the thesis
  bool use_augmentation = true;  ///< add TrainingData::augmented to the tool-pose SOM's data
};

class SomGrnnModel {
 public:
  /// Tool-pose SOM on the features (+ augmentation), affordance SOM on the affordance vectors,
  /// GRNN from the BMU coordinates of each trial's features to those of its affordance vector.
  /// Throws std::invalid_argument when a SOM would get fewer samples than it has units.
  static SomGrnnModel train(const TrainingData& data, const SomGrnnOptions& options, uint64_t seed);
  /// Same SOMs, GRNN trained after shuffling the pairing of X_SOM and Y_SOM.
  SomGrnnModel with_shuffled_pairing(uint64_t seed) const;

  /// features -> tool-pose BMU coordinates -> GRNN -> prototype of the affordance unit nearest
  /// to the predicted coordinates.
  Eigen::MatrixXd predict(const Eigen::MatrixXd& features) const;
  /// The GRNN output (affordance-lattice coordinates) of each row.
  Eigen::MatrixX2d predict_coordinates(const Eigen::MatrixXd& features) const;

  const Som& tool_pose_som() const { return *tool_pose_som_; }
  const Som& affordance_som() const { return *affordance_som_; }
  const Grnn& grnn() const { return grnn_; }
  const SigmaSearchResult& sigma_search() const { return sigma_search_; }
  const Eigen::MatrixX2d& x_som() const { return x_som_; }
  const Eigen::MatrixX2d& y_som() const { return y_som_; }

  /// A model from saved parts (model files): the GRNN maps x_som to y_som with width sigma, and
  /// predictions equal those of the model the parts came from. Throws std::invalid_argument for
  /// inconsistent parts.
  static SomGrnnModel from_parts(Som tool_pose_som, Som affordance_som, Eigen::MatrixX2d x_som,
                                 Eigen::MatrixX2d y_som, double sigma);

 private:
  SomGrnnOptions options_;
  std::shared_ptr<const Som> tool_pose_som_;
  std::shared_ptr<const Som> affordance_som_;
  Eigen::MatrixX2d x_som_;
  Eigen::MatrixX2d y_som_;
  Grnn grnn_;
  SigmaSearchResult sigma_search_;
};

}  // namespace affordflow::learning
