#pragma once
// The two pictures of a run, drawn with OpenCV and written atomically as PNG: the evaluation
// targets on the table coloured by the distance the arm reached (the paper's figure), and the
// learning curves from the metrics CSV.
#include <optional>
#include <string>
#include <vector>

#include "reach/agent/evaluation.h"
#include "reach/agent/training_metrics.h"

namespace reach::agent {

inline constexpr int kTargetsPictureWidth = 900, kTargetsPictureHeight = 760;
inline constexpr int kCurvesPictureWidth = 900, kCurvesPictureHeight = 900;

// The axes span the targets (and the base circle when given).
void writeTargetsPicture(const std::string& path, const std::vector<EpisodeOutcome>& outcomes,
                         const std::string& title,
                         const std::optional<ExclusionCircle>& base = std::nullopt);
void writeLearningCurves(const std::string& path, const std::vector<MetricsRow>& rows,
                         const std::string& title);

}  // namespace reach::agent
