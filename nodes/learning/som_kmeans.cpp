#include "learning/som_kmeans.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace affordflow::learning {

SomKMeansResult som_kmeans(const Som& som, const std::vector<int>& sample_bmus, int k_min,
                           int k_max, double balance_weight, const KMeansOptions& options,
                           Rng& rng) {
  const int units = som.units();
  k_min = std::max(2, k_min);
  k_max = std::min(k_max, units - 1);
  if (k_max < k_min) {
    throw std::invalid_argument("SOM K-means: no K in [" + std::to_string(k_min) + ", " +
                                std::to_string(k_max) + "] for a map of " + std::to_string(units) +
                                " units");
  }
  SomKMeansResult out;
  for (int k = k_min; k <= k_max; ++k) {
    const KMeansResult km = kmeans(som.prototypes(), k, options, rng);
    SomKMeansEntry e;
    e.k = k;
    e.unit_cluster = km.labels;
    e.centroids = km.centroids;
    e.davies_bouldin = davies_bouldin(som.prototypes(), km.labels, km.centroids);
    std::vector<int> sample_clusters;
    sample_clusters.reserve(sample_bmus.size());
    for (int b : sample_bmus) sample_clusters.push_back(km.labels[b]);
    e.balance = cluster_balance(sample_clusters, k);
    e.quality = cluster_quality(e.davies_bouldin, e.balance, balance_weight);
    out.entries.push_back(std::move(e));
    if (out.entries.back().quality < out.entries[out.best].quality) {
      out.best = out.entries.size() - 1;
    }
  }
  return out;
}

}  // namespace affordflow::learning
