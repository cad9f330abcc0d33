#pragma once
// What an optimiser sees of a layer's parameters: a flat block of values and the gradients
// accumulated for them (same size), wherever the layer keeps them.
#include <Eigen/Core>
#include <algorithm>
#include <vector>

namespace reach::nn {

template <typename T>
struct ParamView {
  T* value;
  T* grad;
  Eigen::Index size;
};

// Helpers for networks that list their blocks in params() (replicas in data-parallel
// training): both lists in the same order, of the same sizes.
template <typename T>
Eigen::Index countParams(const std::vector<ParamView<T>>& p) {
  Eigen::Index n = 0;
  for (const auto& v : p) n += v.size;
  return n;
}
template <typename T>
void copyParams(const std::vector<ParamView<T>>& from, const std::vector<ParamView<T>>& to) {
  for (std::size_t i = 0; i < to.size(); ++i) {
    std::copy(from[i].value, from[i].value + from[i].size, to[i].value);
  }
}
template <typename T>
void addGrads(const std::vector<ParamView<T>>& from, const std::vector<ParamView<T>>& to) {
  for (std::size_t i = 0; i < to.size(); ++i) {
    for (Eigen::Index k = 0; k < to[i].size; ++k) to[i].grad[k] += from[i].grad[k];
  }
}

}  // namespace reach::nn
