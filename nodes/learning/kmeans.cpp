#include "learning/kmeans.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace affordflow::learning {
namespace {

/// Squared distances of every row of `samples` to every row of `centroids` (n x k).
Eigen::MatrixXd squared_distances(const Eigen::MatrixXd& samples,
                                  const Eigen::MatrixXd& centroids) {
  const Eigen::VectorXd xn = samples.rowwise().squaredNorm();
  const Eigen::VectorXd cn = centroids.rowwise().squaredNorm();
  Eigen::MatrixXd d = -2.0 * samples * centroids.transpose();
  d.colwise() += xn;
  d.rowwise() += cn.transpose();
  return d.cwiseMax(0.0);
}

/// k-means++: the first centre uniformly, each next one with probability proportional to the
/// squared distance to the nearest centre chosen so far.
Eigen::MatrixXd seed_plus_plus(const Eigen::MatrixXd& samples, int k, Rng& rng) {
  const Eigen::Index n = samples.rows();
  Eigen::MatrixXd centroids(k, samples.cols());
  centroids.row(0) = samples.row(static_cast<Eigen::Index>(uniform_index(rng, n)));
  Eigen::VectorXd nearest = (samples.rowwise() - centroids.row(0)).rowwise().squaredNorm();
  for (int c = 1; c < k; ++c) {
    const double total = nearest.sum();
    Eigen::Index pick = 0;
    if (total > 0.0) {
      const double target = uniform01(rng) * total;
      double acc = 0.0;
      pick = n - 1;
      for (Eigen::Index i = 0; i < n; ++i) {
        acc += nearest(i);
        if (acc > target && nearest(i) > 0.0) {
          pick = i;
          break;
        }
      }
    } else {
      pick = static_cast<Eigen::Index>(uniform_index(rng, n));
    }
    centroids.row(c) = samples.row(pick);
    nearest = nearest.cwiseMin((samples.rowwise() - centroids.row(c)).rowwise().squaredNorm());
  }
  return centroids;
}

KMeansResult lloyd(const Eigen::MatrixXd& samples, Eigen::MatrixXd centroids, int max_iterations) {
  const Eigen::Index n = samples.rows();
  const int k = static_cast<int>(centroids.rows());
  KMeansResult r;
  r.labels.assign(n, -1);
  Eigen::VectorXd best(n);
  for (int it = 0; it < std::max(1, max_iterations); ++it) {
    const Eigen::MatrixXd d = squared_distances(samples, centroids);
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Index j = 0;
      best(i) = d.row(i).minCoeff(&j);
      if (r.labels[i] != static_cast<int>(j)) {
        r.labels[i] = static_cast<int>(j);
        changed = true;
      }
    }
    r.iterations = it + 1;
    if (!changed && it > 0) break;
    Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(k, samples.cols());
    std::vector<int> counts(k, 0);
    for (Eigen::Index i = 0; i < n; ++i) {
      sums.row(r.labels[i]) += samples.row(i);
      ++counts[r.labels[i]];
    }
    for (int c = 0; c < k; ++c) {
      if (counts[c] > 0) {
        centroids.row(c) = sums.row(c) / counts[c];
        continue;
      }
      // Empty cluster: move it onto the sample worst served by its centroid.
      Eigen::Index far = 0;
      best.maxCoeff(&far);
      centroids.row(c) = samples.row(far);
      best(far) = 0.0;
    }
  }
  const Eigen::MatrixXd d = squared_distances(samples, centroids);
  r.inertia = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Index j = 0;
    r.inertia += d.row(i).minCoeff(&j);
    r.labels[i] = static_cast<int>(j);
  }
  r.centroids = std::move(centroids);
  return r;
}

}  // namespace

KMeansResult kmeans(const Eigen::MatrixXd& samples, int k, const KMeansOptions& options, Rng& rng) {
  if (k < 1 || k > samples.rows()) {
    throw std::invalid_argument("kmeans: k = " + std::to_string(k) + " needs 1 <= k <= " +
                                std::to_string(samples.rows()) + " (the number of samples)");
  }
  KMeansResult best;
  best.inertia = std::numeric_limits<double>::infinity();
  for (int restart = 0; restart < std::max(1, options.restarts); ++restart) {
    KMeansResult r = lloyd(samples, seed_plus_plus(samples, k, rng), options.max_iterations);
    if (r.inertia < best.inertia) best = std::move(r);
  }
  return best;
}

int nearest_centroid(const Eigen::MatrixXd& centroids, const Eigen::VectorXd& x) {
  Eigen::Index j = 0;
  (centroids.rowwise() - x.transpose()).rowwise().squaredNorm().minCoeff(&j);
  return static_cast<int>(j);
}

double davies_bouldin(const Eigen::MatrixXd& samples, const std::vector<int>& labels,
                      const Eigen::MatrixXd& centroids) {
  const int k = static_cast<int>(centroids.rows());
  std::vector<double> scatter(k, 0.0);
  std::vector<int> counts(k, 0);
  for (Eigen::Index i = 0; i < samples.rows(); ++i) {
    const int c = labels[i];
    scatter[c] += (samples.row(i) - centroids.row(c)).norm();
    ++counts[c];
  }
  std::vector<int> used;
  for (int c = 0; c < k; ++c) {
    if (counts[c] > 0) {
      scatter[c] /= counts[c];
      used.push_back(c);
    }
  }
  if (used.size() < 2) return std::numeric_limits<double>::infinity();
  double total = 0.0;
  for (int i : used) {
    double worst = 0.0;
    for (int j : used) {
      if (i == j) continue;
      const double separation = (centroids.row(i) - centroids.row(j)).norm();
      if (separation <= 0.0) return std::numeric_limits<double>::infinity();
      worst = std::max(worst, (scatter[i] + scatter[j]) / separation);
    }
    total += worst;
  }
  return total / static_cast<double>(used.size());
}

double cluster_balance(const std::vector<int>& labels, int k) {
  if (k < 2) return 0.0;
  std::vector<double> h(k, 0.0);
  for (int c : labels) h[c] += 1.0;
  const double peak = *std::max_element(h.begin(), h.end());
  if (peak <= 0.0) return 0.0;
  double mean = 0.0;
  for (double& v : h) {
    v /= peak;
    mean += v;
  }
  mean /= k;
  double ss = 0.0;
  for (double v : h) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / (k - 1));
}

KSweepResult kmeans_sweep(const Eigen::MatrixXd& samples, int k_min, int k_max,
                          const KMeansOptions& options, Rng& rng) {
  const int rows = static_cast<int>(samples.rows());
  k_min = std::max(1, k_min);
  k_max = std::min(k_max, rows);
  if (k_max < k_min) {
    throw std::invalid_argument("kmeans_sweep: no K in [" + std::to_string(k_min) + ", " +
                                std::to_string(k_max) + "] for " + std::to_string(rows) +
                                " samples");
  }
  KSweepResult sweep;
  for (int k = k_min; k <= k_max; ++k) {
    KSweepEntry e;
    e.k = k;
    e.result = kmeans(samples, k, options, rng);
    e.davies_bouldin = davies_bouldin(samples, e.result.labels, e.result.centroids);
    sweep.entries.push_back(std::move(e));
    if (sweep.entries.back().davies_bouldin < sweep.entries[sweep.best].davies_bouldin) {
      sweep.best = sweep.entries.size() - 1;
    }
  }
  return sweep;
}

}  // namespace affordflow::learning
