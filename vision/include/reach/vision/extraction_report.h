#pragma once
// How well an extractor finds the target on a labelled data set: the error in x and y (mean
// of the absolute error, 95th percentile, maximum) over the frames it answered, and how many
// frames it declined and why, plus its time per frame.
#include <array>
#include <string>
#include <vector>

#include "reach/vision/dataset.h"
#include "reach/vision/extraction.h"

namespace reach::vision {

struct ErrorStats {
  double mean = 0, p95 = 0, max = 0;  // metres, of |error|
};
ErrorStats errorStats(std::vector<double> abs_errors);

struct FrameResult {
  std::size_t index = 0;
  Extraction extraction;
  Eigen::Vector2d error = Eigen::Vector2d::Zero();  // estimate - label, x and y (found only)
};

struct ExtractionReport {
  std::string extractor;
  std::string data;
  int frames = 0;
  int found = 0;
  std::array<int, kExtractionStatuses> by_status{};  // indexed by ExtractionStatus
  ErrorStats x, y, xy;                               // xy: the Euclidean error
  Eigen::Vector2d bias = Eigen::Vector2d::Zero();    // mean signed error in x and y
  double microseconds_per_frame = 0;
  std::vector<FrameResult> results;  // every frame, in order
  double declinedShare() const { return frames ? 1.0 - double(found) / frames : 0.0; }
  std::string json() const;  // summary (no per-frame results)
  std::string markdownRow() const;
  // One row per frame: its label beside what the extractor said.
  std::string csv(const Dataset& data) const;
};

// Runs the extractor over frames [0, limit) of the data set (limit 0: all).
ExtractionReport evaluateExtractor(TargetExtractor& extractor, const Dataset& data,
                                   std::size_t limit = 0);

}  // namespace reach::vision
