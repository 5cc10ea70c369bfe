// Self-organising maps on 2-D hexagonal or rectangular lattices of any size: batch and sequential
// training, BMU lookup, U-matrix, quantisation and topographic errors.
//
// Lattice: unit u = r * cols + c (row-major). Positions, in lattice units: rectangular (c, r);
// hexagonal (c + 0.5 * (r odd), r * sqrt(3) / 2), so every inner unit has 6 neighbours at
// distance 1. The neighbourhood is Gaussian, h = exp(-d^2 / (2 radius^2)), d the distance between
// positions.
//
// Schedules (t = progress from 0 at the first epoch / step to 1 at the last):
// - radius: from radius_start (default max(rows, cols) / 4, at least 1) to radius_end (default 1),
//   linear by default (SOM Toolbox practice), exponential on request;
// - learning rate (sequential only): inverse time a(t) = a0 / (1 + t * (a0 / a1 - 1)) from a0 =
//   0.5 to a1 = 0.01 by default; linear or exponential on request.
// Batch training recomputes every prototype per epoch as the neighbourhood-weighted mean of the
// samples, w_j = sum_i h(j, bmu_i) x_i / sum_i h(j, bmu_i); its distances and products run in
// single precision (simd_matmul.h) and the BMU search in `threads` threads; the result does not
// depend on the thread count. Sequential training visits the samples in a fresh seeded order each
// epoch and moves every prototype by a(t) h (x - w).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace affordflow::learning {

enum class Lattice { kHexagonal, kRectangular };

const char* lattice_name(Lattice lattice);
/// "hexagonal" / "hex" or "rectangular" / "rect"; false for anything else.
bool parse_lattice(const std::string& text, Lattice& out);

struct SomShape {
  int rows = 15;
  int cols = 20;
  Lattice lattice = Lattice::kHexagonal;
  int units() const { return rows * cols; }
};

/// units x 2 lattice positions (x, y) of a shape, in unit order.
Eigen::MatrixX2d lattice_positions(const SomShape& shape);

enum class SomAlgorithm { kBatch, kSequential };
enum class Decay { kLinear, kExponential, kInverseTime };
enum class SomInit {
  kLinear,         ///< mean + the two principal components (spread +/- 1 std along the lattice)
  kRandomSamples,  ///< each unit starts at a random sample (seeded)
};

/// Value of a schedule from `start` to `end` at progress t in [0, 1].
double schedule_value(Decay decay, double start, double end, double t);

struct SomTrainOptions {
  SomAlgorithm algorithm = SomAlgorithm::kBatch;
  int epochs = 100;  ///< batch: epochs; sequential: passes over the samples
  SomInit init = SomInit::kLinear;
  double radius_start = 0.0;  ///< lattice units; 0 = max(rows, cols) / 4, at least 1
  double radius_end = 1.0;
  Decay radius_decay = Decay::kLinear;
  double learning_rate_start = 0.5;  ///< sequential only
  double learning_rate_end = 0.01;
  Decay learning_rate_decay = Decay::kInverseTime;
  uint64_t seed = 1;
  int threads = 1;  ///< BMU-search threads of batch training (0 = hardware concurrency)
};

class Som {
 public:
  Som() = default;
  /// prototypes: shape.units() x dim.
  Som(SomShape shape, Eigen::MatrixXd prototypes);

  const SomShape& shape() const { return shape_; }
  int units() const { return shape_.units(); }
  int dim() const { return static_cast<int>(prototypes_.cols()); }
  /// units x dim, in the samples' unit.
  const Eigen::MatrixXd& prototypes() const { return prototypes_; }
  /// units x 2 lattice positions.
  const Eigen::MatrixX2d& positions() const { return positions_; }
  Eigen::Vector2d position(int unit) const { return positions_.row(unit).transpose(); }

  /// Best-matching unit (nearest prototype, Euclidean) of one sample.
  int bmu(const Eigen::VectorXd& sample) const;
  /// BMUs of the rows of `samples` (single-precision distances; ties to the lowest unit).
  std::vector<int> bmus(const Eigen::MatrixXd& samples, int threads = 1) const;
  /// Lattice positions of the BMUs of the rows of `samples` (rows x 2).
  Eigen::MatrixX2d bmu_positions(const Eigen::MatrixXd& samples, int threads = 1) const;
  /// The unit whose lattice position is nearest to a point of the lattice plane.
  int nearest_unit(const Eigen::Vector2d& lattice_point) const;
  /// Units at lattice distance 1 (6 on a hexagonal, 4 on a rectangular lattice, fewer at edges).
  std::vector<int> neighbours(int unit) const;
  /// rows x cols: mean distance of each prototype to its lattice neighbours' prototypes.
  Eigen::MatrixXd u_matrix() const;
  /// Mean distance of the samples to their BMU's prototype.
  double quantization_error(const Eigen::MatrixXd& samples) const;
  /// Fraction of samples whose first and second BMUs are not lattice neighbours.
  double topographic_error(const Eigen::MatrixXd& samples) const;

 private:
  struct BmuCache;  // the prototypes prepared for the BMU search, once per map
  SomShape shape_;
  Eigen::MatrixXd prototypes_;
  Eigen::MatrixX2d positions_;
  std::shared_ptr<const BmuCache> bmu_cache_;
};

struct SomTrainResult {
  Som som;
  /// Quantisation error at the start of every epoch and, last, of the trained map
  /// (epochs + 1 values).
  std::vector<double> quantization_error;
};

/// Trains a SOM on the rows of `samples` (needs at least one row; throws std::invalid_argument
/// for bad options or non-finite samples).
SomTrainResult train_som(const Eigen::MatrixXd& samples, const SomShape& shape,
                         const SomTrainOptions& options);

/// The initial prototypes train_som starts from (exposed for the reference implementation).
Eigen::MatrixXd initial_prototypes(const Eigen::MatrixXd& samples, const SomShape& shape,
                                   const SomTrainOptions& options);

/// The starting radius train_som uses for these options.
double initial_radius(const SomShape& shape, const SomTrainOptions& options);

/// Batch SOM by plain loops, double precision, no algebraic shortcuts: the yardstick of tests
/// and of the benchmark. Same schedules and initialisation as train_som's batch algorithm.
Som train_som_batch_reference(const Eigen::MatrixXd& samples, const SomShape& shape,
                              const SomTrainOptions& options);

}  // namespace affordflow::learning
