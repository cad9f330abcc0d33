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
// spread (no single place it is sure of), and answers only where the cylinder it places agrees
// with the frame's colours: no blue outside its outline, no bare table inside it (the arm may
// hide the cylinder, the table cannot), and an upright cylinder's cap evenly lit (flat,
// facing the light, where a lying cylinder's side shades off). A sliver of a toppled cylinder
// taken for an upright one beside it fails that.
#include <memory>
#include <optional>
#include <string>

#include "reach/vision/cnn_locator.h"
#include "reach/vision/cylinder_silhouette.h"
#include "reach/vision/extraction.h"

namespace reach::vision {

struct CnnExtractorConfig {
  double min_visible_fraction = 0.35;  // as the classical pipeline
  double max_spread = 4.25;            // pixels: the attention's RMS radius
  // Pixels that contradict the answer, farther than contradiction_margin (pixels) from its
  // outline: blue outside it, bare table inside it. More than max_contradicted_share (of the
  // frame's blue pixels, of the outline's inner pixels) and at least min_contradicted decline.
  double contradiction_margin = 1.0;
  double max_contradicted_share = 0.1;
  int min_contradicted = 3;
  // Inside an upright answer's cap (by the margin), blue pixels darker than its brightest by
  // more than this are not the cap: more than max_uneven_cap_share of them decline.
  int cap_tolerance = 12;
  double max_uneven_cap_share = 0.2;
};

// How the frame's colours agree with the cylinder an answer places.
struct ColourCheck {
  int blue = 0;        // target-coloured pixels in the frame
  int stray_blue = 0;  // ... of them outside the outline
  int inner = 0;       // pixels inside the outline (the margin in from it)
  int bare_table = 0;  // ... of them bare table
  int cap_blue = 0;    // blue pixels inside an upright answer's cap (the margin in)
  int uneven_cap = 0;  // ... of them darker than its brightest by more than the tolerance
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
  // Under appearance randomisation the colour check cannot know the table by its colour (it
  // varies, and clutter may share it): with the episode's empty frame, blue means changed and
  // blue, bare table means unchanged, and the cap's evenness (noise, specular light) is not
  // asked.
  void setEpisodeBackground(const Frame& empty) override;
  std::string name() const override { return "cnn"; }

 private:
  // The refiner's estimate in place of the locator's: its input's origin in the frame.
  Eigen::Vector2i refine(const Frame& frame, const Eigen::Vector2d& pixel);
  ColourCheck checkColours(const Frame& frame, const Extraction& answer);

  CnnModel model_;
  CylinderGeometry geometry_;
  std::vector<std::uint8_t> crop_;
  SilhouetteProjector projector_;
  ConvexPolygon outline_, cap_;
  std::vector<std::uint8_t> cap_levels_;
  std::vector<std::uint8_t> episode_background_;
  CnnExtractorConfig config_;
};

}  // namespace reach::vision
