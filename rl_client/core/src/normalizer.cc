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
  const double count = r.pod<double>(), clip = r.pod<double>(), eps = r.pod<double>();
  // NaN fails every comparison below, so each test is written to pass only for good values.
  if (!(count >= 0 && std::isfinite(count))) r.fail("count " + std::to_string(count));
  if (!(clip > 0 && std::isfinite(clip))) r.fail("clip " + std::to_string(clip));
  if (!(eps > 0 && std::isfinite(eps))) r.fail("epsilon " + std::to_string(eps));
  Vec<double> mean(mean_.size()), m2(m2_.size());
  r.vector(mean);
  r.vector(m2);
  if ((m2.array() < 0).any()) r.fail("a sum of squared deviations is negative");
  count_ = count, clip_ = clip, eps_ = eps;
  mean_ = std::move(mean);
  m2_ = std::move(m2);
  refreshCache();
}

}  // namespace reach::rl
