#pragma once
// The CNN extractor: the locator (cnn_locator.h) run on one frame, its pixel turned into a
// table position by a ray-plane intersection at the height of the placement its height
// readout points to (upright or lying: the table has no other), through the camera the frame
// reports. Snapping matters beyond the estimate itself: agents trained on ground truth have
// only ever seen the target at those heights (a 2 mm error in height sent the default SAC
// agent tens of centimetres off). With a refiner, a second locator looks again at full
// resolution at a crop around the first one's estimate and has the last word: its capacity
// goes where the cylinder is, which is what a partly hidden cylinder, or one beside the arm,
// needs. It declines frames where it sees little of the cylinder or where its attention is
// spread (no single place it is sure of).
#include <memory>
#include <optional>
#include <string>

#include "reach/vision/cnn_locator.h"
#include "reach/vision/extraction.h"

namespace reach::vision {

struct CnnExtractorConfig {
  double min_visible_fraction = 0.35;  // as the classical pipeline
  double max_spread = 4.0;             // pixels: the attention's RMS radius
};

// The trained networks: the locator on whole frames and optionally the refiner on crops.
struct CnnModel {
  CnnModel(CnnLocator l, std::optional<CnnLocator> r = std::nullopt)  // NOLINT: a locator alone
      : locator(std::move(l)), refiner(std::move(r)) {}
  CnnLocator locator;
  std::optional<CnnLocator> refiner;
};

// Model files: a tagged archive with the networks' sizes and weights and a checksum of the
// whole, written atomically. load throws std::runtime_error naming the file and what is
// wrong (not a model, another version, damaged, truncated).
void saveCnnModel(const std::string& path, const CnnModel& model);
CnnModel loadCnnModel(const std::string& path);

class CnnExtractor final : public TargetExtractor {
 public:
  CnnExtractor(CnnModel model, CylinderGeometry geometry, CnnExtractorConfig config = {});
  Extraction extract(const Frame& frame) override;
  std::string name() const override { return "cnn"; }

 private:
  // The refiner's estimate in place of the locator's: its input's origin in the frame.
  Eigen::Vector2i refine(const Frame& frame, const Eigen::Vector2d& pixel);

  CnnModel model_;
  CylinderGeometry geometry_;
  std::vector<std::uint8_t> crop_;
  CnnExtractorConfig config_;
};

}  // namespace reach::vision
