// GRNN (generalized regression neural network, Specht 1991): Nadaraya-Watson kernel regression
// with one Gaussian width sigma, and the recursive line search of sigma by k-fold
// cross-validation the thesis uses (6.4.2.b, footnote: evaluate equally spaced values, then
// values at smaller distances around the best one, until the improvement between consecutive
// iterations is under a threshold).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "learning/random.h"

namespace affordflow::learning {

/// y(q) = sum_i y_i exp(-|q - x_i|^2 / (2 sigma^2)) / sum_i exp(-|q - x_i|^2 / (2 sigma^2)).
/// The exponents are shifted by the smallest |q - x_i|^2 before exponentiation (the ratio is
/// unchanged), so a query far from every input gets its nearest inputs' mean instead of 0 / 0.
class Grnn {
 public:
  Grnn() = default;
  /// inputs: n x p, targets: n x q (n >= 1), sigma > 0; throws std::invalid_argument otherwise.
  Grnn(Eigen::MatrixXd inputs, Eigen::MatrixXd targets, double sigma);

  /// One prediction (row) per query row.
  Eigen::MatrixXd predict(const Eigen::MatrixXd& queries) const;
  Eigen::VectorXd predict_one(const Eigen::VectorXd& query) const;

  double sigma() const { return sigma_; }
  const Eigen::MatrixXd& inputs() const { return inputs_; }
  const Eigen::MatrixXd& targets() const { return targets_; }

 private:
  Eigen::MatrixXd inputs_;
  Eigen::MatrixXd targets_;
  double sigma_ = 1.0;
};

struct LineSearchOptions {
  int points = 10;          ///< equally spaced values per iteration (>= 3)
  double tolerance = 1e-3;  ///< stop when the best value improves by less than this fraction
  int max_iterations = 10;  ///< iterations including the first, coarse one
};

struct LineSearchResult {
  double best_x = 0.0;
  double best_value = 0.0;
  int iterations = 0;
  std::vector<std::pair<double, double>> evaluations;  ///< (x, f(x)) in evaluation order
};

/// Minimises f over [lo, hi] (lo < hi, lo > 0 is kept: the search never leaves (0, inf)):
/// evaluates `points` equally spaced values, then `points` values spanning one former grid step
/// on each side of the best, and so on, until the relative improvement of the best value over
/// one iteration is below `tolerance` or max_iterations is reached.
LineSearchResult recursive_line_search(const std::function<double(double)>& f, double lo, double hi,
                                       const LineSearchOptions& options);

/// Fold (0 .. folds-1) of each of n samples: a seeded permutation dealt round-robin, so fold
/// sizes differ by at most one. folds is clipped to [1, n].
std::vector<int> kfold_assignment(size_t n, int folds, Rng& rng);

/// Cross-validated error of a GRNN with width sigma: every sample is predicted by the model of
/// the other folds; the error is the mean absolute difference over all samples and outputs.
/// With one fold the training error is returned.
double grnn_cv_error(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& targets, double sigma,
                     const std::vector<int>& fold_of);

struct SigmaSearchOptions {
  int folds = 5;
  /// Search range; 0 = from the data: s = root-mean-square distance of the inputs to their mean,
  /// range [s / 50, 2 s] (s = 1 when every input is the same).
  double sigma_min = 0.0;
  double sigma_max = 0.0;
  LineSearchOptions search;
  uint64_t seed = 1;
};

struct SigmaSearchResult {
  double sigma = 1.0;
  double cv_error = 0.0;
  LineSearchResult search;
};

/// The sigma with the lowest k-fold cross-validated error (recursive line search).
SigmaSearchResult select_grnn_sigma(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& targets,
                                    const SigmaSearchOptions& options);

/// select_grnn_sigma, then a GRNN on all the data with that sigma.
Grnn fit_grnn(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& targets,
              const SigmaSearchOptions& options, SigmaSearchResult* report = nullptr);

}  // namespace affordflow::learning
