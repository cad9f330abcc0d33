#pragma once
// Pictures a person looks at: a frame enlarged with what an extractor found drawn on it (the
// fitted outline, the blob's centroid, the estimate and the true centre), and the classical
// pipeline's stages side by side. Written as PNG (reach/common/png.h).
#include <optional>
#include <string>
#include <vector>

#include "reach/common/png.h"
#include "reach/vision/classical_extractor.h"
#include "reach/vision/extraction.h"
#include "reach/vision/feature_point_autoencoder.h"

namespace reach::vision {

struct Marks {
  const Extraction* extraction = nullptr;
  const ConvexPolygon* outline = nullptr;   // drawn green
  std::optional<Eigen::Vector2d> centroid;  // red cross
  std::optional<Eigen::Vector3d> truth;     // white circle, world
  std::string caption;
};

// The frame scaled by `scale` (nearest neighbour) with the marks drawn on it.
png::RgbImage annotatedFrame(const Frame& frame, const Marks& marks, int scale = 4);

// frame | difference | changed | target | occluder | fit, each scaled, in one row.
png::RgbImage stagesPicture(const Frame& frame, const ClassicalStages& stages,
                            const Extraction& extraction, std::optional<Eigen::Vector3d> truth,
                            int scale = 3);

// The autoencoder's input with its feature points drawn (a colour each) | its reconstruction.
png::RgbImage reconstructionPicture(const Frame& frame, FeaturePointAutoencoder& model,
                                    int scale = 3);

// Pictures side by side in rows of `columns`, on a dark ground.
png::RgbImage tile(const std::vector<png::RgbImage>& pictures, int columns);

}  // namespace reach::vision
