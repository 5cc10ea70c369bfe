#include "learning/architectures.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "learning/dataset_io.h"
#include "learning/random.h"
#include "learning/som_kmeans.h"

namespace affordflow::learning {
namespace {

void check_training(const TrainingData& data, const char* who) {
  const Eigen::Index n = data.features.rows();
  if (n < 2) {
    throw std::invalid_argument(std::string(who) + ": needs at least 2 training trials, got " +
                                std::to_string(n));
  }
  if (data.effects.rows() != n || static_cast<Eigen::Index>(data.info.size()) != n) {
    throw std::invalid_argument(std::string(who) +
                                ": features, effects and trial info differ "
                                "in length");
  }
  if (static_cast<Eigen::Index>(data.action_values.size()) != data.effects.cols()) {
    throw std::invalid_argument(std::string(who) + ": one action value per effect column needed");
  }
}

std::string shape_text(const SomShape& s) {
  return std::to_string(s.rows) + " x " + std::to_string(s.cols);
}

void check_som_size(const char* which, const SomShape& shape, Eigen::Index samples) {
  if (samples < shape.units()) {
    throw std::invalid_argument(std::string(which) + " has " + std::to_string(shape.units()) +
                                " units (" + shape_text(shape) + ") but only " +
                                std::to_string(samples) +
                                " training samples: fewer samples than SOM units; use a smaller "
                                "map or more data");
  }
}

double std_or_one(const Eigen::VectorXd& v) {
  if (v.size() < 2) return 1.0;
  const double mean = v.mean();
  const double s = std::sqrt((v.array() - mean).square().sum() / static_cast<double>(v.size() - 1));
  return s > 1e-12 ? s : 1.0;
}

}  // namespace

// ---- effect categories ----------------------------------------------------------------------

EffectCategoriesModel EffectCategoriesModel::train(const TrainingData& data,
                                                   const EffectCategoriesOptions& options,
                                                   uint64_t seed) {
  check_training(data, "effect categories");
  EffectCategoriesModel m;
  m.options_ = options;
  const int tool_poses = static_cast<int>(count_tool_poses(data.info));
  const int k_max = options.k_max > 0 ? options.k_max : std::min(12, std::max(2, tool_poses / 2));
  Rng rng(derive_seed(seed, {0xEC, 1}));
  m.sweep_ = std::make_shared<const KSweepResult>(
      kmeans_sweep(data.effects, options.k_min, k_max, options.kmeans, rng));
  const KSweepEntry& best = m.sweep_->best_entry();
  m.centroids_ = best.result.centroids;
  m.labels_ = best.result.labels;

  m.mean_ = data.features.colwise().mean();
  m.scale_.resize(data.features.cols());
  for (Eigen::Index c = 0; c < data.features.cols(); ++c) {
    m.scale_(c) = std_or_one(data.features.col(c));
  }
  m.train_normalised_ = m.normalise(data.features);
  SvmGridOptions grid = options.svm;
  grid.seed = derive_seed(seed, {0xEC, 2});
  m.svm_ = OneVsAllSvm::train_with_grid_search(m.train_normalised_, m.labels_, m.categories(), grid,
                                               &m.svm_report_);
  return m;
}

EffectCategoriesModel EffectCategoriesModel::with_shuffled_labels(uint64_t seed) const {
  EffectCategoriesModel m = *this;
  Rng rng(derive_seed(seed, {0xEC, 3}));
  shuffle_in_place(m.labels_, rng);
  SvmGridOptions grid = options_.svm;
  grid.seed = derive_seed(seed, {0xEC, 4});
  m.svm_ = OneVsAllSvm::train_with_grid_search(m.train_normalised_, m.labels_, m.categories(), grid,
                                               &m.svm_report_);
  return m;
}

Eigen::MatrixXd EffectCategoriesModel::normalise(const Eigen::MatrixXd& features) const {
  if (features.cols() != mean_.size()) {
    throw std::invalid_argument("effect categories: features have " +
                                std::to_string(features.cols()) + " values, the model " +
                                std::to_string(mean_.size()));
  }
  return ((features.rowwise() - mean_).array().rowwise() / scale_.array()).matrix();
}

std::vector<int> EffectCategoriesModel::predict_category(const Eigen::MatrixXd& features) const {
  return svm_.predict(normalise(features));
}

Eigen::MatrixXd EffectCategoriesModel::predict(const Eigen::MatrixXd& features) const {
  const std::vector<int> cat = predict_category(features);
  Eigen::MatrixXd out(features.rows(), centroids_.cols());
  for (Eigen::Index i = 0; i < features.rows(); ++i) out.row(i) = centroids_.row(cat[i]);
  return out;
}

EffectCategoriesModel::Parts EffectCategoriesModel::parts() const {
  return {centroids_, mean_, scale_, svm_.save()};
}

EffectCategoriesModel EffectCategoriesModel::from_parts(const Parts& p) {
  if (p.centroids.rows() < 1 || p.centroids.cols() < 1)
    throw std::invalid_argument("effect categories: no centroids");
  if (p.mean.size() < 1 || p.mean.size() != p.scale.size())
    throw std::invalid_argument("effect categories: the scaler's mean has " +
                                std::to_string(p.mean.size()) + " values, its scale " +
                                std::to_string(p.scale.size()));
  if ((p.scale.array() <= 0.0).any())
    throw std::invalid_argument("effect categories: feature scales must be > 0");
  if (p.svm.classes != p.centroids.rows())
    throw std::invalid_argument("effect categories: " + std::to_string(p.centroids.rows()) +
                                " categories, but SVMs for " + std::to_string(p.svm.classes));
  EffectCategoriesModel m;
  m.sweep_ = std::make_shared<const KSweepResult>();
  m.centroids_ = p.centroids;
  m.mean_ = p.mean;
  m.scale_ = p.scale;
  m.svm_ = OneVsAllSvm::load(p.svm);
  m.svm_report_.c = p.svm.c;
  m.svm_report_.gamma = p.svm.gamma;
  return m;
}

std::vector<int> EffectCategoriesModel::categories_of(const Eigen::MatrixXd& effects) const {
  std::vector<int> out(effects.rows());
  for (Eigen::Index i = 0; i < effects.rows(); ++i) {
    out[i] = nearest_centroid(centroids_, effects.row(i).transpose());
  }
  return out;
}

// ---- multi-model ----------------------------------------------------------------------------

MultiModel MultiModel::train(const TrainingData& data, const MultiModelOptions& options,
                             uint64_t seed) {
  check_training(data, "multi-model");
  check_som_size("multi-model: the tool-pose SOM", options.som, data.features.rows());
  MultiModel m;
  m.options_ = options;
  m.data_ = std::make_shared<const TrainingData>(data);
  m.action_values_ = data.action_values;
  SomTrainOptions so = options.som_training;
  so.seed = derive_seed(seed, {0x33, 1});
  m.som_ = std::make_shared<const Som>(train_som(data.features, options.som, so).som);
  const std::vector<int> bmus = m.som_->bmus(data.features, so.threads);
  Rng rng(derive_seed(seed, {0x33, 2}));
  const SomKMeansResult clusters = som_kmeans(*m.som_, bmus, options.k_min, options.k_max,
                                              options.balance_weight, options.kmeans, rng);
  m.unit_category_ = clusters.best_entry().unit_cluster;
  m.quality_ = clusters.best_entry().quality;

  Eigen::VectorXd theta = Eigen::Map<const Eigen::VectorXd>(
      data.action_values.data(), static_cast<Eigen::Index>(data.action_values.size()));
  Eigen::VectorXd phi(data.info.size());
  Eigen::VectorXd delta(data.info.size());
  for (size_t i = 0; i < data.info.size(); ++i) {
    phi(static_cast<Eigen::Index>(i)) = data.info[i].phi_deg;
    delta(static_cast<Eigen::Index>(i)) = data.info[i].delta_cm;
  }
  if (options.variant == MultiModelVariant::kOriented) {
    m.input_scale_ = Eigen::RowVectorXd::Constant(1, std_or_one(theta));
  } else {
    m.input_scale_.resize(3);
    m.input_scale_ << std_or_one(theta), std_or_one(phi), std_or_one(delta);
  }
  m.fallback_ = data.effects.colwise().mean();
  std::vector<int> sample_category(bmus.size());
  for (size_t i = 0; i < bmus.size(); ++i) sample_category[i] = m.unit_category_[bmus[i]];
  m.fit_category_models(sample_category, derive_seed(seed, {0x33, 3}));
  return m;
}

Eigen::MatrixXd MultiModel::inputs_for(const std::vector<TrialInfo>& info, size_t row) const {
  const auto k = static_cast<Eigen::Index>(action_values_.size());
  Eigen::MatrixXd in(k, input_scale_.size());
  for (Eigen::Index a = 0; a < k; ++a) {
    in(a, 0) = action_values_[a] / input_scale_(0);
    if (options_.variant == MultiModelVariant::kCanonical) {
      in(a, 1) = info[row].phi_deg / input_scale_(1);
      in(a, 2) = info[row].delta_cm / input_scale_(2);
    }
  }
  return in;
}

void MultiModel::fit_category_models(const std::vector<int>& sample_category, uint64_t seed) {
  sample_category_ = sample_category;
  const int categories = unit_category_.empty()
                             ? 0
                             : *std::max_element(unit_category_.begin(), unit_category_.end()) + 1;
  models_.assign(categories, nullptr);
  const auto k = static_cast<Eigen::Index>(action_values_.size());
  for (int c = 0; c < categories; ++c) {
    std::vector<size_t> rows;
    for (size_t i = 0; i < sample_category.size(); ++i)
      if (sample_category[i] == c) rows.push_back(i);
    if (rows.empty()) continue;
    Eigen::MatrixXd inputs(static_cast<Eigen::Index>(rows.size()) * k, input_scale_.size());
    Eigen::MatrixXd targets(inputs.rows(), 1);
    Eigen::Index r = 0;
    for (size_t i : rows) {
      inputs.middleRows(r, k) = inputs_for(data_->info, i);
      targets.middleRows(r, k) = data_->effects.row(static_cast<Eigen::Index>(i)).transpose();
      r += k;
    }
    SigmaSearchOptions so = options_.sigma;
    so.seed = derive_seed(seed, {static_cast<uint64_t>(c)});
    models_[c] = std::make_shared<const Grnn>(fit_grnn(inputs, targets, so));
  }
}

MultiModel MultiModel::with_shuffled_categories(uint64_t seed) const {
  MultiModel m = *this;
  std::vector<int> shuffled = sample_category_;
  Rng rng(derive_seed(seed, {0x33, 4}));
  shuffle_in_place(shuffled, rng);
  m.fit_category_models(shuffled, derive_seed(seed, {0x33, 5}));
  return m;
}

std::vector<int> MultiModel::categories_of(const Eigen::MatrixXd& features) const {
  std::vector<int> out;
  for (int b : som_->bmus(features)) out.push_back(unit_category_[b]);
  return out;
}

Eigen::MatrixXd MultiModel::predict(const Eigen::MatrixXd& features,
                                    const std::vector<TrialInfo>& info) const {
  if (static_cast<Eigen::Index>(info.size()) != features.rows()) {
    throw std::invalid_argument("multi-model: one TrialInfo per feature row needed");
  }
  const std::vector<int> cat = categories_of(features);
  Eigen::MatrixXd out(features.rows(), static_cast<Eigen::Index>(action_values_.size()));
  for (Eigen::Index i = 0; i < features.rows(); ++i) {
    const auto& model = models_[cat[i]];
    if (!model) {
      out.row(i) = fallback_;
      continue;
    }
    out.row(i) = model->predict(inputs_for(info, static_cast<size_t>(i))).col(0).transpose();
  }
  return out;
}

// ---- parallel SOMs + GRNN -------------------------------------------------------------------

SomGrnnModel SomGrnnModel::train(const TrainingData& data, const SomGrnnOptions& options,
                                 uint64_t seed) {
  check_training(data, "som-grnn");
  const bool augment = options.use_augmentation && data.augmented.rows() > 0;
  if (augment && data.augmented.cols() != data.features.cols()) {
    throw std::invalid_argument("som-grnn: augmented features have " +
                                std::to_string(data.augmented.cols()) + " values, the trials " +
                                std::to_string(data.features.cols()));
  }
  Eigen::MatrixXd tool_pose_samples;
  if (augment) {
    tool_pose_samples.resize(data.features.rows() + data.augmented.rows(), data.features.cols());
    tool_pose_samples << data.features, data.augmented;
  }
  const Eigen::MatrixXd& tp = augment ? tool_pose_samples : data.features;
  check_som_size("som-grnn: the tool-pose SOM", options.tool_pose_som, tp.rows());
  check_som_size("som-grnn: the affordance SOM", options.affordance_som, data.effects.rows());

  SomGrnnModel m;
  m.options_ = options;
  SomTrainOptions so = options.som_training;
  so.seed = derive_seed(seed, {0x55, 1});
  m.tool_pose_som_ = std::make_shared<const Som>(train_som(tp, options.tool_pose_som, so).som);
  so.seed = derive_seed(seed, {0x55, 2});
  m.affordance_som_ =
      std::make_shared<const Som>(train_som(data.effects, options.affordance_som, so).som);
  m.x_som_ = m.tool_pose_som_->bmu_positions(data.features, so.threads);
  m.y_som_ = m.affordance_som_->bmu_positions(data.effects, so.threads);
  SigmaSearchOptions sigma = options.sigma;
  sigma.seed = derive_seed(seed, {0x55, 3});
  m.grnn_ = fit_grnn(m.x_som_, m.y_som_, sigma, &m.sigma_search_);
  return m;
}

SomGrnnModel SomGrnnModel::with_shuffled_pairing(uint64_t seed) const {
  SomGrnnModel m = *this;
  Rng rng(derive_seed(seed, {0x55, 4}));
  const std::vector<size_t> perm = random_permutation(static_cast<size_t>(y_som_.rows()), rng);
  for (Eigen::Index i = 0; i < y_som_.rows(); ++i) {
    m.y_som_.row(i) = y_som_.row(static_cast<Eigen::Index>(perm[i]));
  }
  SigmaSearchOptions sigma = options_.sigma;
  sigma.seed = derive_seed(seed, {0x55, 5});
  m.grnn_ = fit_grnn(m.x_som_, m.y_som_, sigma, &m.sigma_search_);
  return m;
}

Eigen::MatrixX2d SomGrnnModel::predict_coordinates(const Eigen::MatrixXd& features) const {
  return grnn_.predict(tool_pose_som_->bmu_positions(features));
}

Eigen::MatrixXd SomGrnnModel::predict(const Eigen::MatrixXd& features) const {
  const Eigen::MatrixX2d coords = predict_coordinates(features);
  Eigen::MatrixXd out(features.rows(), affordance_som_->dim());
  for (Eigen::Index i = 0; i < features.rows(); ++i) {
    const int unit = affordance_som_->nearest_unit(coords.row(i).transpose());
    out.row(i) = affordance_som_->prototypes().row(unit);
  }
  return out;
}

// ---- parts, for model files ------------------------------------------------------------------

SomGrnnModel SomGrnnModel::from_parts(Som tool_pose_som, Som affordance_som, Eigen::MatrixX2d x_som,
                                      Eigen::MatrixX2d y_som, double sigma) {
  if (x_som.rows() != y_som.rows() || x_som.rows() == 0)
    throw std::invalid_argument("som-grnn: " + std::to_string(x_som.rows()) + " GRNN inputs but " +
                                std::to_string(y_som.rows()) + " targets");
  if (!(sigma > 0.0) || !std::isfinite(sigma))
    throw std::invalid_argument("som-grnn: GRNN sigma " + std::to_string(sigma));
  SomGrnnModel m;
  m.options_.tool_pose_som = tool_pose_som.shape();
  m.options_.affordance_som = affordance_som.shape();
  m.tool_pose_som_ = std::make_shared<const Som>(std::move(tool_pose_som));
  m.affordance_som_ = std::make_shared<const Som>(std::move(affordance_som));
  m.x_som_ = std::move(x_som);
  m.y_som_ = std::move(y_som);
  m.grnn_ = Grnn(m.x_som_, m.y_som_, sigma);
  m.sigma_search_.sigma = sigma;
  return m;
}

MultiModel::Parts MultiModel::parts() const {
  Parts p;
  p.variant = options_.variant;
  p.som = *som_;
  p.unit_category = unit_category_;
  p.action_values = action_values_;
  p.input_scale = input_scale_;
  p.grnns = models_;
  p.fallback = fallback_;
  p.quality = quality_;
  return p;
}

MultiModel MultiModel::from_parts(Parts p) {
  const auto k = static_cast<Eigen::Index>(p.action_values.size());
  const Eigen::Index inputs = p.variant == MultiModelVariant::kCanonical ? 3 : 1;
  if (static_cast<int>(p.unit_category.size()) != p.som.units())
    throw std::invalid_argument("multi-model: " + std::to_string(p.unit_category.size()) +
                                " unit categories for " + std::to_string(p.som.units()) +
                                " SOM units");
  for (int c : p.unit_category)
    if (c < 0 || c >= static_cast<int>(p.grnns.size()))
      throw std::invalid_argument("multi-model: unit category " + std::to_string(c) + " of " +
                                  std::to_string(p.grnns.size()));
  if (p.input_scale.size() != inputs)
    throw std::invalid_argument("multi-model: " + std::to_string(p.input_scale.size()) +
                                " input scales, the variant needs " + std::to_string(inputs));
  if (p.fallback.size() != k)
    throw std::invalid_argument("multi-model: fallback of " + std::to_string(p.fallback.size()) +
                                " values for " + std::to_string(k) + " actions");
  for (const auto& g : p.grnns)
    if (g && (g->inputs().cols() != inputs || g->targets().cols() != 1))
      throw std::invalid_argument("multi-model: a category GRNN maps " +
                                  std::to_string(g->inputs().cols()) + " inputs to " +
                                  std::to_string(g->targets().cols()) + " outputs");
  MultiModel m;
  m.options_.variant = p.variant;
  m.options_.som = p.som.shape();
  m.som_ = std::make_shared<const Som>(std::move(p.som));
  m.unit_category_ = std::move(p.unit_category);
  m.quality_ = p.quality;
  m.action_values_ = std::move(p.action_values);
  m.input_scale_ = std::move(p.input_scale);
  m.models_ = std::move(p.grnns);
  m.fallback_ = std::move(p.fallback);
  return m;
}

}  // namespace affordflow::learning
