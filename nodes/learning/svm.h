// One-vs-all RBF support vector machines (OpenCV ml's C-SVC underneath) with a recursive grid
// search of (C, gamma) by stratified k-fold cross-validation (thesis 6.2.3). One binary SVM per
// class separates it from the rest; a sample goes to the class with the largest decision value.
// Inputs should be normalised (e.g. z-scores); the models keep no scaling of their own.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace affordflow::learning {

struct SvmGridOptions {
  /// The coarse grid, as exponents of 2.
  std::vector<double> log2_c = {-1, 1, 3, 5, 7, 9, 11};
  std::vector<double> log2_gamma = {-11, -9, -7, -5, -3, -1, 1};
  int folds = 3;        ///< stratified cross-validation folds
  int refinements = 1;  ///< times the grid is re-centred on the best cell with half the step
  uint64_t seed = 1;
};

struct SvmGridReport {
  double c = 1.0;
  double gamma = 1.0;
  double cv_accuracy = 0.0;  ///< fraction in [0, 1]
  int evaluated = 0;         ///< grid cells evaluated
};

class OneVsAllSvm {
 public:
  OneVsAllSvm();
  ~OneVsAllSvm();
  OneVsAllSvm(const OneVsAllSvm&);
  OneVsAllSvm& operator=(const OneVsAllSvm&);
  OneVsAllSvm(OneVsAllSvm&&) noexcept;
  OneVsAllSvm& operator=(OneVsAllSvm&&) noexcept;

  /// Trains `classes` binary SVMs on the rows of `samples` with labels in [0, classes). A class
  /// without samples never wins; with a single class present every prediction is that class.
  static OneVsAllSvm train(const Eigen::MatrixXd& samples, const std::vector<int>& labels,
                           int classes, double c, double gamma);

  /// Grid search of (C, gamma) maximising the cross-validated accuracy, then train() on all data.
  static OneVsAllSvm train_with_grid_search(const Eigen::MatrixXd& samples,
                                            const std::vector<int>& labels, int classes,
                                            const SvmGridOptions& options,
                                            SvmGridReport* report = nullptr);

  /// samples x classes decision values (larger = more that class; -inf for absent classes).
  Eigen::MatrixXd decision_values(const Eigen::MatrixXd& samples) const;
  std::vector<int> predict(const Eigen::MatrixXd& samples) const;

  int classes() const;
  double c() const;
  double gamma() const;

  /// A trained model as text: OpenCV's YAML of each class's binary SVM ("" for a class without
  /// samples) and what prediction needs besides. load() of it predicts exactly as this model.
  struct Saved {
    int classes = 0;
    double c = 1.0, gamma = 1.0;
    int constant_class = -1;   ///< >= 0: a single class was present, every prediction is it
    std::vector<double> sign;  ///< per class: turns OpenCV's raw output into "larger = class"
    std::vector<std::string> models;
  };
  Saved save() const;
  /// Throws std::invalid_argument for inconsistent fields or a text OpenCV cannot read.
  static OneVsAllSvm load(const Saved& saved);

  struct Impl;  ///< opaque (OpenCV models); shared by copies, never modified after training

 private:
  std::shared_ptr<const Impl> impl_;
};

/// Accuracy (fraction) of one-vs-all SVMs with (c, gamma) under stratified k-fold
/// cross-validation with seeded folds.
double svm_cv_accuracy(const Eigen::MatrixXd& samples, const std::vector<int>& labels, int classes,
                       double c, double gamma, int folds, uint64_t seed);

}  // namespace affordflow::learning
