#pragma once
// What an extractor makes of one frame: where the target cylinder is on the table, or why
// the frame is declined. A declined frame is better than a confident wrong position.
#include <Eigen/Core>
#include <string>

#include "reach/vision/frame.h"

namespace reach::vision {

enum class ExtractionStatus {
  kFound,
  kNoTarget,      // nothing of the target's colour (or, for the CNN, no confident target)
  kSeveralBlobs,  // target-coloured blobs too far apart to be one cylinder
  kMostlyHidden,  // too little of the cylinder is visible (arm over it, image edge)
  kNotACylinder,  // the blob does not fit the outline of an upright or lying cylinder
  kUncertain,     // what is visible does not fix the position closely enough
};
inline constexpr int kExtractionStatuses = 6;
const char* statusName(ExtractionStatus s);

struct Extraction {
  ExtractionStatus status = ExtractionStatus::kNoTarget;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world centre of the cylinder
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();     // the image of that centre (u, v)
  bool lying = false;                                  // on its side (then yaw is its axis)
  double yaw = 0.0;
  double visible_fraction = 0.0;  // of the cylinder's outline, where the extractor knows it
  double uncertainty = 0.0;       // metres: how far positions that fit the pixels equally reach
  int pixels = 0;                 // target pixels it used
  std::string why;                // for a declined frame: what was seen
  bool found() const { return status == ExtractionStatus::kFound; }
};

// One frame at a time; an instance keeps scratch buffers, so use one per thread.
class TargetExtractor {
 public:
  virtual ~TargetExtractor() = default;
  // Throws std::invalid_argument for a frame it cannot read (empty, wrong size).
  virtual Extraction extract(const Frame& frame) = 0;
  // The current episode's scene without the target (a hide_target frame at its start): under
  // appearance randomisation each episode looks different, so an extractor that compares
  // with the bare scene must be told it. Extractors that need no background ignore it.
  virtual void setEpisodeBackground(const Frame& /*empty*/) {}
  virtual std::string name() const = 0;
};

}  // namespace reach::vision
