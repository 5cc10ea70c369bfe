#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "learning/random.h"
#include "learning/som.h"

namespace affordflow::learning {
namespace {

Eigen::MatrixXd random_samples(int n, int d, uint64_t seed) {
  Rng rng(seed);
  Eigen::MatrixXd x(n, d);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = uniform01(rng);
  return x;
}

/// Points along a 1-D ramp t * direction (t uniform in [0, 1]) with a little noise, sorted by t.
Eigen::MatrixXd ramp(int n, std::vector<double>& t, uint64_t seed) {
  Rng rng(seed);
  const Eigen::RowVector3d direction(1.0, 2.0, -1.0);
  t.resize(n);
  for (double& v : t) v = uniform01(rng);
  std::sort(t.begin(), t.end());
  Eigen::MatrixXd x(n, 3);
  for (int i = 0; i < n; ++i) {
    x.row(i) = t[i] * direction;
    for (int k = 0; k < 3; ++k) x(i, k) += 0.005 * standard_normal(rng);
  }
  return x;
}

bool monotone(const std::vector<double>& v) {
  bool up = true;
  bool down = true;
  for (size_t i = 1; i < v.size(); ++i) {
    up = up && v[i] >= v[i - 1];
    down = down && v[i] <= v[i - 1];
  }
  return up || down;
}

TEST(SomLattice, HexagonalAndRectangularNeighbours) {
  const Som hex(SomShape{5, 6, Lattice::kHexagonal}, Eigen::MatrixXd::Zero(30, 1));
  EXPECT_EQ(hex.neighbours(2 * 6 + 2).size(), 6u);  // inner unit
  EXPECT_EQ(hex.neighbours(0).size(), 2u);          // corner of an even row
  const Som rect(SomShape{5, 6, Lattice::kRectangular}, Eigen::MatrixXd::Zero(30, 1));
  EXPECT_EQ(rect.neighbours(2 * 6 + 2).size(), 4u);
  EXPECT_EQ(rect.neighbours(0).size(), 2u);
  // Hexagonal positions: odd rows shifted by half a unit, rows sqrt(3)/2 apart.
  EXPECT_DOUBLE_EQ(hex.position(6).x(), 0.5);
  EXPECT_DOUBLE_EQ(hex.position(6).y(), std::sqrt(3.0) / 2.0);
  EXPECT_EQ(hex.nearest_unit(Eigen::Vector2d(0.6, 0.8)), 6);
  EXPECT_EQ(rect.nearest_unit(Eigen::Vector2d(5.2, 3.9)), 4 * 6 + 5);
}

TEST(SomLattice, UMatrixIsTheMeanDistanceToNeighbours) {
  Eigen::MatrixXd w(3, 1);
  w << 0.0, 1.0, 3.0;
  const Som som(SomShape{1, 3, Lattice::kRectangular}, w);
  const Eigen::MatrixXd u = som.u_matrix();
  ASSERT_EQ(u.rows(), 1);
  ASSERT_EQ(u.cols(), 3);
  EXPECT_DOUBLE_EQ(u(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(u(0, 1), 1.5);
  EXPECT_DOUBLE_EQ(u(0, 2), 2.0);
}

TEST(SomLattice, Schedules) {
  EXPECT_DOUBLE_EQ(schedule_value(Decay::kLinear, 5, 1, 0.0), 5.0);
  EXPECT_DOUBLE_EQ(schedule_value(Decay::kLinear, 5, 1, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(schedule_value(Decay::kLinear, 5, 1, 1.0), 1.0);
  EXPECT_NEAR(schedule_value(Decay::kExponential, 4, 1, 0.5), 2.0, 1e-12);
  EXPECT_NEAR(schedule_value(Decay::kInverseTime, 0.5, 0.005, 1.0), 0.005, 1e-15);
  EXPECT_NEAR(schedule_value(Decay::kInverseTime, 0.5, 0.005, 0.5), 0.5 / 50.5, 1e-15);
}

class SomRamp : public ::testing::TestWithParam<SomAlgorithm> {};

// Topology preservation: a 1-D chain of units trained on a 1-D ramp orders itself along the
// ramp, from a random (unordered) start.
TEST_P(SomRamp, ChainOrdersItselfAlongTheRamp) {
  std::vector<double> t;
  const Eigen::MatrixXd x = ramp(400, t, 11);
  SomTrainOptions o;
  o.algorithm = GetParam();
  o.init = SomInit::kRandomSamples;
  o.epochs = GetParam() == SomAlgorithm::kBatch ? 50 : 20;
  o.radius_start = 6.0;
  o.radius_end = 0.5;
  o.seed = 3;
  for (Lattice lattice : {Lattice::kRectangular, Lattice::kHexagonal}) {
    const SomTrainResult r = train_som(x, SomShape{1, 20, lattice}, o);
    const Eigen::Vector3d direction = Eigen::Vector3d(1.0, 2.0, -1.0).normalized();
    std::vector<double> along;
    for (int j = 0; j < 20; ++j) along.push_back(r.som.prototypes().row(j).dot(direction));
    EXPECT_TRUE(monotone(along)) << lattice_name(lattice);
    // Points on the ramp in order of t (without the noise) have BMUs in lattice order.
    Eigen::MatrixXd exact(static_cast<Eigen::Index>(t.size()), 3);
    for (size_t i = 0; i < t.size(); ++i) {
      exact.row(static_cast<Eigen::Index>(i)) = t[i] * Eigen::RowVector3d(1.0, 2.0, -1.0);
    }
    std::vector<double> bmu;
    for (int b : r.som.bmus(exact)) bmu.push_back(b);
    EXPECT_TRUE(monotone(bmu)) << "BMUs of the sorted ramp must be sorted too";
    EXPECT_EQ(r.som.topographic_error(x), 0.0);
    // The chain spans the ramp: its ends sit near t = 0 and t = 1.
    const double length = std::sqrt(6.0);
    EXPECT_LT(std::min(along.front(), along.back()), 0.1 * length);
    EXPECT_GT(std::max(along.front(), along.back()), 0.9 * length);
  }
}

INSTANTIATE_TEST_SUITE_P(Algorithms, SomRamp,
                         ::testing::Values(SomAlgorithm::kBatch, SomAlgorithm::kSequential),
                         [](const auto& p) {
                           return p.param == SomAlgorithm::kBatch ? "Batch" : "Sequential";
                         });

TEST(Som, QuantisationErrorDecreasesOverEpochs) {
  // Six clusters in 10-D; linear initialisation (a sample-based start would already quantise
  // well and the first wide-neighbourhood epochs would raise the error before it falls).
  Rng rng(21);
  Eigen::MatrixXd centres(6, 10);
  for (Eigen::Index i = 0; i < centres.size(); ++i) centres.data()[i] = 4.0 * uniform01(rng);
  Eigen::MatrixXd x(600, 10);
  for (int i = 0; i < 600; ++i) {
    x.row(i) = centres.row(i % 6);
    for (int k = 0; k < 10; ++k) x(i, k) += 0.3 * standard_normal(rng);
  }
  for (SomAlgorithm algorithm : {SomAlgorithm::kBatch, SomAlgorithm::kSequential}) {
    SomTrainOptions o;
    o.algorithm = algorithm;
    o.epochs = 30;
    o.seed = 2;
    const SomTrainResult r = train_som(x, SomShape{6, 8, Lattice::kHexagonal}, o);
    ASSERT_EQ(r.quantization_error.size(), 31u);
    // Batch epochs are deterministic descent steps: strictly decreasing here. Sequential
    // training visits samples in random order: small bumps are allowed.
    const double slack = algorithm == SomAlgorithm::kBatch ? 0.0 : 0.02;
    for (size_t e = 1; e < r.quantization_error.size(); ++e) {
      EXPECT_LE(r.quantization_error[e], r.quantization_error[e - 1] * (1.0 + slack))
          << "epoch " << e;
    }
    EXPECT_LT(r.quantization_error.back(), 0.5 * r.quantization_error.front());
    EXPECT_NEAR(r.quantization_error.back(), r.som.quantization_error(x), 1e-4);
  }
}

TEST(Som, BatchTrainingMatchesThePlainLoopReference) {
  const Eigen::MatrixXd x = random_samples(300, 7, 5);
  for (SomInit init : {SomInit::kLinear, SomInit::kRandomSamples}) {
    SomTrainOptions o;
    o.epochs = 15;
    o.init = init;
    o.seed = 9;
    const SomShape shape{5, 6, Lattice::kHexagonal};
    const Som fast = train_som(x, shape, o).som;
    const Som reference = train_som_batch_reference(x, shape, o);
    EXPECT_LT((fast.prototypes() - reference.prototypes()).cwiseAbs().maxCoeff(), 1e-4);
  }
}

TEST(Som, BmusAreTheNearestPrototypes) {
  const Eigen::MatrixXd w = random_samples(300, 29, 8);
  const Som som(SomShape{15, 20, Lattice::kHexagonal}, w);
  const Eigen::MatrixXd x = random_samples(777, 29, 9);
  const std::vector<int> b = som.bmus(x, 2);
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    const Eigen::VectorXd d = (w.rowwise() - x.row(i)).rowwise().squaredNorm();
    EXPECT_LE(d(b[i]), d.minCoeff() + 1e-5) << "sample " << i;
  }
  EXPECT_EQ(som.bmu(x.row(3).transpose()), b[3]);
}

TEST(Som, FarFromTheOrigin) {
  // Single-precision distances stay right for data with a large offset.
  const Eigen::MatrixXd offset = Eigen::MatrixXd::Constant(400, 6, 1000.0);
  const Eigen::MatrixXd x = random_samples(400, 6, 13) + offset;
  SomTrainOptions o;
  o.epochs = 15;
  const SomShape shape{4, 5, Lattice::kHexagonal};
  const Som fast = train_som(x, shape, o).som;
  const Som reference = train_som_batch_reference(x, shape, o);
  EXPECT_LT((fast.prototypes() - reference.prototypes()).cwiseAbs().maxCoeff(), 1e-4);
  const std::vector<int> b = fast.bmus(x);
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    const Eigen::VectorXd d = (fast.prototypes().rowwise() - x.row(i)).rowwise().squaredNorm();
    EXPECT_LE(d(b[i]), d.minCoeff() + 1e-6);
  }
}

TEST(Som, SameSeedSameBytesAnyThreadCount) {
  const Eigen::MatrixXd x = random_samples(1500, 12, 4);
  SomTrainOptions o;
  o.epochs = 10;
  o.init = SomInit::kRandomSamples;
  o.seed = 77;
  o.threads = 1;
  const Som a = train_som(x, SomShape{6, 7, Lattice::kHexagonal}, o).som;
  o.threads = 2;
  const Som b = train_som(x, SomShape{6, 7, Lattice::kHexagonal}, o).som;
  o.threads = 1;
  const Som c = train_som(x, SomShape{6, 7, Lattice::kHexagonal}, o).som;
  EXPECT_EQ(a.prototypes(), b.prototypes());
  EXPECT_EQ(a.prototypes(), c.prototypes());
  o.seed = 78;
  const Som d = train_som(x, SomShape{6, 7, Lattice::kHexagonal}, o).som;
  EXPECT_NE(a.prototypes(), d.prototypes());
}

TEST(Som, LargeMapSameBytesAnyThreadCount) {
  // Big enough for the per-unit sums and products to be split among threads too.
  const Eigen::MatrixXd x = random_samples(2500, 100, 6);
  SomTrainOptions o;
  o.epochs = 5;
  o.threads = 1;
  const SomShape shape{12, 13, Lattice::kRectangular};
  const SomTrainResult a = train_som(x, shape, o);
  o.threads = 2;
  const SomTrainResult b = train_som(x, shape, o);
  EXPECT_EQ(a.som.prototypes(), b.som.prototypes());
  EXPECT_EQ(a.quantization_error, b.quantization_error);
}

TEST(Som, TwoDimensionalDataOnATwoDimensionalLattice) {
  const Eigen::MatrixXd x = random_samples(2000, 2, 12);
  SomTrainOptions o;
  o.epochs = 40;
  const SomTrainResult r = train_som(x, SomShape{10, 10, Lattice::kHexagonal}, o);
  EXPECT_LT(r.som.topographic_error(x), 0.1);
  EXPECT_LT(r.som.quantization_error(x), 0.08);
}

TEST(Som, RejectsBadInput) {
  Eigen::MatrixXd x = random_samples(10, 3, 1);
  x(2, 1) = std::nan("");
  EXPECT_THROW(train_som(x, SomShape{2, 2, Lattice::kHexagonal}, SomTrainOptions{}),
               std::invalid_argument);
  EXPECT_THROW(
      train_som(Eigen::MatrixXd(0, 3), SomShape{2, 2, Lattice::kHexagonal}, SomTrainOptions{}),
      std::invalid_argument);
  EXPECT_THROW(Som(SomShape{2, 2, Lattice::kHexagonal}, Eigen::MatrixXd::Zero(3, 1)),
               std::invalid_argument);
}

}  // namespace
}  // namespace affordflow::learning
