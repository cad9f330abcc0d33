#pragma once
// The CNN extractor: the locator (cnn_locator.h) run on one frame, its pixel turned into a
// table position by a ray-plane intersection at the height of the placement its height
// readout points to (upright or lying: the table has no other), through the camera the frame
// reports. Snapping matters beyond the estimate itself: agents trained on ground truth have
// only ever seen the target at those heights (a 2 mm error in height sent the default SAC
// agent tens of centimetres off). It declines frames where it sees little of the cylinder or where
// its attention is spread (no single place it is sure of).
#include <memory>
#include <string>

#include "reach/vision/cnn_locator.h"
#include "reach/vision/extraction.h"

namespace reach::vision {

struct CnnExtractorConfig {
  double min_visible_fraction = 0.35;  // as the classical pipeline
  double max_spread = 4.0;             // pixels: the attention's RMS radius
};

// Model files: a tagged archive with the locator's sizes and weights and a checksum of the
// whole, written atomically. load throws std::runtime_error naming the file and what is
// wrong (not a model, another version, damaged, truncated).
void saveCnnModel(const std::string& path, const CnnLocator& model);
CnnLocator loadCnnModel(const std::string& path, int max_batch = 1);

class CnnExtractor final : public TargetExtractor {
 public:
  CnnExtractor(CnnLocator model, CylinderGeometry geometry, CnnExtractorConfig config = {});
  Extraction extract(const Frame& frame) override;
  std::string name() const override { return "cnn"; }

 private:
  CnnLocator model_;
  CylinderGeometry geometry_;
  CnnExtractorConfig config_;
};

}  // namespace reach::vision
