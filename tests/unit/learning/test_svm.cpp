#include <gtest/gtest.h>

#include <Eigen/Core>
#include <vector>

#include "learning/random.h"
#include "learning/svm.h"

namespace affordflow::learning {
namespace {

Eigen::MatrixXd clusters(const std::vector<Eigen::Vector2d>& centres, int n, double spread,
                         std::vector<int>& labels, uint64_t seed,
                         const std::vector<int>& class_of = {}) {
  Rng rng(seed);
  Eigen::MatrixXd x(static_cast<Eigen::Index>(centres.size()) * n, 2);
  labels.clear();
  Eigen::Index r = 0;
  for (size_t c = 0; c < centres.size(); ++c) {
    for (int i = 0; i < n; ++i, ++r) {
      x(r, 0) = centres[c].x() + spread * standard_normal(rng);
      x(r, 1) = centres[c].y() + spread * standard_normal(rng);
      labels.push_back(class_of.empty() ? static_cast<int>(c) : class_of[c]);
    }
  }
  return x;
}

double accuracy(const std::vector<int>& a, const std::vector<int>& b) {
  int same = 0;
  for (size_t i = 0; i < a.size(); ++i) same += a[i] == b[i] ? 1 : 0;
  return static_cast<double>(same) / a.size();
}

TEST(OneVsAllSvm, SeparatesASeparableSet) {
  std::vector<int> labels;
  const std::vector<Eigen::Vector2d> centres = {{-2, 0}, {2, 0}, {0, 3}};
  const Eigen::MatrixXd x = clusters(centres, 30, 0.3, labels, 1);
  const OneVsAllSvm svm = OneVsAllSvm::train(x, labels, 3, 10.0, 0.5);
  EXPECT_EQ(svm.classes(), 3);
  EXPECT_DOUBLE_EQ(accuracy(svm.predict(x), labels), 1.0);
  std::vector<int> test_labels;
  const Eigen::MatrixXd test = clusters(centres, 20, 0.3, test_labels, 2);
  EXPECT_DOUBLE_EQ(accuracy(svm.predict(test), test_labels), 1.0);
  // Decision values: the true class scores highest.
  const Eigen::MatrixXd d = svm.decision_values(test.topRows(1));
  Eigen::Index best = 0;
  d.row(0).maxCoeff(&best);
  EXPECT_EQ(best, test_labels[0]);
}

TEST(OneVsAllSvm, GridSearchOnANonLinearProblem) {
  // XOR: opposite corners share a class; needs the RBF kernel.
  std::vector<int> labels;
  const Eigen::MatrixXd x =
      clusters({{-1, -1}, {1, 1}, {-1, 1}, {1, -1}}, 25, 0.2, labels, 3, {0, 0, 1, 1});
  SvmGridOptions o;
  o.seed = 5;
  SvmGridReport report;
  const OneVsAllSvm svm = OneVsAllSvm::train_with_grid_search(x, labels, 2, o, &report);
  EXPECT_GE(report.cv_accuracy, 0.98);
  EXPECT_GT(report.evaluated, static_cast<int>(o.log2_c.size() * o.log2_gamma.size()));
  EXPECT_DOUBLE_EQ(svm.c(), report.c);
  std::vector<int> test_labels;
  const Eigen::MatrixXd test =
      clusters({{-1, -1}, {1, 1}, {-1, 1}, {1, -1}}, 10, 0.2, test_labels, 4, {0, 0, 1, 1});
  EXPECT_GE(accuracy(svm.predict(test), test_labels), 0.95);
  EXPECT_GE(svm_cv_accuracy(x, labels, 2, report.c, report.gamma, 3, 5), 0.95);
}

TEST(OneVsAllSvm, DegenerateLabels) {
  std::vector<int> labels;
  const Eigen::MatrixXd x = clusters({{0, 0}}, 10, 1.0, labels, 6);
  // One class present (of three): every prediction is that class.
  std::vector<int> all_two(labels.size(), 2);
  const OneVsAllSvm svm = OneVsAllSvm::train(x, all_two, 3, 1.0, 1.0);
  for (int p : svm.predict(x)) EXPECT_EQ(p, 2);
  EXPECT_THROW(OneVsAllSvm::train(x, std::vector<int>(labels.size(), 3), 3, 1.0, 1.0),
               std::invalid_argument);
  EXPECT_THROW(OneVsAllSvm::train(x, std::vector<int>(2, 0), 1, 1.0, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace affordflow::learning
