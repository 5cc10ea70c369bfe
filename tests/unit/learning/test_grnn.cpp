#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "learning/grnn.h"
#include "learning/random.h"

namespace affordflow::learning {
namespace {

Eigen::MatrixXd random_matrix(int rows, int cols, uint64_t seed, double scale = 1.0) {
  Rng rng(seed);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = scale * (2.0 * uniform01(rng) - 1.0);
  return m;
}

/// Nadaraya-Watson written out, without any numerical care.
Eigen::VectorXd brute_force(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y,
                            const Eigen::VectorXd& q, double sigma) {
  Eigen::VectorXd num = Eigen::VectorXd::Zero(y.cols());
  double den = 0.0;
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    double d2 = 0.0;
    for (Eigen::Index k = 0; k < x.cols(); ++k) d2 += (q(k) - x(i, k)) * (q(k) - x(i, k));
    const double w = std::exp(-d2 / (2.0 * sigma * sigma));
    num += w * y.row(i).transpose();
    den += w;
  }
  return num / den;
}

TEST(Grnn, EqualsBruteForceNadarayaWatson) {
  const Eigen::MatrixXd x = random_matrix(50, 3, 1);
  const Eigen::MatrixXd y = random_matrix(50, 2, 2, 5.0);
  const Eigen::MatrixXd q = random_matrix(20, 3, 3, 1.5);
  for (double sigma : {0.2, 0.7, 3.0}) {
    const Grnn g(x, y, sigma);
    const Eigen::MatrixXd p = g.predict(q);
    for (Eigen::Index i = 0; i < q.rows(); ++i) {
      const Eigen::VectorXd expected = brute_force(x, y, q.row(i).transpose(), sigma);
      for (Eigen::Index k = 0; k < y.cols(); ++k) {
        EXPECT_NEAR(p(i, k), expected(k), 1e-12 * (1.0 + std::abs(expected(k))));
      }
      EXPECT_TRUE(p.row(i).isApprox(g.predict_one(q.row(i).transpose()).transpose(), 1e-14));
    }
  }
}

TEST(Grnn, LimitsOfSigma) {
  Eigen::MatrixXd x(3, 1);
  x << 0.0, 1.0, 2.0;
  Eigen::MatrixXd y(3, 1);
  y << 10.0, 20.0, 60.0;
  // Tiny sigma: the nearest sample; a query far from all of them does not give 0 / 0.
  const Grnn narrow(x, y, 1e-3);
  EXPECT_NEAR(narrow.predict_one(Eigen::VectorXd::Constant(1, 0.9))(0), 20.0, 1e-9);
  EXPECT_NEAR(narrow.predict_one(Eigen::VectorXd::Constant(1, 1e6))(0), 60.0, 1e-9);
  // Huge sigma: the mean of the targets.
  const Grnn wide(x, y, 1e6);
  EXPECT_NEAR(wide.predict_one(Eigen::VectorXd::Constant(1, 0.3))(0), 30.0, 1e-6);
  EXPECT_THROW(Grnn(x, y, 0.0), std::invalid_argument);
  EXPECT_THROW(Grnn(x, Eigen::MatrixXd(2, 1), 1.0), std::invalid_argument);
}

TEST(LineSearch, FindsTheMinimumOfAKnownCurve) {
  const auto curve = [](double s) { return (s - 1.234) * (s - 1.234) + 0.5; };
  LineSearchOptions o;
  const LineSearchResult coarse = recursive_line_search(curve, 0.1, 4.0, o);
  EXPECT_NEAR(coarse.best_x, 1.234, 0.05);
  EXPECT_GE(coarse.iterations, 2);
  o.tolerance = 1e-12;
  o.max_iterations = 12;
  const LineSearchResult fine = recursive_line_search(curve, 0.1, 4.0, o);
  EXPECT_NEAR(fine.best_x, 1.234, 1e-4);
  EXPECT_NEAR(fine.best_value, 0.5, 1e-8);
  // Every evaluation is recorded, none twice.
  for (size_t i = 0; i < fine.evaluations.size(); ++i)
    for (size_t j = i + 1; j < fine.evaluations.size(); ++j)
      EXPECT_NE(fine.evaluations[i].first, fine.evaluations[j].first);
  // A minimum at the edge of the range stays inside the range.
  const LineSearchResult edge = recursive_line_search([](double s) { return s; }, 0.5, 2.0, o);
  EXPECT_DOUBLE_EQ(edge.best_x, 0.5);
  EXPECT_THROW(recursive_line_search(curve, 0.0, 1.0, o), std::invalid_argument);
}

TEST(LineSearch, StopsWhenTheGainIsBelowTheThreshold) {
  int calls = 0;
  const auto flat = [&](double) {
    ++calls;
    return 1.0;
  };
  LineSearchOptions o;
  o.points = 5;
  const LineSearchResult r = recursive_line_search(flat, 1.0, 2.0, o);
  EXPECT_EQ(r.iterations, 2);  // the second iteration gains nothing
  EXPECT_LE(calls, 10);
}

TEST(GrnnSigma, SearchFindsTheMinimumOfTheCrossValidationCurve) {
  Rng rng(17);
  const int n = 120;
  Eigen::MatrixXd x(n, 1);
  Eigen::MatrixXd y(n, 1);
  for (int i = 0; i < n; ++i) {
    x(i, 0) = 6.0 * uniform01(rng);
    y(i, 0) = std::sin(x(i, 0)) + 0.2 * standard_normal(rng);
  }
  SigmaSearchOptions o;
  o.seed = 4;
  const SigmaSearchResult r = select_grnn_sigma(x, y, o);
  // The same folds, a dense scan of the curve.
  Rng folds_rng(derive_seed(o.seed, {0xC5}));
  const std::vector<int> folds = kfold_assignment(n, o.folds, folds_rng);
  double best = 1e300;
  for (int i = 1; i <= 400; ++i) best = std::min(best, grnn_cv_error(x, y, 0.01 * i, folds));
  EXPECT_NEAR(r.cv_error, grnn_cv_error(x, y, r.sigma, folds), 1e-12);
  EXPECT_LE(r.cv_error, best * 1.01);
  EXPECT_GT(r.sigma, 0.05);
  EXPECT_LT(r.sigma, 1.5);
  const Grnn g = fit_grnn(x, y, o);
  EXPECT_DOUBLE_EQ(g.sigma(), r.sigma);
}

TEST(GrnnSigma, FoldAssignmentIsBalanced) {
  Rng rng(1);
  const std::vector<int> f = kfold_assignment(23, 5, rng);
  std::vector<int> sizes(5, 0);
  for (int v : f) ++sizes[v];
  for (int s : sizes) EXPECT_TRUE(s == 4 || s == 5);
  Rng rng2(1);
  EXPECT_EQ(kfold_assignment(23, 5, rng2), f);
  Rng rng3(1);
  EXPECT_EQ(kfold_assignment(3, 5, rng3).size(), 3u);  // clipped to one sample per fold
}

}  // namespace
}  // namespace affordflow::learning
