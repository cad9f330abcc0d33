#include "reach/vision/classical_extractor.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "reach/vision/feasible_region.h"

namespace reach::vision {
namespace {

// Pixels around the blob's box that the fits see (an upright outline fits its blob's box).
constexpr int kUprightPad = 3;

int brightness(const Frame& f, int w, int r, int c) {
  const std::uint8_t* p = f.rgb.data() + 3 * (static_cast<std::size_t>(r) * w + c);
  return std::max({p[0], p[1], p[2]});
}

double coverage(double sd) { return std::clamp(0.5 - sd, 0.0, 1.0); }

// Least squares of (area coverage - label) over a shift of the outline in the image. For a
// pixel centre at distance s from a straight edge, coverage 0.5 - s has zero mean error
// against point-sampled labels, so the fit is unbiased and uses every boundary pixel.
Eigen::Vector2d fitShift(const ConvexPolygon& poly, const std::vector<KnownPixel>& known) {
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  for (int it = 0; it < 10; ++it) {
    Eigen::Matrix2d h = 1e-6 * Eigen::Matrix2d::Identity();
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    for (const KnownPixel& k : known) {
      if (!poly.nearBox(k.uv - shift, 1.0)) continue;
      Eigen::Vector2d n = Eigen::Vector2d::Zero();
      const double c = 0.5 - poly.signedDistance(k.uv - shift, &n);
      if (c <= 0.0 || c >= 1.0) continue;
      h += n * n.transpose();
      g += (c - k.inside) * n;
    }
    const Eigen::Vector2d step = -h.ldlt().solve(g);
    const double len = step.norm();
    shift += len > 1.0 ? step / len : step;  // trust region of a pixel
    if (len < 1e-4) break;
  }
  return shift;
}

// Under blur an edge is a ramp: the share of a pixel at distance s outside the outline is
// about Phi(-s / sigma). Least squares of the shares over a shift, by Gauss-Newton.
Eigen::Vector2d fitShiftBlurred(const ConvexPolygon& poly, const std::vector<KnownPixel>& known,
                                double sigma) {
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  const double reach = 3.0 * sigma + 0.5;
  for (int it = 0; it < 3; ++it) {  // the caller's outer loop iterates too
    Eigen::Matrix2d h = 1e-6 * Eigen::Matrix2d::Identity();
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    for (const KnownPixel& k : known) {
      if (!poly.nearBox(k.uv - shift, reach)) continue;
      Eigen::Vector2d n = Eigen::Vector2d::Zero();
      const double sd = poly.signedDistance(k.uv - shift, &n);
      if (std::abs(sd) > reach) continue;
      const double model = 0.5 * std::erfc(sd / (sigma * std::numbers::sqrt2));
      const double slope =
          std::exp(-0.5 * sd * sd / (sigma * sigma)) / (sigma * std::sqrt(2 * std::numbers::pi));
      const Eigen::Vector2d jr = slope * n;  // d model / d shift
      h += jr * jr.transpose();
      g += (model - k.inside) * jr;
    }
    const Eigen::Vector2d step = -h.ldlt().solve(g);
    const double len = step.norm();
    shift += len > 1.0 ? step / len : step;
    if (len < 1e-4) break;
  }
  return shift;
}

// d(u, v) / d(x, y) of the image of a table point at height z.
Eigen::Matrix2d imageJacobian(const CameraView& view, const Eigen::Vector3d& p) {
  constexpr double h = 1e-4;
  const auto uv = [&](double dx, double dy) {
    return view.project(p + Eigen::Vector3d(dx, dy, 0)).value_or(Eigen::Vector2d::Zero());
  };
  Eigen::Matrix2d j;
  j.col(0) = (uv(h, 0) - uv(-h, 0)) / (2 * h);
  j.col(1) = (uv(0, h) - uv(0, -h)) / (2 * h);
  return j;
}

}  // namespace

const char* statusName(ExtractionStatus s) {
  switch (s) {
    case ExtractionStatus::kFound:
      return "found";
    case ExtractionStatus::kNoTarget:
      return "no_target";
    case ExtractionStatus::kSeveralBlobs:
      return "several_blobs";
    case ExtractionStatus::kMostlyHidden:
      return "mostly_hidden";
    case ExtractionStatus::kNotACylinder:
      return "not_a_cylinder";
    case ExtractionStatus::kUncertain:
      return "uncertain";
  }
  return "unknown";
}

struct ClassicalExtractor::Fit {
  CylinderPose pose;
  double yaw = 0.0;
  bool lying = false;
  ConvexPolygon outline;
  double inconsistency = 1e9;  // contradicted known pixels per perimeter pixel
  double visible = 0.0;
  double uncertainty = 1e9;  // metres: how far the agreeing positions reach from the estimate
};

struct ClassicalExtractor::Scratch {
  explicit Scratch(int rim_points) : projector(rim_points) {}
  cv::Mat labels, stats, centroids;
  std::vector<int> group;                    // component labels that make up the target
  std::array<std::size_t, 766> histogram{};  // of sum |frame - background|
  std::vector<std::uint8_t> first;           // the target's first pass, under noise
  // Under noise, near the target: each pixel's background share (-1: not looked at).
  std::vector<float> background_share;
  std::vector<float> mix_a, mix_k;  // each pixel's unmixing, for the second pass
  std::vector<KnownPixel> known;
  std::vector<KnownPixel> known_soft;  // under noise: each pixel's cylinder share (0 ... 1)
  std::vector<KnownPixel> known_cap;   // target pixels: on the cap (1) or the side (0)
  ConvexPolygon cap;
  FeasibleRegion feasible;
  std::vector<double> residual, residual_step;
  SilhouetteProjector projector;
  ConvexPolygon poly;
};

ClassicalExtractor::ClassicalExtractor(BackgroundModel background, CylinderGeometry geometry,
                                       ClassicalConfig config)
    : background_(std::move(background)),
      geometry_(geometry),
      config_(config),
      scratch_(std::make_unique<Scratch>(config.rim_points)) {
  // One frame is small: OpenCV's worker threads cost more than they save, and an extractor
  // must run on one core beside the trainer.
  cv::setNumThreads(1);
  background_.mean();  // throws now for an empty model, not at the first frame
}

ClassicalExtractor::~ClassicalExtractor() = default;

namespace {

int differenceAt(const std::uint8_t* p, const std::uint8_t* b) {
  return std::abs(p[0] - b[0]) + std::abs(p[1] - b[1]) + std::abs(p[2] - b[2]);
}

int blueExcess(const std::uint8_t* p) { return p[2] - std::max(p[0], p[1]); }

// A pixel under noise and blur is a mix of the cylinder's colour and its background's, the
// background maybe shadowed (by the cylinder itself, on the side away from the light): p = a C
// + k B. a / (a + k) is the cylinder's share of the pixel: the half-way mark keeps the edge
// where it is for any blur, table colour and light, and a shadow beside the cylinder does
// not pull it outwards (as it would against the unshadowed background).
struct Mix {
  double a = 0, k = 1, residual = 0;  // residual: sum |p - a C - k B| over the channels
  double share() const { return a + k > 1e-9 ? a / (a + k) : 0.0; }
};

// Least squares in luma and chroma, chroma weighted down: JPEG keeps luma at full
// resolution and chroma at half, so a colour edge is smeared by a pixel where its luma is not.
std::array<double, 3> lumaChroma(double r, double g, double b) {
  constexpr double wc = 0.4;
  const double y = 0.299 * r + 0.587 * g + 0.114 * b;
  return {y, wc * (b - y), wc * (r - y)};
}

Mix unmix(const std::uint8_t* p, const std::uint8_t* b, const std::array<double, 3>& cyl) {
  const std::array<double, 3> P = lumaChroma(p[0], p[1], p[2]), B = lumaChroma(b[0], b[1], b[2]),
                              C = lumaChroma(cyl[0], cyl[1], cyl[2]);
  double cc = 0, cb = 0, bb = 0, cp = 0, bp = 0;
  for (int j = 0; j < 3; ++j) {
    cc += C[j] * C[j];
    cb += C[j] * B[j];
    bb += B[j] * B[j];
    cp += C[j] * P[j];
    bp += B[j] * P[j];
  }
  Mix m;
  const double det = cc * bb - cb * cb;
  if (det <= 1e-9 * cc * bb) return m;
  m.a = std::max(0.0, (bb * cp - cb * bp) / det);
  m.k = std::max(0.0, (cc * bp - cb * cp) / det);
  for (int j = 0; j < 3; ++j) m.residual += std::abs(p[j] - m.a * cyl[j] - m.k * b[j]);
  return m;
}

}  // namespace

// A rendered frame without sensor noise is point-sampled (every pixel shows one surface):
// the fixed rules are exact. With noise (which comes with blur and JPEG) the thresholds
// follow the noise, measured as the median difference from the episode's own background
// (almost every pixel is unchanged).
void ClassicalExtractor::measureNoise(const Frame& f, const std::vector<std::uint8_t>& bg) {
  Scratch& s = *scratch_;
  const std::size_t n = static_cast<std::size_t>(f.view.width) * f.view.height;
  s.histogram.fill(0);
  const std::uint8_t* p = f.rgb.data();
  const std::uint8_t* b = bg.data();
  // Every fourth pixel tells the median as well and costs a quarter of the hot path's pass.
  constexpr std::size_t kStride = 4;
  std::size_t sampled = 0;
  for (std::size_t i = 0; i < n; i += kStride, p += 3 * kStride, b += 3 * kStride, ++sampled)
    ++s.histogram[differenceAt(p, b)];
  std::size_t seen = 0;
  int median = 0;
  while (median + 1 < static_cast<int>(s.histogram.size()) &&
         (seen += s.histogram[median]) < sampled / 2)
    ++median;
  noisy_ = median >= 1;
  // 3 medians: beyond the tail of the sum of three noisy channel differences.
  changed_threshold_ = std::max(config_.changed_threshold, 3 * median + 6);
  noise_level_ = median;
}

// A changed pixel that is a mix of the cylinder and its background, maybe darkened (a
// blurred edge, a shadow) shows no other thing: its side of the outline is known. The arm's
// grey fits no such mix.
bool ClassicalExtractor::explainedByMix(const std::uint8_t* p, const std::uint8_t* b) const {
  return unmix(p, b, target_colour_).residual <= changed_threshold_;
}

namespace {

// The hot path's first pass: target = differs from the background and has the target's
// colour. The colour test comes first, as almost every pixel fails it.
void targetMask(const Frame& f, const std::vector<std::uint8_t>& bg, const ClassicalConfig& c,
                int changed_threshold, std::vector<std::uint8_t>& target, int* brightest_excess) {
  const std::size_t n = static_cast<std::size_t>(f.view.width) * f.view.height;
  target.resize(n);
  const std::uint8_t* p = f.rgb.data();
  const std::uint8_t* b = bg.data();
  int top = 0;
  for (std::size_t i = 0; i < n; ++i, p += 3, b += 3) {
    const bool t = targetColoured(p, c.min_blue_excess) && differenceAt(p, b) > changed_threshold;
    target[i] = t ? 255 : 0;
    if (t) top = std::max(top, blueExcess(p));
  }
  *brightest_excess = top;
}

// Each pixel's unmixing, computed once per frame: the pixels round the target are each
// other's neighbours many times over.
struct MixCache {
  const Frame& f;
  const std::vector<std::uint8_t>& bg;
  const std::array<double, 3>& cyl;
  std::vector<float>& a;  // -1: not computed yet
  std::vector<float>& k;
  void at(std::size_t i, double* share_a, double* share_k) {
    if (a[i] < 0) {
      const Mix m = unmix(&f.rgb[3 * i], &bg[3 * i], cyl);
      a[i] = static_cast<float>(m.a);
      k[i] = static_cast<float>(m.k);
    }
    *share_a = a[i];
    *share_k = k[i];
  }
};

// The pixel's background share (1: all background, 0: all cylinder), or -1 where it shows
// none of the cylinder's colour.
double backgroundShare(MixCache& mix, int w, int h, int r, int c) {
  const std::size_t i = static_cast<std::size_t>(r) * w + c;
  double ma = 0, mk = 0;
  mix.at(i, &ma, &mk);
  if (ma < 0.1) return -1.0;
  double light = 0;
  int n = 0;
  for (int rr = std::max(0, r - 2); rr <= std::min(h - 1, r + 2); ++rr) {
    for (int cc = std::max(0, c - 2); cc <= std::min(w - 1, c + 2); ++cc) {
      double oa = 0, ok = 0;
      mix.at(static_cast<std::size_t>(rr) * w + cc, &oa, &ok);
      if (oa >= 0.05) continue;
      light += std::min(1.0, ok);
      ++n;
    }
  }
  return mk / std::max(0.05, n > 0 ? light / n : 1.0);
}

// Under noise and blur: the cylinder's pixels are those that are less than half their
// background (as lit there: the light the background pixels around it get, shadowed or not),
// with some of the cylinder's colour, near a pixel the first pass found. Measured against the
// background, not the cylinder's colour, the edge stays put where the cylinder's side is dark.
void relabelTarget(MixCache& mix, const std::vector<std::uint8_t>& first,
                   std::vector<std::uint8_t>& target, std::vector<float>& share) {
  const int w = mix.f.view.width, h = mix.f.view.height;
  target.assign(first.size(), 0);
  share.assign(first.size(), -1.0f);
  mix.a.assign(first.size(), -1.0f);
  mix.k.resize(first.size());
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      if (!first[static_cast<std::size_t>(r) * w + c]) continue;
      for (int rr = std::max(0, r - 2); rr <= std::min(h - 1, r + 2); ++rr) {
        for (int cc = std::max(0, c - 2); cc <= std::min(w - 1, c + 2); ++cc) {
          const std::size_t i = static_cast<std::size_t>(rr) * w + cc;
          if (share[i] != -1.0f) continue;
          const double b = backgroundShare(mix, w, h, rr, cc);
          share[i] = static_cast<float>(b < 0 ? 2.0 : b);
          if (b >= 0 && b < 0.5) target[i] = 255;
        }
      }
    }
  }
}

// The cylinder's colour: the mean of its bluest pixels (its cap, lit from above).
std::array<double, 3> targetColour(const Frame& f, const std::vector<std::uint8_t>& first,
                                   int brightest_excess) {
  std::array<double, 3> sum{};
  int n = 0;
  for (std::size_t i = 0; i < first.size(); ++i) {
    if (!first[i]) continue;
    const std::uint8_t* p = &f.rgb[3 * i];
    if (blueExcess(p) < 0.8 * brightest_excess) continue;
    for (int j = 0; j < 3; ++j) sum[j] += p[j];
    ++n;
  }
  for (double& v : sum) v /= std::max(1, n);
  return sum;
}

// Every stage as an image: changed (differs from the background), target, occluder (changed
// otherwise: the arm moved there, or away from there).
void computeMasks(const Frame& f, const std::vector<std::uint8_t>& bg, int changed_threshold,
                  ClassicalStages& st) {
  const std::size_t n = static_cast<std::size_t>(f.view.width) * f.view.height;
  st.width = f.view.width;
  st.height = f.view.height;
  st.difference.resize(n);
  st.changed.resize(n);
  st.target.resize(n);  // as the extraction found it
  st.occluder.resize(n);
  const std::uint8_t* p = f.rgb.data();
  const std::uint8_t* b = bg.data();
  for (std::size_t i = 0; i < n; ++i, p += 3, b += 3) {
    const int d = differenceAt(p, b);
    const bool changed = d > changed_threshold;
    const bool blue = st.target[i] != 0;
    st.difference[i] = static_cast<std::uint8_t>(d / 3);
    st.changed[i] = changed ? 255 : 0;
    st.occluder[i] = changed && !blue ? 255 : 0;
  }
}

}  // namespace

// The target's blob: the components that make it up and what the fits start from.
struct ClassicalExtractor::Blob {
  std::vector<int> labels;             // component labels (the largest first)
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // bounding box, end exclusive
  double pixels = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // sub-pixel, over pixel centres
  double angle = 0.0;         // of its long axis in the image (second moments)
  double group_radius = 0.0;  // pixels: one cylinder, lying, spans no more
  bool flat_cap = false;      // its bright part is evenly lit: an upright cylinder's cap
  bool contains(int label) const {
    return label != 0 && std::find(labels.begin(), labels.end(), label) != labels.end();
  }
};

void ClassicalExtractor::setEpisodeBackground(const Frame& empty) {
  empty.validate();
  if (empty.view.width != background_.width() || empty.view.height != background_.height()) {
    throw std::invalid_argument(
        "episode background of " + std::to_string(empty.view.width) + "x" +
        std::to_string(empty.view.height) + " pixels does not match the background's " +
        std::to_string(background_.width()) + "x" + std::to_string(background_.height()));
  }
  episode_background_.assign(empty.rgb.begin(), empty.rgb.end());
}

Extraction ClassicalExtractor::extract(const Frame& frame) {
  frame.validate();
  if (frame.view.width != background_.width() || frame.view.height != background_.height()) {
    throw std::invalid_argument(
        "frame of " + std::to_string(frame.view.width) + "x" + std::to_string(frame.view.height) +
        " pixels does not match the background's " + std::to_string(background_.width()) + "x" +
        std::to_string(background_.height()));
  }
  measureNoise(frame, background());
  int target_excess = 0;
  if (noisy_) {
    targetMask(frame, background(), config_, changed_threshold_, scratch_->first, &target_excess);
    target_colour_ = targetColour(frame, scratch_->first, target_excess);
    MixCache mix{frame, background(), target_colour_, scratch_->mix_a, scratch_->mix_k};
    relabelTarget(mix, scratch_->first, stages_.target, scratch_->background_share);
  } else {
    targetMask(frame, background(), config_, changed_threshold_, stages_.target, &target_excess);
  }
  stages_.width = frame.view.width;
  stages_.height = frame.view.height;
  stages_.outline = ConvexPolygon{};
  Extraction out;
  Blob blob;
  if (!findBlob(frame, blob, out)) return out;
  measureBlob(frame, blob);
  stages_.centroid = blob.centroid;
  out.pixels = static_cast<int>(blob.pixels);
  bool ambiguous = false;
  const Fit best = fitBlob(frame, blob, &ambiguous);
  stages_.outline = best.outline;
  out.position = best.pose.centre;
  out.pixel = frame.view.project(best.pose.centre).value_or(blob.centroid);
  out.lying = best.lying;
  out.yaw = best.yaw;
  out.visible_fraction = best.visible;
  out.uncertainty = best.uncertainty;
  judge(best, ambiguous, out);
  return out;
}

// Components of the target mask: the largest, and those close enough to be the same cylinder
// seen in pieces (the arm across it). false (out says why) when there is no target or a
// second one too far away.
bool ClassicalExtractor::findBlob(const Frame& frame, Blob& blob, Extraction& out) {
  Scratch& s = *scratch_;
  cv::Mat target(frame.view.height, frame.view.width, CV_8U, stages_.target.data());
  const int n = cv::connectedComponentsWithStats(target, s.labels, s.stats, s.centroids, 8, CV_32S);
  const auto area = [&](int l) { return s.stats.at<int>(l, cv::CC_STAT_AREA); };
  int largest = 0;
  for (int l = 1; l < n; ++l) {
    if (largest == 0 || area(l) > area(largest)) largest = l;
  }
  if (largest == 0 || area(largest) < config_.min_blob_pixels) {
    out.status = ExtractionStatus::kNoTarget;
    computeMasks(frame, background(), changed_threshold_, stages_);
    int occluded = 0;
    for (std::uint8_t o : stages_.occluder) occluded += o != 0;
    out.why = "no target-coloured pixels differ from the background" +
              (occluded > 0 ? "; the arm (" + std::to_string(occluded) +
                                  " changed pixels) may cover the target"
                            : std::string());
    return false;
  }
  const auto centre = [&](int l) {
    return Eigen::Vector2d(s.centroids.at<double>(l, 0), s.centroids.at<double>(l, 1));
  };
  const auto ground =
      frame.view.unproject(centre(largest) + Eigen::Vector2d(0.5, 0.5), geometry_.table_z);
  const Eigen::Vector3d eye = frame.view.world_from_camera.translation();
  const double depth = ground ? (*ground - eye).norm() : eye.z() - geometry_.table_z;
  blob.group_radius = frame.view.intrinsics.fy * (geometry_.length + 2 * geometry_.radius) / depth;
  blob.labels.assign(1, largest);
  for (int l = 1; l < n; ++l) {
    if (l == largest || area(l) < config_.min_blob_pixels) continue;
    const double apart = (centre(l) - centre(largest)).norm();
    if (apart > blob.group_radius) {
      out.status = ExtractionStatus::kSeveralBlobs;
      out.why = "two target-coloured blobs " + std::to_string(std::lround(apart)) +
                " pixels apart, too far to be one cylinder";
      return false;
    }
    blob.labels.push_back(l);
  }
  return true;
}

// Bounding box, moments and the cap's pixels (lit from above, an upright cylinder's cap is
// its brightest part and its side darker: where the cap's rim runs inside the blob, it is
// one more edge to fit).
void ClassicalExtractor::measureBlob(const Frame& frame, Blob& blob) {
  Scratch& s = *scratch_;
  const int w = frame.view.width;
  blob.x0 = w;
  blob.y0 = frame.view.height;
  for (int l : blob.labels) {
    const int left = s.stats.at<int>(l, cv::CC_STAT_LEFT),
              top = s.stats.at<int>(l, cv::CC_STAT_TOP);
    blob.x0 = std::min(blob.x0, left);
    blob.y0 = std::min(blob.y0, top);
    blob.x1 = std::max(blob.x1, left + s.stats.at<int>(l, cv::CC_STAT_WIDTH));
    blob.y1 = std::max(blob.y1, top + s.stats.at<int>(l, cv::CC_STAT_HEIGHT));
  }
  double m0 = 0, mu = 0, mv = 0, muu = 0, mvv = 0, muv = 0;
  int brightest = 0;
  for (int r = blob.y0; r < blob.y1; ++r) {
    const int* row = s.labels.ptr<int>(r);
    for (int c = blob.x0; c < blob.x1; ++c) {
      if (!blob.contains(row[c])) continue;
      const double u = c + 0.5, v = r + 0.5;
      m0 += 1;
      mu += u;
      mv += v;
      muu += u * u;
      mvv += v * v;
      muv += u * v;
      brightest = std::max(brightest, brightness(frame, w, r, c));
    }
  }
  blob.pixels = m0;
  blob.centroid = {mu / m0, mv / m0};
  const Eigen::Vector2d& g = blob.centroid;
  blob.angle = 0.5 * std::atan2(2 * (muv / m0 - g.x() * g.y()),
                                (muu / m0 - g.x() * g.x()) - (mvv / m0 - g.y() * g.y()));
  s.known_cap.clear();
  int cap_pixels = 0, dimmest_cap = brightest;
  for (int r = blob.y0; r < blob.y1; ++r) {
    const int* row = s.labels.ptr<int>(r);
    for (int c = blob.x0; c < blob.x1; ++c) {
      if (!blob.contains(row[c])) continue;
      const int b = brightness(frame, w, r, c);
      const bool cap = b >= config_.cap_brightness * brightest;
      s.known_cap.push_back({{c + 0.5, r + 0.5}, cap ? 1.0 : 0.0});
      cap_pixels += cap;
      if (cap) dimmest_cap = std::min(dimmest_cap, b);
    }
  }
  // A flat face under one light is evenly lit; a lying cylinder's curved top is not.
  // Noise spreads it by about the noise's median difference (over three channels).
  blob.flat_cap = cap_pixels >= 4 &&
                  brightest - dimmest_cap <= config_.flat_cap_levels + (3 * noise_level_) / 2;
}

// Known pixels within pad of the blob's box (beyond them lies only background the fit cannot
// reach): target pixels inside (the blob's, and specks too small to be one, seen between the
// arm's links), plain background outside. Pixels the arm changed are unknown: the arm may
// hide the target there.
void ClassicalExtractor::collectKnown(const Frame& frame, const Blob& blob, int pad) {
  Scratch& s = *scratch_;
  const int w = frame.view.width, h = frame.view.height;
  const std::vector<std::uint8_t>& bg = background();
  const int rx0 = std::max(0, blob.x0 - pad), ry0 = std::max(0, blob.y0 - pad);
  const int rx1 = std::min(w, blob.x1 + pad), ry1 = std::min(h, blob.y1 + pad);
  s.known.clear();
  s.known_soft.clear();
  for (int r = ry0; r < ry1; ++r) {
    const int* row = s.labels.ptr<int>(r);
    for (int c = rx0; c < rx1; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * w + c;
      const bool inside = blob.contains(row[c]) || stages_.target[i];
      if (!inside && differenceAt(&frame.rgb[3 * i], &bg[3 * i]) > changed_threshold_ &&
          !(noisy_ && explainedByMix(&frame.rgb[3 * i], &bg[3 * i]))) {
        continue;
      }
      const Eigen::Vector2d uv(c + 0.5, r + 0.5);
      if (noisy_) {
        // The least-squares fit takes each pixel's cylinder share as it is; the set of
        // positions only the pixels clearly on one side (near half, either may be true).
        const float b = s.background_share[i];
        s.known_soft.push_back(
            {uv, b >= 0.0f && b <= 1.0f ? 1.0 - b : (b > 1.0f ? 0.0 : (inside ? 1.0 : 0.0))});
        if (std::abs(b - 0.5f) < config_.ambiguous_share) continue;
      }
      s.known.push_back({uv, inside ? 1.0 : 0.0});
    }
  }
}

// The upright fit, and the lying one where the blob may be lying: larger than an upright
// outline (a lying cylinder covers about twice the area), not fitting it, or partly hidden
// without an upright cap to tell. *ambiguous: both fit what is visible, far apart.
ClassicalExtractor::Fit ClassicalExtractor::fitBlob(const Frame& frame, const Blob& blob,
                                                    bool* ambiguous) {
  collectKnown(frame, blob, kUprightPad);
  const Fit upright = fitUpright(frame.view, blob.centroid);
  *ambiguous = false;
  const bool try_lying = blob.pixels > 1.3 * upright.outline.area() ||
                         upright.inconsistency > 0.5 * config_.max_inconsistency ||
                         (upright.visible < 0.9 && !blob.flat_cap && !noisy_);
  if (!try_lying) return upright;
  // A lying cylinder partly under the arm may reach half its length beyond the blob.
  collectKnown(frame, blob, static_cast<int>(std::ceil(0.5 * blob.group_radius)) + kUprightPad);
  const Fit lying = fitLying(frame.view, blob.centroid, blob.angle);
  *ambiguous = !blob.flat_cap && upright.inconsistency <= config_.max_inconsistency &&
               lying.inconsistency <= config_.max_inconsistency &&
               (upright.pose.centre - lying.pose.centre).head<2>().norm() > config_.max_uncertainty;
  const bool larger = blob.pixels > 1.3 * upright.outline.area();
  if (lying.inconsistency < upright.inconsistency) {
    // Noise contradicts some pixels of any outline: a blob no larger than an upright
    // cylinder's that fits a lying one better may still be upright.
    *ambiguous = *ambiguous || (noisy_ && !larger &&
                                (upright.pose.centre - lying.pose.centre).head<2>().norm() >
                                    config_.max_uncertainty);
    return lying;
  }
  return upright;
}

// Found, or declined with the reason a person can act on.
void ClassicalExtractor::judge(const Fit& best, bool ambiguous, Extraction& out) const {
  if (best.visible < config_.min_visible_fraction) {
    out.status = ExtractionStatus::kMostlyHidden;
    out.why = "only " + std::to_string(std::lround(100 * best.visible)) +
              " % of the cylinder's outline is visible";
  } else if (ambiguous) {
    out.status = ExtractionStatus::kUncertain;
    out.why = "an upright and a lying cylinder both fit what the arm leaves visible";
  } else if (!std::isfinite(best.uncertainty) &&
             !(noisy_ && !best.lying && best.visible >= config_.noisy_min_visible_unbounded)) {
    out.status = ExtractionStatus::kUncertain;
    out.why = "no position of the fitted cylinder agrees with every visible pixel";
  } else if (std::isfinite(best.uncertainty) &&
             best.uncertainty >
                 (noisy_ ? config_.noisy_max_uncertainty : config_.max_uncertainty)) {
    out.status = ExtractionStatus::kUncertain;
    out.why = "the visible part leaves the position open by " +
              std::to_string(std::lround(1e3 * best.uncertainty)) + " mm";
  } else if (best.inconsistency >
             (noisy_ ? config_.noisy_max_inconsistency : config_.max_inconsistency)) {
    out.status = ExtractionStatus::kNotACylinder;
    out.why = "the blob does not fit an upright or lying cylinder (" +
              std::to_string(std::lround(100 * best.inconsistency)) +
              " % of its outline's pixels disagree)";
  } else {
    out.status = ExtractionStatus::kFound;
  }
}

ClassicalExtractor::Fit ClassicalExtractor::fitUpright(const CameraView& view,
                                                       const Eigen::Vector2d& centroid) {
  // Under noise the cap's rim is one more edge only where it is sharp: where the pixels
  // contradict it, or leave the position open, the outline alone decides.
  Fit fit = fitUpright(view, centroid, !noisy_ || sharpCap());
  if (noisy_ && sharpCap() && !(fit.uncertainty <= config_.max_uncertainty)) {
    Fit outline_only = fitUpright(view, centroid, false);
    if (!(outline_only.uncertainty >= fit.uncertainty)) fit = outline_only;
  }
  return fit;
}

ClassicalExtractor::Fit ClassicalExtractor::fitUpright(const CameraView& view,
                                                       const Eigen::Vector2d& centroid,
                                                       bool use_cap) {
  Scratch& s = *scratch_;
  Fit fit;
  const auto start = view.unproject(centroid, geometry_.uprightCentreZ());
  if (!start) return fit;
  Eigen::Vector2d xy = start->head<2>();
  // The outline's shape changes slowly with its place: fit a shift of the outline in the
  // image, move the cylinder by it, project again.
  for (int outer = 0; outer < 4; ++outer) {
    fit.pose = uprightAt(geometry_, xy.x(), xy.y());
    if (!s.projector.project(view, geometry_, fit.pose, &fit.outline)) return fit;
    Eigen::Vector2d shift = outer == 0 ? fitShift(fit.outline, s.known) : Eigen::Vector2d::Zero();
    if (use_cap && s.projector.projectEnd(view, geometry_, fit.pose, 0.5, &s.cap)) {
      // Under noise the set, linearised, still bounds the position; found exactly it costs
      // the most where the noise makes it large.
      shift = s.feasible.centre({{&fit.outline, &s.known}, {&s.cap, &s.known_cap}}, shift, !noisy_);
    } else if (noisy_) {
      // The blurred edge's least squares places it (the set's centre, from pixels that
      // noise may have put on the wrong side, errs more); the set says how far off it may be.
      shift = fitShiftBlurred(fit.outline, s.known_soft, config_.noisy_edge_sigma);
      s.feasible.centre({{&fit.outline, &s.known}}, shift, false);
    }
    const Eigen::Matrix2d jac = imageJacobian(view, fit.pose.centre);
    xy += jac.partialPivLu().solve(shift);
    fit.uncertainty = s.feasible.reach(jac);
    if (shift.norm() < 0.01) break;  // a tenth of a millimetre
  }
  fit.pose = uprightAt(geometry_, xy.x(), xy.y());
  if (!s.projector.project(view, geometry_, fit.pose, &fit.outline)) return fit;
  score(fit, use_cap && s.projector.projectEnd(view, geometry_, fit.pose, 0.5, &s.cap) ? &s.cap
                                                                                       : nullptr);
  return fit;
}

ClassicalExtractor::Fit ClassicalExtractor::fitLying(const CameraView& view,
                                                     const Eigen::Vector2d& centroid,
                                                     double image_angle) {
  Scratch& s = *scratch_;
  Fit fit;
  fit.lying = true;
  const double z = geometry_.lyingCentreZ();
  const auto c = view.unproject(centroid, z);
  const auto d =
      view.unproject(centroid + Eigen::Vector2d(std::cos(image_angle), std::sin(image_angle)), z);
  if (!c || !d) return fit;
  Eigen::Vector3d p(c->x(), c->y(), std::atan2(d->y() - c->y(), d->x() - c->x()));
  const auto project = [&](const Eigen::Vector3d& q, ConvexPolygon* poly) {
    return s.projector.project(view, geometry_, lyingAt(geometry_, q.x(), q.y(), q.z()), poly);
  };
  // Gauss-Newton on (x, y, yaw) with a forward-difference Jacobian.
  const Eigen::Vector3d h(2e-4, 2e-4, 2e-3);
  Eigen::MatrixXd jac;
  for (int it = 0; it < 12; ++it) {
    if (!project(p, &s.poly)) return fit;
    residuals(s.poly, s.residual);
    const auto m = static_cast<Eigen::Index>(s.residual.size());
    jac.resize(m, 3);
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d q = p;
      q[k] += h[k];
      if (!project(q, &s.poly)) return fit;
      residuals(s.poly, s.residual_step);
      for (Eigen::Index i = 0; i < m; ++i) jac(i, k) = (s.residual_step[i] - s.residual[i]) / h[k];
    }
    const Eigen::Map<const Eigen::VectorXd> r(s.residual.data(), m);
    Eigen::Matrix3d a = jac.transpose() * jac;
    a.diagonal() += 1e-3 * a.diagonal().cwiseMax(1e-9);
    Eigen::Vector3d step = -a.ldlt().solve(jac.transpose() * r);
    if (!step.allFinite()) break;
    const double len = step.head<2>().norm();
    if (len > 0.01) step *= 0.01 / len;  // at most a centimetre per step
    p += step;
    if (len < 1e-5 && std::abs(step.z()) < 1e-4) break;
  }
  if (!project(p, &fit.outline)) return fit;
  const Eigen::Vector3d centre(p.x(), p.y(), z);
  // Linearised only: the set is one of (x, y, yaw), and the exact set of shifts at the fitted
  // yaw comes no nearer the truth (on 3000 cylinders on their side it answered 3 more, one of
  // them 3.0 mm off).
  const Eigen::Vector2d shift =
      s.feasible.centre({{&fit.outline, &s.known}}, Eigen::Vector2d::Zero(), false);
  const Eigen::Matrix2d centre_jac = imageJacobian(view, centre);
  p.head<2>() += centre_jac.partialPivLu().solve(shift);
  fit.uncertainty = s.feasible.reach(centre_jac);
  fit.yaw = std::remainder(p.z(), std::numbers::pi);  // a cylinder's axis has no direction
  fit.pose = lyingAt(geometry_, p.x(), p.y(), fit.yaw);
  if (!s.projector.project(view, geometry_, fit.pose, &fit.outline)) return fit;
  score(fit, nullptr);
  return fit;
}

void ClassicalExtractor::residuals(const ConvexPolygon& outline, std::vector<double>& r) const {
  const auto& known = scratch_->known;
  r.resize(known.size());
  for (std::size_t i = 0; i < known.size(); ++i) {
    const double cov =
        outline.nearBox(known[i].uv, 1.0) ? coverage(outline.signedDistance(known[i].uv)) : 0.0;
    r[i] = cov - known[i].inside;
  }
}

void ClassicalExtractor::score(Fit& fit, const ConvexPolygon* cap) const {
  int contradicted = 0;
  double seen = 0;
  double perimeter = fit.outline.perimeter();
  if (cap) {
    // An upright cylinder's bright pixels are its cap: they must fill the cap's outline.
    for (const KnownPixel& k : scratch_->known_cap) {
      contradicted += (cap->signedDistance(k.uv) < 0) != (k.inside > 0.5);
    }
    perimeter += cap->perimeter();
  }
  for (const KnownPixel& k : scratch_->known) {
    const bool labelled_inside = k.inside > 0.5;
    if (!fit.outline.nearBox(k.uv, 1.0)) {
      contradicted += labelled_inside;
      continue;
    }
    const double sd = fit.outline.signedDistance(k.uv);
    contradicted += (sd < 0) != labelled_inside;
    seen += coverage(sd);
  }
  fit.inconsistency = contradicted / std::max(1.0, perimeter);
  fit.visible = std::min(1.0, seen / std::max(1e-9, fit.outline.area()));
}

Extraction ClassicalExtractor::extractWithStages(const Frame& frame, ClassicalStages* stages) {
  Extraction e = extract(frame);
  *stages = stages_;
  computeMasks(frame, background(), changed_threshold_, *stages);
  return e;
}

}  // namespace reach::vision
