#pragma once
// Training frames with the arm drawn over part of the cylinder. At random arm poses the arm
// hides more than half of the cylinder in about 5 % of the frames, too few for the CNN to learn
// where a partly hidden cylinder's centre lies, or to see that it cannot tell. This pastes the
// arm of another training frame (its grey pixels, shifted) over a fully visible cylinder; the
// cylinder's outline from its label tells exactly how much of it stays visible. Drawn behind
// the cylinder instead, the arm teaches the other case the random poses rarely show: a cylinder
// seen against the arm rather than the table.
#include <cstdint>
#include <vector>

#include "reach/common/rng.h"
#include "reach/vision/cylinder_silhouette.h"
#include "reach/vision/frame.h"

namespace reach::vision {

class OcclusionAugmenter {
 public:
  OcclusionAugmenter(const CameraView& view, const CylinderGeometry& geometry);

  // Keeps the arm of a frame taken at a random pose (its grey pixels) as an occluder; frames
  // must stay alive and unmoved while this is used. Ignores arms of fewer than 50 pixels.
  void addArm(const std::uint8_t* rgb);
  std::size_t arms() const { return arms_.size(); }

  // Writes to out the frame with an arm over 10-90 % of the cylinder at pose and returns the
  // share of the cylinder left visible, or returns -1 (out untouched) when no shift of a drawn
  // arm covers such a share. Behind: the arm lies under at least 10 % of the cylinder's outline
  // and is drawn only around it (returns 1).
  double apply(const std::uint8_t* rgb, const CylinderPose& pose, Rng& rng, std::uint8_t* out,
               bool behind = false);

 private:
  struct Arm {
    const std::uint8_t* rgb;
    std::vector<std::uint8_t> mask;    // width x height, 1 on the arm
    std::vector<std::int32_t> pixels;  // the arm's pixel indices
  };
  CameraView view_;
  CylinderGeometry geometry_;
  std::vector<Arm> arms_;
  SilhouetteProjector projector_;
  ConvexPolygon outline_;
  std::vector<std::int32_t> inside_;      // the cylinder's pixel indices
  std::vector<std::uint8_t> in_outline_;  // width x height, 1 inside the outline
};

}  // namespace reach::vision
