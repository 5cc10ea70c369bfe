#include "learning/som.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>
#include <unordered_map>
#include <vector>

#include "affordflow/common/parallel.h"
#include "learning/random.h"
#include "learning/simd_matmul.h"

namespace affordflow::learning {

using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

namespace {

constexpr double kNeighbourDistance = 1.0 + 1e-6;

int resolve_threads(int threads) {
  if (threads > 0) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

/// f(begin, end) on contiguous slices of [0, count) that start at multiples of simd::kRowBlock.
template <class F>
void parallel_ranges(int count, int threads, const F& f) {
  parallel_slices(count, threads, simd::kRowBlock, f);
}

/// Rows of `samples` as float rows [x, 1], so that a product with the columns [-2 w, |w|^2]
/// gives |w|^2 - 2 x.w: the squared distance minus |x|^2, which does not change the argmin.
/// The distinct rows of a matrix (first occurrences, in order) and how often each occurs.
struct UniqueRows {
  std::vector<int> rows;
  std::vector<double> counts;
};

UniqueRows unique_rows(const Eigen::MatrixXd& samples) {
  const Eigen::Index n = samples.rows();
  const Eigen::Index d = samples.cols();
  // Row-major copy so that a row is contiguous bytes to hash and compare.
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> r = samples;
  auto row_hash = [&](Eigen::Index i) {
    uint64_t h = 1469598103934665603ull;
    const auto* bytes = reinterpret_cast<const unsigned char*>(r.data() + i * d);
    for (size_t k = 0; k < static_cast<size_t>(d) * sizeof(double); ++k) {
      h = (h ^ bytes[k]) * 1099511628211ull;
    }
    return h;
  };
  UniqueRows out;
  std::unordered_map<uint64_t, std::vector<int>> seen;  // hash -> indices into out.rows
  for (Eigen::Index i = 0; i < n; ++i) {
    std::vector<int>& bucket = seen[row_hash(i)];
    bool found = false;
    for (int k : bucket) {
      const int j = out.rows[static_cast<size_t>(k)];
      if (std::equal(r.data() + i * d, r.data() + (i + 1) * d, r.data() + j * d)) {
        out.counts[static_cast<size_t>(k)] += 1.0;
        found = true;
        break;
      }
    }
    if (!found) {
      bucket.push_back(static_cast<int>(out.rows.size()));
      out.rows.push_back(static_cast<int>(i));
      out.counts.push_back(1.0);
    }
  }
  return out;
}

RowMatrixXf augmented_rows(const Eigen::MatrixXd& samples) {
  RowMatrixXf a(samples.rows(), samples.cols() + 1);
  a.leftCols(samples.cols()) = samples.cast<float>();
  a.col(samples.cols()).setOnes();
  return a;
}

}  // namespace

// Named rather than anonymous: Som::BmuCache (external linkage) has a BmuSearch member.
namespace som_detail {

/// Nearest-prototype search against fixed prototypes; each row independent, so the result is
/// the same for any split of the rows among threads. Samples and prototypes are both taken
/// relative to `centre` (distances do not change), which keeps single precision accurate for
/// data far from the origin.
class BmuSearch {
 public:
  BmuSearch(const Eigen::MatrixXd& prototypes, const Eigen::RowVectorXd& centre)
      : units_(static_cast<int>(prototypes.rows())) {
    const int d = static_cast<int>(prototypes.cols());
    RowMatrixXf w(units_, d + 1);
    for (int j = 0; j < units_; ++j) {
      const Eigen::RowVectorXd p = prototypes.row(j) - centre;
      w.row(j).head(d) = (-2.0 * p).cast<float>();
      w(j, d) = static_cast<float>(p.squaredNorm());
    }
    packed_ = simd::PackedMatrix::from_transposed(w.data(), static_cast<size_t>(d + 1), d + 1,
                                                  units_, level_);
  }

  /// rows: augmented_rows() of n samples. Writes the BMU and |w_bmu|^2 - 2 x.w_bmu of each.
  void run(const RowMatrixXf& rows, int* bmu, float* partial, int threads) const {
    const int n = static_cast<int>(rows.rows());
    // Threads only for blocks of real work: a few hundred rows each at least.
    threads = std::max(1, std::min(resolve_threads(threads), n / 256));
    parallel_ranges(n, threads,
                    [&](int begin, int end) { run_range(rows, begin, end, bmu, partial); });
  }

 private:
  void run_range(const RowMatrixXf& rows, int begin, int end, int* bmu, float* partial) const {
    constexpr int kBlock = 2 * simd::kRowBlock;
    std::vector<float> c(static_cast<size_t>(kBlock) * units_);
    const size_t ld = static_cast<size_t>(rows.cols());
    for (int i0 = begin; i0 < end; i0 += kBlock) {
      const int count = std::min(kBlock, end - i0);
      simd::matmul(rows.data() + i0 * ld, ld, count, packed_, c.data(),
                   static_cast<size_t>(units_));
      for (int r = 0; r < count; ++r) {
        const float* v = c.data() + static_cast<size_t>(r) * units_;
        const int best = simd::argmin(v, units_, level_);
        bmu[i0 + r] = best;
        partial[i0 + r] = v[best];
      }
    }
  }

  int units_;
  simd::Level level_ = simd::active_level();
  simd::PackedMatrix packed_;
};

}  // namespace som_detail

namespace {

/// Squared lattice distances between all pairs of units, and an index of each pair into the
/// sorted list of the distinct values (a lattice has few), so that a neighbourhood matrix costs
/// one exp per distinct distance.
struct LatticeDistances {
  Eigen::MatrixXd squared;       // units x units
  std::vector<double> distinct;  // sorted distinct squared distances
  std::vector<int> index;        // units * units, row-major, into `distinct`

  explicit LatticeDistances(const Eigen::MatrixX2d& pos) {
    const Eigen::Index m = pos.rows();
    squared.resize(m, m);
    for (Eigen::Index a = 0; a < m; ++a)
      for (Eigen::Index b = 0; b < m; ++b) squared(a, b) = (pos.row(a) - pos.row(b)).squaredNorm();
    std::vector<double> all(squared.data(), squared.data() + squared.size());
    std::sort(all.begin(), all.end());
    for (double v : all)
      if (distinct.empty() || v - distinct.back() > 1e-9) distinct.push_back(v);
    index.resize(static_cast<size_t>(m * m));
    for (Eigen::Index a = 0; a < m; ++a) {
      for (Eigen::Index b = 0; b < m; ++b) {
        const double v = squared(a, b);
        auto it = std::lower_bound(distinct.begin(), distinct.end(), v - 1e-9);
        index[static_cast<size_t>(a * m + b)] = static_cast<int>(it - distinct.begin());
      }
    }
  }
};

void check_samples(const Eigen::MatrixXd& samples, const SomShape& shape) {
  if (shape.rows < 1 || shape.cols < 1) {
    throw std::invalid_argument("SOM: lattice must be at least 1 x 1, got " +
                                std::to_string(shape.rows) + " x " + std::to_string(shape.cols));
  }
  if (samples.rows() < 1 || samples.cols() < 1) {
    throw std::invalid_argument("SOM: no samples to train on");
  }
  if (!samples.allFinite()) {
    throw std::invalid_argument("SOM: the samples contain NaN or infinite values");
  }
}

/// Leading eigenvectors of a symmetric positive semi-definite matrix by subspace iteration
/// (deterministic start), with Rayleigh-Ritz ordering; columns scaled by sqrt(eigenvalue).
Eigen::MatrixXd leading_components(const Eigen::MatrixXd& cov, int count) {
  const Eigen::Index d = cov.rows();
  count = static_cast<int>(std::min<Eigen::Index>(count, d));
  Rng rng(0x5EED);
  Eigen::MatrixXd v(d, count);
  for (Eigen::Index i = 0; i < v.size(); ++i) v.data()[i] = uniform01(rng) - 0.5;
  Eigen::HouseholderQR<Eigen::MatrixXd> qr;
  for (int it = 0; it < 300; ++it) {
    qr.compute(cov * v);
    Eigen::MatrixXd next = qr.householderQ() * Eigen::MatrixXd::Identity(d, count);
    const double change = (next * (next.transpose() * v) - v).norm();
    v = std::move(next);
    if (change < 1e-9) break;
  }
  const Eigen::MatrixXd small = v.transpose() * cov * v;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(small);
  Eigen::MatrixXd out(d, count);
  for (int c = 0; c < count; ++c) {
    const Eigen::Index src = count - 1 - c;  // eigenvalues ascend
    const double lambda = std::max(0.0, eig.eigenvalues()(src));
    out.col(c) = v * eig.eigenvectors().col(src) * std::sqrt(lambda);
  }
  return out;
}

/// Covariance of the rows (dim x dim) with the float product kernels (the O(n d^2) step).
Eigen::MatrixXd covariance(const Eigen::MatrixXd& samples, const Eigen::RowVectorXd& mean) {
  const Eigen::Index n = samples.rows();
  const Eigen::Index d = samples.cols();
  if (n < 2) return Eigen::MatrixXd::Zero(d, d);
  RowMatrixXf centred = (samples.rowwise() - mean).cast<float>();
  RowMatrixXf transposed = centred.transpose();
  const auto packed =
      simd::PackedMatrix::from_rows(centred.data(), static_cast<size_t>(d), static_cast<int>(n),
                                    static_cast<int>(d), simd::active_level());
  RowMatrixXf product(d, d);
  simd::matmul(transposed.data(), static_cast<size_t>(n), static_cast<int>(d), packed,
               product.data(), static_cast<size_t>(d));
  Eigen::MatrixXd cov = product.cast<double>() / static_cast<double>(n - 1);
  return 0.5 * (cov + cov.transpose());
}

}  // namespace

const char* lattice_name(Lattice lattice) {
  return lattice == Lattice::kHexagonal ? "hexagonal" : "rectangular";
}

bool parse_lattice(const std::string& text, Lattice& out) {
  if (text == "hexagonal" || text == "hex") {
    out = Lattice::kHexagonal;
    return true;
  }
  if (text == "rectangular" || text == "rect") {
    out = Lattice::kRectangular;
    return true;
  }
  return false;
}

Eigen::MatrixX2d lattice_positions(const SomShape& shape) {
  Eigen::MatrixX2d pos(shape.units(), 2);
  const double row_step = shape.lattice == Lattice::kHexagonal ? std::sqrt(3.0) / 2.0 : 1.0;
  for (int r = 0; r < shape.rows; ++r) {
    for (int c = 0; c < shape.cols; ++c) {
      const double shift = (shape.lattice == Lattice::kHexagonal && (r % 2) == 1) ? 0.5 : 0.0;
      pos(r * shape.cols + c, 0) = c + shift;
      pos(r * shape.cols + c, 1) = r * row_step;
    }
  }
  return pos;
}

double schedule_value(Decay decay, double start, double end, double t) {
  t = std::clamp(t, 0.0, 1.0);
  switch (decay) {
    case Decay::kLinear:
      return start + (end - start) * t;
    case Decay::kExponential:
      if (start <= 0.0 || end <= 0.0) return start + (end - start) * t;
      return start * std::pow(end / start, t);
    case Decay::kInverseTime:
      if (start <= 0.0 || end <= 0.0) return start + (end - start) * t;
      return start / (1.0 + t * (start / end - 1.0));
  }
  return start;
}

struct Som::BmuCache {
  BmuCache(const Eigen::MatrixXd& prototypes)
      : centre(prototypes.colwise().mean()), search(prototypes, centre) {}
  Eigen::RowVectorXd centre;
  som_detail::BmuSearch search;
};

Som::Som(SomShape shape, Eigen::MatrixXd prototypes)
    : shape_(shape), prototypes_(std::move(prototypes)), positions_(lattice_positions(shape)) {
  if (prototypes_.rows() != shape_.units()) {
    throw std::invalid_argument("Som: " + std::to_string(prototypes_.rows()) +
                                " prototypes for a lattice of " + std::to_string(shape_.units()) +
                                " units");
  }
  // Prepared once: a model that maps one vector at a time (prediction) would otherwise convert
  // and pack every prototype per query.
  bmu_cache_ = std::make_shared<const BmuCache>(prototypes_);
}

int Som::bmu(const Eigen::VectorXd& sample) const {
  Eigen::MatrixXd one = sample.transpose();
  return bmus(one, 1).front();
}

std::vector<int> Som::bmus(const Eigen::MatrixXd& samples, int threads) const {
  if (samples.cols() != prototypes_.cols()) {
    throw std::invalid_argument("Som: samples have " + std::to_string(samples.cols()) +
                                " values, the prototypes " + std::to_string(prototypes_.cols()));
  }
  std::vector<int> out(samples.rows());
  if (samples.rows() == 0) return out;
  std::vector<float> partial(samples.rows());
  const std::shared_ptr<const BmuCache> cache =
      bmu_cache_ ? bmu_cache_ : std::make_shared<const BmuCache>(prototypes_);
  cache->search.run(augmented_rows(samples.rowwise() - cache->centre), out.data(), partial.data(),
                    threads);
  return out;
}

Eigen::MatrixX2d Som::bmu_positions(const Eigen::MatrixXd& samples, int threads) const {
  const std::vector<int> b = bmus(samples, threads);
  Eigen::MatrixX2d pos(samples.rows(), 2);
  for (Eigen::Index i = 0; i < samples.rows(); ++i) pos.row(i) = positions_.row(b[i]);
  return pos;
}

int Som::nearest_unit(const Eigen::Vector2d& lattice_point) const {
  Eigen::Index j = 0;
  (positions_.rowwise() - lattice_point.transpose()).rowwise().squaredNorm().minCoeff(&j);
  return static_cast<int>(j);
}

std::vector<int> Som::neighbours(int unit) const {
  std::vector<int> out;
  for (int j = 0; j < units(); ++j) {
    if (j != unit && (positions_.row(j) - positions_.row(unit)).norm() <= kNeighbourDistance) {
      out.push_back(j);
    }
  }
  return out;
}

Eigen::MatrixXd Som::u_matrix() const {
  Eigen::MatrixXd u(shape_.rows, shape_.cols);
  for (int j = 0; j < units(); ++j) {
    const std::vector<int> nb = neighbours(j);
    double sum = 0.0;
    for (int k : nb) sum += (prototypes_.row(j) - prototypes_.row(k)).norm();
    u(j / shape_.cols, j % shape_.cols) = nb.empty() ? 0.0 : sum / static_cast<double>(nb.size());
  }
  return u;
}

double Som::quantization_error(const Eigen::MatrixXd& samples) const {
  if (samples.rows() == 0) return 0.0;
  const std::vector<int> b = bmus(samples);
  double sum = 0.0;
  for (Eigen::Index i = 0; i < samples.rows(); ++i) {
    sum += (samples.row(i) - prototypes_.row(b[i])).norm();
  }
  return sum / static_cast<double>(samples.rows());
}

double Som::topographic_error(const Eigen::MatrixXd& samples) const {
  if (samples.rows() == 0 || units() < 2) return 0.0;
  int errors = 0;
  for (Eigen::Index i = 0; i < samples.rows(); ++i) {
    const Eigen::VectorXd d = (prototypes_.rowwise() - samples.row(i)).rowwise().squaredNorm();
    Eigen::Index first = 0;
    d.minCoeff(&first);
    Eigen::Index second = first == 0 ? 1 : 0;
    for (Eigen::Index j = 0; j < d.size(); ++j) {
      if (j != first && d(j) < d(second)) second = j;
    }
    if ((positions_.row(first) - positions_.row(second)).norm() > kNeighbourDistance) ++errors;
  }
  return static_cast<double>(errors) / static_cast<double>(samples.rows());
}

double initial_radius(const SomShape& shape, const SomTrainOptions& options) {
  if (options.radius_start > 0.0) return options.radius_start;
  return std::max(1.0, std::max(shape.rows, shape.cols) / 4.0);
}

Eigen::MatrixXd initial_prototypes(const Eigen::MatrixXd& samples, const SomShape& shape,
                                   const SomTrainOptions& options) {
  check_samples(samples, shape);
  const int m = shape.units();
  const Eigen::Index d = samples.cols();
  Eigen::MatrixXd w(m, d);
  if (options.init == SomInit::kRandomSamples) {
    Rng rng(derive_seed(options.seed, {0x1417}));
    const auto n = static_cast<size_t>(samples.rows());
    std::vector<size_t> order = random_permutation(n, rng);
    for (int j = 0; j < m; ++j) {
      const size_t pick = static_cast<size_t>(j) < n ? order[j] : uniform_index(rng, n);
      w.row(j) = samples.row(static_cast<Eigen::Index>(pick));
    }
    return w;
  }
  // Linear initialisation: the mean plus the leading principal components, the first along the
  // longer lattice axis, spread over [-1, 1] x sqrt(eigenvalue).
  const Eigen::RowVectorXd mean = samples.colwise().mean();
  const Eigen::MatrixXd components = leading_components(covariance(samples, mean), 2);
  const Eigen::MatrixX2d pos = lattice_positions(shape);
  const int long_axis = shape.cols >= shape.rows ? 0 : 1;
  const int axes[2] = {long_axis, 1 - long_axis};
  Eigen::MatrixX2d coords(m, 2);
  for (int a = 0; a < 2; ++a) {
    const Eigen::VectorXd p = pos.col(axes[a]);
    const double lo = p.minCoeff();
    const double hi = p.maxCoeff();
    for (int j = 0; j < m; ++j) coords(j, a) = hi > lo ? 2.0 * (p(j) - lo) / (hi - lo) - 1.0 : 0.0;
  }
  for (int j = 0; j < m; ++j) {
    Eigen::RowVectorXd row = mean;
    for (Eigen::Index c = 0; c < components.cols(); ++c) {
      row += coords(j, c) * components.col(c).transpose();
    }
    w.row(j) = row;
  }
  return w;
}

namespace {

SomTrainResult train_batch(const Eigen::MatrixXd& samples, const SomShape& shape,
                           const SomTrainOptions& options) {
  const int m = shape.units();
  const int n = static_cast<int>(samples.rows());
  const int d = static_cast<int>(samples.cols());
  const Eigen::MatrixX2d pos = lattice_positions(shape);
  const LatticeDistances lattice(pos);
  Eigen::MatrixXd w = initial_prototypes(samples, shape, options);

  // Everything relative to the samples' mean (see BmuSearch); the sums below are of centred
  // samples, so the mean is added back to the new prototypes.
  const Eigen::RowVectorXd centre = samples.colwise().mean();
  // Equal samples (every trial of a tool-pose has the same features) share one BMU: they are
  // searched once and weighted by their count, the same update with less work.
  const UniqueRows unique = unique_rows(samples);
  const int u = static_cast<int>(unique.rows.size());
  Eigen::MatrixXd centred(u, d);
  for (int i = 0; i < u; ++i) centred.row(i) = samples.row(unique.rows[i]) - centre;
  const RowMatrixXf rows = augmented_rows(centred);
  const Eigen::VectorXd sample_norms = centred.rowwise().squaredNorm();
  std::vector<int> bmu(u);
  std::vector<float> partial(u);
  RowMatrixXd sums(m, d);
  RowMatrixXf sums_f(m, d);
  std::vector<double> counts(m);
  RowMatrixXf h(m, m);
  RowMatrixXf numerator(m, d);
  std::vector<float> kernel(lattice.distinct.size());
  const double r0 = initial_radius(shape, options);
  const double r1 = options.radius_end;
  // Per-unit work is split among threads only when there is enough of it.
  const int threads =
      std::max(1, std::min(resolve_threads(options.threads),
                           static_cast<int>((static_cast<int64_t>(u) * d) / 100000)));

  SomTrainResult result;
  auto search = [&] {
    som_detail::BmuSearch(w, centre).run(rows, bmu.data(), partial.data(), options.threads);
    double qe = 0.0;
    for (int i = 0; i < u; ++i) {
      qe += unique.counts[i] * std::sqrt(std::max(0.0, sample_norms(i) + partial[i]));
    }
    result.quantization_error.push_back(qe / n);
  };

  const int epochs = std::max(0, options.epochs);
  for (int epoch = 0; epoch < epochs; ++epoch) {
    search();
    const double t = epochs > 1 ? static_cast<double>(epoch) / (epochs - 1) : 1.0;
    const double radius = std::max(1e-6, schedule_value(options.radius_decay, r0, r1, t));
    for (size_t q = 0; q < kernel.size(); ++q) {
      kernel[q] = static_cast<float>(std::exp(-lattice.distinct[q] / (2.0 * radius * radius)));
    }
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b) h(a, b) = kernel[lattice.index[static_cast<size_t>(a * m + b)]];

    // Per-unit sums of the samples, each unit's in sample order whichever thread owns it (the
    // same bytes for any thread count); then numerator = H * sums, denominator = H * counts.
    parallel_ranges(m, threads, [&](int begin, int end) {
      sums.middleRows(begin, end - begin).setZero();
      std::fill(counts.begin() + begin, counts.begin() + end, 0.0);
      for (int i = 0; i < u; ++i) {
        const int b = bmu[i];
        if (b < begin || b >= end) continue;
        sums.row(b) += unique.counts[i] * rows.row(i).head(d).cast<double>();
        counts[b] += unique.counts[i];
      }
      sums_f.middleRows(begin, end - begin) = sums.middleRows(begin, end - begin).cast<float>();
    });
    const auto packed = simd::PackedMatrix::from_rows(sums_f.data(), static_cast<size_t>(d), m, d,
                                                      simd::active_level());
    parallel_ranges(m, threads, [&](int begin, int end) {
      simd::matmul(h.data() + static_cast<size_t>(begin) * m, static_cast<size_t>(m), end - begin,
                   packed, numerator.data() + static_cast<size_t>(begin) * d,
                   static_cast<size_t>(d));
      for (int j = begin; j < end; ++j) {
        double den = 0.0;
        for (int k = 0; k < m; ++k) den += static_cast<double>(h(j, k)) * counts[k];
        if (den > 1e-30) w.row(j) = numerator.row(j).cast<double>() / den + centre;
      }
    });
  }
  search();
  result.som = Som(shape, std::move(w));
  return result;
}

SomTrainResult train_sequential(const Eigen::MatrixXd& samples, const SomShape& shape,
                                const SomTrainOptions& options) {
  const int m = shape.units();
  const auto n = static_cast<size_t>(samples.rows());
  const Eigen::MatrixX2d pos = lattice_positions(shape);
  const LatticeDistances lattice(pos);
  Eigen::MatrixXd w = initial_prototypes(samples, shape, options);
  Rng rng(derive_seed(options.seed, {0x5E9}));
  const double r0 = initial_radius(shape, options);
  const double r1 = options.radius_end;
  const int epochs = std::max(0, options.epochs);
  const double total_steps = static_cast<double>(epochs) * static_cast<double>(n);

  SomTrainResult result;
  auto record = [&] {
    Som snapshot(shape, w);
    result.quantization_error.push_back(snapshot.quantization_error(samples));
  };
  double step = 0.0;
  for (int epoch = 0; epoch < epochs; ++epoch) {
    record();
    for (size_t i : random_permutation(n, rng)) {
      const double t = total_steps > 1.0 ? step / (total_steps - 1.0) : 1.0;
      const double radius = std::max(1e-6, schedule_value(options.radius_decay, r0, r1, t));
      const double rate = schedule_value(options.learning_rate_decay, options.learning_rate_start,
                                         options.learning_rate_end, t);
      const auto x = samples.row(static_cast<Eigen::Index>(i));
      Eigen::Index b = 0;
      (w.rowwise() - x).rowwise().squaredNorm().minCoeff(&b);
      for (int j = 0; j < m; ++j) {
        const double hj = std::exp(-lattice.squared(b, j) / (2.0 * radius * radius));
        if (hj > 1e-12) w.row(j) += rate * hj * (x - w.row(j));
      }
      step += 1.0;
    }
  }
  record();
  result.som = Som(shape, std::move(w));
  return result;
}

}  // namespace

SomTrainResult train_som(const Eigen::MatrixXd& samples, const SomShape& shape,
                         const SomTrainOptions& options) {
  check_samples(samples, shape);
  if (options.epochs < 0) throw std::invalid_argument("SOM: epochs must be >= 0");
  if (options.radius_end <= 0.0) throw std::invalid_argument("SOM: radius_end must be > 0");
  if (options.algorithm == SomAlgorithm::kSequential) {
    return train_sequential(samples, shape, options);
  }
  return train_batch(samples, shape, options);
}

Som train_som_batch_reference(const Eigen::MatrixXd& samples, const SomShape& shape,
                              const SomTrainOptions& options) {
  check_samples(samples, shape);
  const int m = shape.units();
  const int n = static_cast<int>(samples.rows());
  const int d = static_cast<int>(samples.cols());
  const Eigen::MatrixX2d pos = lattice_positions(shape);
  const Eigen::MatrixXd w0 = initial_prototypes(samples, shape, options);
  // Plain row-major arrays: x[i * d + k], w[j * d + k].
  std::vector<double> x(static_cast<size_t>(n) * d);
  std::vector<double> w(static_cast<size_t>(m) * d);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < d; ++k) x[static_cast<size_t>(i) * d + k] = samples(i, k);
  for (int j = 0; j < m; ++j)
    for (int k = 0; k < d; ++k) w[static_cast<size_t>(j) * d + k] = w0(j, k);
  const double r0 = initial_radius(shape, options);
  const int epochs = std::max(0, options.epochs);
  std::vector<int> bmu(n);
  std::vector<double> next(w.size());
  std::vector<double> num(d);
  for (int epoch = 0; epoch < epochs; ++epoch) {
    for (int i = 0; i < n; ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (int j = 0; j < m; ++j) {
        double dist = 0.0;
        for (int k = 0; k < d; ++k) {
          const double diff = x[static_cast<size_t>(i) * d + k] - w[static_cast<size_t>(j) * d + k];
          dist += diff * diff;
        }
        if (dist < best) {
          best = dist;
          bmu[i] = j;
        }
      }
    }
    const double t = epochs > 1 ? static_cast<double>(epoch) / (epochs - 1) : 1.0;
    const double radius =
        std::max(1e-6, schedule_value(options.radius_decay, r0, options.radius_end, t));
    next = w;
    for (int j = 0; j < m; ++j) {
      std::fill(num.begin(), num.end(), 0.0);
      double den = 0.0;
      for (int i = 0; i < n; ++i) {
        const double dx = pos(j, 0) - pos(bmu[i], 0);
        const double dy = pos(j, 1) - pos(bmu[i], 1);
        const double h = std::exp(-(dx * dx + dy * dy) / (2.0 * radius * radius));
        for (int k = 0; k < d; ++k) num[k] += h * x[static_cast<size_t>(i) * d + k];
        den += h;
      }
      if (den > 1e-30)
        for (int k = 0; k < d; ++k) next[static_cast<size_t>(j) * d + k] = num[k] / den;
    }
    w.swap(next);
  }
  Eigen::MatrixXd out(m, d);
  for (int j = 0; j < m; ++j)
    for (int k = 0; k < d; ++k) out(j, k) = w[static_cast<size_t>(j) * d + k];
  return Som(shape, std::move(out));
}

}  // namespace affordflow::learning
