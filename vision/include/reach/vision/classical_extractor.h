#pragma once
// The paper's manual pipeline, made exact: background difference, threshold, the target's
// colour, connected components, the blob's sub-pixel centroid, then the cylinder's projected
// outline (cylinder_silhouette.h) fitted to the blob where it is visible, which models what
// the centroid cannot (an off-centre cylinder shows its side; a lying one is long; the arm
// or the image edge may hide part of it). The position comes from a ray-plane intersection
// at the height the fitted cylinder's centre has, through the camera the frame reports.
#include <array>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

#include "reach/vision/background_model.h"
#include "reach/vision/cylinder_silhouette.h"
#include "reach/vision/extraction.h"
#include "reach/vision/scene_colours.h"

namespace reach::vision {

struct ClassicalConfig {
  int changed_threshold = 30;  // sum over R, G, B of |frame - background| above: changed
  int min_blue_excess = kDefaultMinBlueExcess;  // B - max(R, G) above: the target's colour
  int min_blob_pixels = 3;                      // smaller components are ignored
  double cap_brightness = 0.8;  // of the blob's brightest pixel: on the upright cylinder's cap
  int flat_cap_levels = 8;      // the cap's brightness range (of 255) for a flat, upright cap
  double min_visible_fraction = 0.35;
  double max_uncertainty = 0.004;  // m: positions the pixels cannot tell apart may reach this far
  // Known pixels that the fitted outline contradicts, per pixel of its perimeter.
  double max_inconsistency = 0.2;
  int rim_points = 24;
  // Under sensor noise: pixels whose background share is within this of one half are unknown.
  float ambiguous_share = 0.2f;
  // Frames whose median difference from the background (over R, G, B) is above this have no
  // sharp rim round the cap: only the outline is fitted.
  int max_cap_noise = 8;
  // Under noise: the edge's blur (pixels) the least-squares fit assumes; how far the positions
  // the clear pixels allow may reach; and how much of an upright outline must be clearly seen
  // where noise leaves no position that every clear pixel agrees with.
  double noisy_edge_sigma = 1.1;
  double noisy_max_uncertainty = 0.010;
  double noisy_min_visible_unbounded = 0.7;
  double noisy_max_inconsistency = 0.35;
};

// The intermediate images, for pictures and tests (one byte per pixel, 0 or 255).
struct ClassicalStages {
  int width = 0, height = 0;
  std::vector<std::uint8_t> difference;  // sum |frame - background| / 3
  std::vector<std::uint8_t> changed, target, occluder;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // of the blob, sub-pixel
  ConvexPolygon outline;                               // fitted; empty when none
};

class ClassicalExtractor final : public TargetExtractor {
 public:
  ClassicalExtractor(BackgroundModel background, CylinderGeometry geometry,
                     ClassicalConfig config = {});
  ~ClassicalExtractor() override;
  Extraction extract(const Frame& frame) override;
  // Until the next call, frames are compared with this one instead of the mean background.
  void setEpisodeBackground(const Frame& empty) override;
  std::string name() const override { return "classical"; }
  // The last extract()'s target mask, centroid and outline (the hot path computes no more).
  const ClassicalStages& stages() const { return stages_; }
  // Extracts and fills every stage (difference, changed, occluder too), for pictures.
  Extraction extractWithStages(const Frame& frame, ClassicalStages* stages);

 private:
  struct Fit;
  struct Scratch;
  struct Blob;
  void measureNoise(const Frame& frame, const std::vector<std::uint8_t>& background);
  bool findBlob(const Frame& frame, Blob& blob, Extraction& out);
  void measureBlob(const Frame& frame, Blob& blob);
  void collectKnown(const Frame& frame, const Blob& blob, int pad);
  Fit fitBlob(const Frame& frame, const Blob& blob, bool* ambiguous);
  void judge(const Fit& best, bool ambiguous, Extraction& out) const;
  Fit fitUpright(const CameraView& view, const Eigen::Vector2d& centroid);
  Fit fitUpright(const CameraView& view, const Eigen::Vector2d& centroid, bool use_cap);
  Fit fitLying(const CameraView& view, const Eigen::Vector2d& centroid, double image_angle);
  // Residuals of the outline's area coverage against the known pixels' labels.
  void residuals(const ConvexPolygon& outline, std::vector<double>& r) const;
  // How many known pixels the outline (and an upright cylinder's cap, when given)
  // contradicts, and how much of the outline is seen.
  void score(Fit& fit, const ConvexPolygon* cap) const;
  const std::vector<std::uint8_t>& background() const {
    return episode_background_.empty() ? background_.mean() : episode_background_;
  }
  BackgroundModel background_;
  std::vector<std::uint8_t> episode_background_;
  // This frame's: whether it has sensor noise, the median difference, the change threshold.
  bool noisy_ = false;
  int noise_level_ = 0;
  int changed_threshold_ = 30;
  std::array<double, 3> target_colour_{};  // under noise: the cylinder's, as this frame shows it
  bool sharpCap() const { return noise_level_ <= config_.max_cap_noise; }
  bool explainedByMix(const std::uint8_t* pixel, const std::uint8_t* background) const;
  CylinderGeometry geometry_;
  ClassicalConfig config_;
  ClassicalStages stages_;
  std::unique_ptr<Scratch> scratch_;
};

}  // namespace reach::vision
