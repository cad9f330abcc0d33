#pragma once
// Running mean / standard deviation of observation features (parallel-variance merge of batch
// statistics), applied as clip((x - mean) / max(std, eps), -clip, clip) as in the HER paper's
// baselines. Statistics accumulate in double so millions of updates do not drift.
#include <cstdint>

#include "reach/nn/binary_io.h"
#include "reach/rl/nn_types.h"

namespace reach::rl {

class Normalizer {
 public:
  Normalizer() = default;
  explicit Normalizer(int dim, double clip = 5.0, double eps = 1e-2);

  void update(const ConstMatRef<Real>& batch);  // dim x n, one sample per column
  // out may alias x.
  void normalize(const ConstMatRef<Real>& x, MatRef<Real> out) const;

  int dim() const { return static_cast<int>(mean_.size()); }
  double count() const { return count_; }
  const Vec<double>& mean() const { return mean_; }
  Vec<double> stddev() const;

  void save(nn::BinaryWriter& w) const;
  void load(nn::BinaryReader& r);

 private:
  void refreshCache();
  Vec<double> mean_, m2_;
  double count_ = 0.0;
  double clip_ = 5.0, eps_ = 1e-2;
  VecR shift_, scale_;  // float copies used on the hot path
};

}  // namespace reach::rl
