// Seeded randomness for the learning algorithms. Every draw goes through std::mt19937_64 and the
// small helpers below, which (unlike std::uniform_int_distribution and std::shuffle) are defined
// here, so the same seed gives the same numbers with any standard library.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <random>
#include <string_view>
#include <utility>
#include <vector>

namespace affordflow::learning {

using Rng = std::mt19937_64;

/// A well-mixed 64-bit value of `value` (splitmix64 finaliser).
uint64_t mix64(uint64_t value);

/// A seed derived from a base seed and a path of integers (e.g. {split, run}): independent streams
/// for independent parts of an experiment, stable whatever order they run in.
uint64_t derive_seed(uint64_t seed, std::initializer_list<uint64_t> path);

/// 64-bit FNV-1a of a text (to derive seeds from names such as a feature preset).
uint64_t hash_text(std::string_view text);

/// Uniform integer in [0, n), n > 0 (rejection sampling: no modulo bias).
size_t uniform_index(Rng& rng, size_t n);

/// Uniform double in [0, 1) with 53 random bits.
double uniform01(Rng& rng);

/// Standard normal draw (Box-Muller, one value per call).
double standard_normal(Rng& rng);

/// Fisher-Yates shuffle.
template <class T>
void shuffle_in_place(std::vector<T>& values, Rng& rng) {
  for (size_t i = values.size(); i > 1; --i) {
    const size_t j = uniform_index(rng, i);
    std::swap(values[i - 1], values[j]);
  }
}

/// A random permutation of 0 .. n-1.
std::vector<size_t> random_permutation(size_t n, Rng& rng);

}  // namespace affordflow::learning
