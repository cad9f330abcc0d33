#include "reach/vision/cnn_extractor.h"

#include <cmath>
#include <optional>
#include <stdexcept>

#include "reach/nn/archive_file.h"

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
  }
  return out;
}

}  // namespace reach::vision
