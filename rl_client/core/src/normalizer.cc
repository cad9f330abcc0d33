#include "reach/rl/normalizer.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace reach::rl {

Normalizer::Normalizer(int dim, double clip, double eps)
    : mean_(Vec<double>::Zero(dim)), m2_(Vec<double>::Zero(dim)), clip_(clip), eps_(eps) {
  refreshCache();
}

void Normalizer::update(const ConstMatRef<Real>& batch) {
  const double n = static_cast<double>(batch.cols());
  if (n == 0) return;
  const Mat<double> x = batch.cast<double>();
  const Vec<double> batch_mean = x.rowwise().mean();
  const Vec<double> batch_m2 = (x.colwise() - batch_mean).rowwise().squaredNorm();
  const double total = count_ + n;
  const Vec<double> delta = batch_mean - mean_;
  mean_ += delta * (n / total);
  m2_ += batch_m2 + delta.cwiseAbs2() * (count_ * n / total);
  count_ = total;
  refreshCache();
}

Vec<double> Normalizer::stddev() const {
  if (count_ < 1) return Vec<double>::Ones(mean_.size());
  return (m2_ / count_).cwiseSqrt();
}

void Normalizer::refreshCache() {
  const Vec<double> sd = stddev().cwiseMax(eps_);
  shift_ = mean_.cast<Real>();
  scale_ = sd.cwiseInverse().cast<Real>();
}

void Normalizer::normalize(const ConstMatRef<Real>& x, MatRef<Real> out) const {
  const Real c = static_cast<Real>(clip_);
  out = ((x.colwise() - shift_).array().colwise() * scale_.array()).cwiseMax(-c).cwiseMin(c);
}

void Normalizer::save(nn::BinaryWriter& w) const {
  w.tag("normalizer");
  w.pod(static_cast<std::int32_t>(dim()));
  w.pod(count_);
  w.pod(clip_);
  w.pod(eps_);
  w.vector(mean_);
  w.vector(m2_);
}

void Normalizer::load(nn::BinaryReader& r) {
  r.expectTag("normalizer");
  if (r.pod<std::int32_t>() != dim()) throw std::runtime_error("checkpoint: normaliser size");
  count_ = r.pod<double>();
  clip_ = r.pod<double>();
  eps_ = r.pod<double>();
  // NaN fails every comparison below, so each test is written to pass only for good values.
  if (!(count_ >= 0 && std::isfinite(count_))) r.fail("count " + std::to_string(count_));
  if (!(clip_ > 0 && std::isfinite(clip_))) r.fail("clip " + std::to_string(clip_));
  if (!(eps_ > 0 && std::isfinite(eps_))) r.fail("epsilon " + std::to_string(eps_));
  r.vector(mean_);
  r.vector(m2_);
  if ((m2_.array() < 0).any()) r.fail("a sum of squared deviations is negative");
  refreshCache();
}

}  // namespace reach::rl
