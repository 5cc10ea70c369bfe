// SOM + K-means (thesis 6.3.3.a): K-means over the prototypes of a trained SOM for every K in a
// range, each scored by the quality index Q = DB + weight * b (eq. 6.7), DB the Davies-Bouldin
// index of the prototype clustering and b the balance of the samples' clusters (a sample takes
// the cluster of its BMU). The lowest Q wins.
#pragma once

#include <vector>

#include "learning/kmeans.h"
#include "learning/som.h"

namespace affordflow::learning {

struct SomKMeansEntry {
  int k = 0;
  double davies_bouldin = 0.0;
  double balance = 0.0;
  double quality = 0.0;
  std::vector<int> unit_cluster;  ///< cluster of every SOM unit
  Eigen::MatrixXd centroids;      ///< k x dim, in prototype space
};

struct SomKMeansResult {
  std::vector<SomKMeansEntry> entries;  ///< k = k_min .. k_max (clipped to units - 1)
  size_t best = 0;
  const SomKMeansEntry& best_entry() const { return entries[best]; }
};

/// sample_bmus: the BMU of every sample the balance term counts (usually the training samples).
SomKMeansResult som_kmeans(const Som& som, const std::vector<int>& sample_bmus, int k_min,
                           int k_max, double balance_weight, const KMeansOptions& options,
                           Rng& rng);

}  // namespace affordflow::learning
