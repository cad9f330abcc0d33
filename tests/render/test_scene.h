#pragma once
// The reaching scene as the renderer sees it, plus pixel measurements on rendered frames.
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <vector>

#include "reach/common/rng.h"
#include "reach/render/image.h"
#include "reach/render/renderer.h"
#include "reach/sim/geometry.h"

namespace reach::render::testing {

inline constexpr double kTableTopZ = 1.0625;
inline constexpr double kTargetRadius = 0.0275;
inline constexpr double kTargetLength = 0.115;
inline constexpr double kTargetCentreZ = 1.12;

sim::PosedShape table();                     // brown, top at kTableTopZ, x, y in [-0.65, 0.65]
sim::PosedShape target(double x, double y);  // blue cylinder standing on the table
sim::PosedShape box(const Eigen::Vector3d& centre, const Eigen::Vector3d& size,
                    const Eigen::Vector4f& rgba);
// The table, a target and eight arm-like parts of every shape type in random poses.
std::vector<sim::PosedShape> randomScene(Rng& rng);
// Looking down on the table from the front right, as a camera beside the arm would.
CameraParams obliqueCamera(int width, int height);
// Table, target and a bent arm of the HoLLiE model's primitive count (bench/render's scene).
std::vector<sim::PosedShape> armScene();

using PixelTest = std::function<bool(const std::uint8_t* rgb)>;
bool isBlue(const std::uint8_t* rgb);
bool isRed(const std::uint8_t* rgb);

struct Blob {
  Eigen::Vector2d centre;                  // mean of pixel centres (col + 0.5, row + 0.5)
  Eigen::Vector2d min_corner, max_corner;  // pixel-edge bounds: [col, col + 1)
  int pixels = 0;
};
std::optional<Blob> findBlob(const Image& image, const PixelTest& test);

// One OpenGL renderer per test process: context creation costs more than many frames.
Renderer& sharedRenderer();

}  // namespace reach::render::testing
