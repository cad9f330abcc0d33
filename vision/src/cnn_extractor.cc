#include "reach/vision/cnn_extractor.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "reach/nn/archive_file.h"
#include "reach/vision/scene_colours.h"

namespace reach::vision {
namespace {

constexpr nn::ArchiveFormat kFormat{"CNN model", "reach-cnn-extractor", 2};

}  // namespace

void saveCnnModel(const std::string& path, const CnnModel& model) {
  nn::saveArchiveFile(path, kFormat, [&](nn::BinaryWriter& w) {
    w.pod(static_cast<std::int32_t>(model.refiner ? 2 : 1));
    writeCnnConfig(w, model.locator.config());
    model.locator.save(w);
    if (model.refiner) {
      writeCnnConfig(w, model.refiner->config());
      model.refiner->save(w);
    }
  });
}

CnnModel loadCnnModel(const std::string& path) {
  std::optional<CnnModel> model;
  nn::loadArchiveFile(path, kFormat, [&](nn::BinaryReader& r) {
    const auto networks = r.pod<std::int32_t>();
    if (networks != 1 && networks != 2) throw std::runtime_error("network count not 1 or 2");
    CnnLocator locator(readCnnConfig(r), 1);
    locator.load(r);
    std::optional<CnnLocator> refiner;
    if (networks == 2) {
      refiner.emplace(readCnnConfig(r), 1);
      refiner->load(r);
      const CnnConfig& c = refiner->config();
      if (c.width > locator.config().width || c.height > locator.config().height) {
        throw std::runtime_error("the refiner's crop is larger than the frame");
      }
    }
    if (!r.atEnd()) throw std::runtime_error("trailing bytes after the networks");
    model.emplace(std::move(locator), std::move(refiner));
  });
  return std::move(*model);
}

CnnExtractor::CnnExtractor(CnnModel model, CylinderGeometry geometry, CnnExtractorConfig config)
    : model_(std::move(model)), geometry_(geometry), config_(config) {
  if (model_.refiner) {
    const CnnConfig& c = model_.refiner->config();
    crop_.resize(static_cast<std::size_t>(c.width) * c.height * 3);
  }
}

Eigen::Vector2i CnnExtractor::refine(const Frame& frame, const Eigen::Vector2d& pixel) {
  const CnnConfig& c = model_.refiner->config();
  const int w = frame.view.width, h = frame.view.height;
  const Eigen::Vector2i origin(
      std::clamp(static_cast<int>(std::floor(pixel.x())) - c.width / 2, 0, w - c.width),
      std::clamp(static_cast<int>(std::floor(pixel.y())) - c.height / 2, 0, h - c.height));
  for (int r = 0; r < c.height; ++r) {
    std::copy_n(frame.rgb.data() + 3 * ((origin.y() + r) * w + origin.x()), 3 * c.width,
                crop_.data() + 3 * r * c.width);
  }
  model_.refiner->setInput(0, crop_.data());
  model_.refiner->forward(1);
  return origin;
}

void CnnExtractor::setEpisodeBackground(const Frame& empty) {
  empty.validate();
  episode_background_.assign(empty.rgb.begin(), empty.rgb.end());
}

namespace {

// Sum over R, G, B of |frame - empty|: above the first, a change (beyond sensor noise and
// JPEG); at most the second, the same surface.
constexpr int kChanged = 60, kUnchanged = 30;

int differenceAt(const std::uint8_t* p, const std::uint8_t* b) {
  return std::abs(p[0] - b[0]) + std::abs(p[1] - b[1]) + std::abs(p[2] - b[2]);
}

}  // namespace

ColourCheck CnnExtractor::checkColours(const Frame& frame, const Extraction& answer) {
  ColourCheck c;
  // A lying cylinder's yaw is not among the CNN's answers: at any yaw its outline lies within
  // the disc its farthest rim point sweeps and holds the disc of its radius.
  double outer = 0, inner = 0;
  if (answer.lying) {
    const auto pixelsAway = [&](double metres) {
      const auto p = frame.view.project(answer.position + Eigen::Vector3d(metres, 0, 0));
      return p ? (*p - answer.pixel).norm() : 0.0;
    };
    outer = pixelsAway(std::hypot(0.5 * geometry_.length, geometry_.radius));
    inner = pixelsAway(geometry_.radius);
  } else {
    const CylinderPose pose = uprightAt(geometry_, answer.position.x(), answer.position.y());
    if (!projector_.project(frame.view, geometry_, pose, &outline_) ||
        !projector_.projectEnd(frame.view, geometry_, pose, 0.5, &cap_)) {
      return c;
    }
  }
  const double margin = config_.contradiction_margin;
  const auto distance = [&](const Eigen::Vector2d& q) {  // signed: negative inside
    return answer.lying ? (q - answer.pixel).norm() - outer : outline_.signedDistance(q);
  };
  // Every blue pixel (few: the cylinder's), then the pixels of the outline's box.
  cap_levels_.clear();
  const int w = frame.view.width, h = frame.view.height;
  const bool episode = episode_background_.size() == frame.rgb.size();
  const std::uint8_t* p = frame.rgb.data();
  const std::uint8_t* b = episode_background_.data();
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u, p += 3, b += episode ? 3 : 0) {
      if (!targetColoured(p) || (episode && differenceAt(p, b) <= kChanged)) continue;
      const Eigen::Vector2d q(u + 0.5, v + 0.5);
      ++c.blue;
      c.stray_blue += distance(q) > margin;
      if (!answer.lying && !episode && cap_.signedDistance(q) < -margin)
        cap_levels_.push_back(p[2]);
    }
  }
  const Eigen::Vector2d lo =
      answer.lying ? (answer.pixel.array() - inner).matrix() : outline_.lower();
  const Eigen::Vector2d hi =
      answer.lying ? (answer.pixel.array() + inner).matrix() : outline_.upper();
  for (int v = std::max(0, static_cast<int>(lo.y())); v < std::min(h, static_cast<int>(hi.y()) + 1);
       ++v) {
    for (int u = std::max(0, static_cast<int>(lo.x()));
         u < std::min(w, static_cast<int>(hi.x()) + 1); ++u) {
      const Eigen::Vector2d q(u + 0.5, v + 0.5);
      const double inside = answer.lying ? inner - (q - answer.pixel).norm() : -distance(q);
      if (inside <= margin) continue;
      ++c.inner;
      const std::size_t i = 3 * (static_cast<std::size_t>(v) * w + u);
      c.bare_table += episode ? differenceAt(&frame.rgb[i], &episode_background_[i]) <= kUnchanged
                              : tableColoured(&frame.rgb[i]);
    }
  }
  c.cap_blue = static_cast<int>(cap_levels_.size());
  if (c.cap_blue > 0) {
    const int brightest = *std::max_element(cap_levels_.begin(), cap_levels_.end());
    for (const std::uint8_t b : cap_levels_) c.uneven_cap += b < brightest - config_.cap_tolerance;
  }
  return c;
}

Extraction CnnExtractor::extract(const Frame& frame) {
  frame.validate();
  const CnnConfig& c = model_.locator.config();
  if (frame.view.width != c.width || frame.view.height != c.height) {
    throw std::invalid_argument("frame of " + std::to_string(frame.view.width) + "x" +
                                std::to_string(frame.view.height) +
                                " pixels; the CNN was trained on " + std::to_string(c.width) + "x" +
                                std::to_string(c.height));
  }
  CnnLocator* net = &model_.locator;
  net->setInput(0, frame.rgb.data());
  net->forward(1);
  Extraction out;
  out.pixel = net->pixel(0);
  // With a refiner, it has the last word on everything, whether there is a cylinder too.
  if (model_.refiner) {
    net = &*model_.refiner;
    const Eigen::Vector2i origin = refine(frame, out.pixel);
    out.pixel = net->pixel(0) + origin.cast<double>();
  }
  out.visible_fraction = net->visible(0);
  const double upright = geometry_.uprightCentreZ(), lying = geometry_.lyingCentreZ();
  out.lying = std::abs(net->z(0) - lying) < std::abs(net->z(0) - upright);
  const double z = out.lying ? lying : upright;
  const auto p = frame.view.unproject(out.pixel, z);
  if (p) out.position = *p;
  out.pixels = 1;  // the CNN always points somewhere
  const double spread = net->spread(0);
  // Pixels of spread as metres on the table, for the report.
  out.uncertainty =
      spread * (frame.view.world_from_camera.translation().z() - z) / frame.view.intrinsics.fy;
  if (out.visible_fraction < 0.05) {
    out.status = ExtractionStatus::kNoTarget;
    out.why = "the CNN sees no cylinder";
  } else if (out.visible_fraction < config_.min_visible_fraction) {
    out.status = ExtractionStatus::kMostlyHidden;
    out.why = "the CNN sees " + std::to_string(std::lround(100 * out.visible_fraction)) +
              " % of the cylinder";
  } else if (spread > config_.max_spread || !p) {
    out.status = ExtractionStatus::kUncertain;
    out.why =
        "the CNN's attention is spread over " + std::to_string(std::lround(spread)) + " pixels";
  } else {
    out.status = ExtractionStatus::kFound;
    const ColourCheck c = checkColours(frame, out);
    const auto contradicts = [&](int n, int of) {
      return n >= config_.min_contradicted && n > config_.max_contradicted_share * of;
    };
    const char* pose = out.lying ? "lying" : "upright";
    if (contradicts(c.stray_blue, c.blue)) {
      out.status = ExtractionStatus::kNotACylinder;
      out.why = std::to_string(c.stray_blue) + " of the frame's " + std::to_string(c.blue) +
                " blue pixels lie outside the " + pose + " cylinder the CNN places";
    } else if (contradicts(c.bare_table, c.inner)) {
      out.status = ExtractionStatus::kNotACylinder;
      out.why = std::to_string(c.bare_table) + " of the " + std::to_string(c.inner) +
                " pixels inside the " + pose + " cylinder the CNN places show bare table";
    } else if (c.uneven_cap >= config_.min_contradicted &&
               c.uneven_cap > config_.max_uneven_cap_share * c.cap_blue) {
      out.status = ExtractionStatus::kNotACylinder;
      out.why = std::to_string(c.uneven_cap) + " of the " + std::to_string(c.cap_blue) +
                " blue pixels of the cap the CNN places are shaded: not an upright cylinder";
    }
  }
  return out;
}

}  // namespace reach::vision
