#include "learning/grnn.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

namespace affordflow::learning {
namespace {

/// Squared distances between the rows of a (n x p) and b (m x p): n x m.
Eigen::MatrixXd pairwise_squared(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  Eigen::MatrixXd d(a.rows(), b.rows());
  for (Eigen::Index j = 0; j < b.rows(); ++j) {
    d.col(j) = (a.rowwise() - b.row(j)).rowwise().squaredNorm();
  }
  return d;
}

/// Nadaraya-Watson predictions from precomputed squared distances (queries x inputs).
Eigen::MatrixXd kernel_predict(const Eigen::MatrixXd& sq, const Eigen::MatrixXd& targets,
                               double sigma) {
  const double scale = -1.0 / (2.0 * sigma * sigma);
  const Eigen::VectorXd nearest = sq.rowwise().minCoeff();
  const Eigen::MatrixXd weights = ((sq.colwise() - nearest) * scale).array().exp().matrix();
  const Eigen::VectorXd total = weights.rowwise().sum();
  Eigen::MatrixXd out = weights * targets;
  out.array().colwise() /= total.array();
  return out;
}

/// Held-out predictions per fold with the distances computed once for all sigmas.
class CrossValidation {
 public:
  CrossValidation(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& targets,
                  const std::vector<int>& fold_of)
      : targets_(targets) {
    const int folds = fold_of.empty() ? 0 : *std::max_element(fold_of.begin(), fold_of.end()) + 1;
    for (int f = 0; f < folds; ++f) {
      Fold fold;
      std::vector<Eigen::Index> train;
      for (size_t i = 0; i < fold_of.size(); ++i) {
        if (fold_of[i] == f) {
          fold.test.push_back(static_cast<Eigen::Index>(i));
        } else {
          train.push_back(static_cast<Eigen::Index>(i));
        }
      }
      if (fold.test.empty()) continue;
      if (train.empty()) train = fold.test;  // one fold: training error
      fold.train_targets = targets(train, Eigen::all);
      fold.sq = pairwise_squared(inputs(fold.test, Eigen::all), inputs(train, Eigen::all));
      folds_.push_back(std::move(fold));
    }
  }

  double error(double sigma) const {
    double sum = 0.0;
    double count = 0.0;
    for (const Fold& fold : folds_) {
      const Eigen::MatrixXd pred = kernel_predict(fold.sq, fold.train_targets, sigma);
      sum += (pred - targets_(fold.test, Eigen::all)).cwiseAbs().sum();
      count += static_cast<double>(pred.size());
    }
    return count > 0.0 ? sum / count : 0.0;
  }

 private:
  struct Fold {
    std::vector<Eigen::Index> test;
    Eigen::MatrixXd train_targets;
    Eigen::MatrixXd sq;
  };
  const Eigen::MatrixXd& targets_;
  std::vector<Fold> folds_;
};

}  // namespace

Grnn::Grnn(Eigen::MatrixXd inputs, Eigen::MatrixXd targets, double sigma)
    : inputs_(std::move(inputs)), targets_(std::move(targets)), sigma_(sigma) {
  if (inputs_.rows() < 1 || inputs_.rows() != targets_.rows()) {
    throw std::invalid_argument("GRNN: needs at least one sample and as many targets as inputs (" +
                                std::to_string(inputs_.rows()) + " inputs, " +
                                std::to_string(targets_.rows()) + " targets)");
  }
  if (!(sigma_ > 0.0) || !std::isfinite(sigma_)) {
    throw std::invalid_argument("GRNN: sigma must be a positive number, got " +
                                std::to_string(sigma_));
  }
}

Eigen::MatrixXd Grnn::predict(const Eigen::MatrixXd& queries) const {
  if (queries.cols() != inputs_.cols()) {
    throw std::invalid_argument("GRNN: queries have " + std::to_string(queries.cols()) +
                                " values, the inputs " + std::to_string(inputs_.cols()));
  }
  return kernel_predict(pairwise_squared(queries, inputs_), targets_, sigma_);
}

Eigen::VectorXd Grnn::predict_one(const Eigen::VectorXd& query) const {
  return predict(query.transpose()).row(0).transpose();
}

LineSearchResult recursive_line_search(const std::function<double(double)>& f, double lo, double hi,
                                       const LineSearchOptions& options) {
  if (!(lo > 0.0) || !(hi > lo)) {
    throw std::invalid_argument("line search: needs 0 < lo < hi, got [" + std::to_string(lo) +
                                ", " + std::to_string(hi) + "]");
  }
  const int points = std::max(3, options.points);
  const double floor = lo;
  const double ceiling = hi;
  std::map<double, double> memo;
  LineSearchResult r;
  r.best_value = std::numeric_limits<double>::infinity();
  auto eval = [&](double x) {
    auto it = memo.find(x);
    if (it != memo.end()) return it->second;
    const double v = f(x);
    memo.emplace(x, v);
    r.evaluations.emplace_back(x, v);
    return v;
  };
  double a = lo;
  double b = hi;
  for (int it = 0; it < std::max(1, options.max_iterations); ++it) {
    const double step = (b - a) / (points - 1);
    const double previous = r.best_value;
    for (int i = 0; i < points; ++i) {
      const double x = i == points - 1 ? b : a + step * i;
      const double v = eval(x);
      if (v < r.best_value) {
        r.best_value = v;
        r.best_x = x;
      }
    }
    r.iterations = it + 1;
    if (it > 0) {
      const double gain = previous - r.best_value;
      if (!(gain >= options.tolerance * std::max(std::abs(previous), 1e-300))) break;
    }
    a = std::max(floor, r.best_x - step);
    b = std::min(ceiling, r.best_x + step);
    if (!(b > a)) break;
  }
  return r;
}

std::vector<int> kfold_assignment(size_t n, int folds, Rng& rng) {
  folds = static_cast<int>(
      std::clamp<size_t>(static_cast<size_t>(std::max(folds, 1)), 1, std::max<size_t>(n, 1)));
  std::vector<int> fold_of(n);
  const std::vector<size_t> order = random_permutation(n, rng);
  for (size_t i = 0; i < n; ++i) fold_of[order[i]] = static_cast<int>(i % folds);
  return fold_of;
}

double grnn_cv_error(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& targets, double sigma,
                     const std::vector<int>& fold_of) {
  return CrossValidation(inputs, targets, fold_of).error(sigma);
}

SigmaSearchResult select_grnn_sigma(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& targets,
                                    const SigmaSearchOptions& options) {
  if (inputs.rows() < 1 || inputs.rows() != targets.rows()) {
    throw std::invalid_argument(
        "GRNN sigma search: needs at least one sample and one target "
        "per input");
  }
  double lo = options.sigma_min;
  double hi = options.sigma_max;
  if (lo <= 0.0 || hi <= lo) {
    const Eigen::RowVectorXd mean = inputs.colwise().mean();
    double s = std::sqrt((inputs.rowwise() - mean).rowwise().squaredNorm().mean());
    if (!(s > 0.0)) s = 1.0;
    if (lo <= 0.0) lo = s / 50.0;
    if (hi <= lo) hi = std::max(2.0 * s, 2.0 * lo);
  }
  Rng rng(derive_seed(options.seed, {0xC5}));
  const std::vector<int> fold_of =
      kfold_assignment(static_cast<size_t>(inputs.rows()), options.folds, rng);
  const CrossValidation cv(inputs, targets, fold_of);
  SigmaSearchResult out;
  out.search =
      recursive_line_search([&](double sigma) { return cv.error(sigma); }, lo, hi, options.search);
  out.sigma = out.search.best_x;
  out.cv_error = out.search.best_value;
  return out;
}

Grnn fit_grnn(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& targets,
              const SigmaSearchOptions& options, SigmaSearchResult* report) {
  SigmaSearchResult s = select_grnn_sigma(inputs, targets, options);
  if (report) *report = s;
  return Grnn(inputs, targets, s.sigma);
}

}  // namespace affordflow::learning
