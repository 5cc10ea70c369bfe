// K-means (Lloyd iterations, k-means++ seeding, restarts), the Davies-Bouldin index, the cluster
// balance term b of the thesis (6.3, eq. 6.10) and a sweep over K. Samples are matrix rows;
// distances are Euclidean in whatever unit the rows are in.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "learning/random.h"

namespace affordflow::learning {

struct KMeansOptions {
  int restarts = 10;         ///< independent k-means++ seedings; the lowest inertia wins
  int max_iterations = 300;  ///< Lloyd iterations per restart (stops early when labels settle)
};

struct KMeansResult {
  Eigen::MatrixXd centroids;  ///< k x dim
  std::vector<int> labels;    ///< one cluster index in [0, k) per sample
  double inertia = 0.0;       ///< sum of squared distances of samples to their centroid
  int iterations = 0;         ///< Lloyd iterations of the winning restart
};

/// K-means of the rows of `samples` into k clusters (1 <= k <= rows). A cluster left empty during
/// the iterations is re-seeded with the sample farthest from its centroid, so every cluster of
/// the result has members when rows >= k.
KMeansResult kmeans(const Eigen::MatrixXd& samples, int k, const KMeansOptions& options, Rng& rng);

/// Index of the nearest centroid (row of `centroids`) to x; ties go to the lowest index.
int nearest_centroid(const Eigen::MatrixXd& centroids, const Eigen::VectorXd& x);

/// Davies-Bouldin index: (1/k) sum_i max_{j != i} (s_i + s_j) / |c_i - c_j|, with s_i the mean
/// distance of cluster i's members to its centroid c_i (thesis eq. 6.8-6.9). Lower is better.
/// Clusters without members are left out; fewer than two clusters with members gives +inf, and
/// two coinciding centroids give +inf.
double davies_bouldin(const Eigen::MatrixXd& samples, const std::vector<int>& labels,
                      const Eigen::MatrixXd& centroids);

/// Balance term b = std(h / max(h)), h the histogram of `labels` over k clusters, std with the
/// n - 1 normalisation of MATLAB's std (the thesis's tooling). 0 for perfectly even clusters.
double cluster_balance(const std::vector<int>& labels, int k);

/// Thesis eq. 6.7: Q = DB + weight * b (weight 2 in the thesis). Lower is better.
inline double cluster_quality(double davies_bouldin_index, double balance, double weight = 2.0) {
  return davies_bouldin_index + weight * balance;
}

struct KSweepEntry {
  int k = 0;
  double davies_bouldin = std::numeric_limits<double>::infinity();
  KMeansResult result;
};

struct KSweepResult {
  std::vector<KSweepEntry> entries;  ///< k = k_min .. k_max in order
  size_t best = 0;                   ///< entry with the lowest Davies-Bouldin index (first on ties)
  const KSweepEntry& best_entry() const { return entries[best]; }
};

/// K-means for every k in [k_min, k_max] (clipped to the number of rows), each scored by the
/// Davies-Bouldin index (thesis 6.2: K = 2 .. tool-poses / 2, pick the lowest index).
KSweepResult kmeans_sweep(const Eigen::MatrixXd& samples, int k_min, int k_max,
                          const KMeansOptions& options, Rng& rng);

}  // namespace affordflow::learning
