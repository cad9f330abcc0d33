#include "reach/vision/cnn_extractor.h"

#include <cmath>
#include <optional>
#include <stdexcept>

#include "model_file.h"

namespace reach::vision {
namespace {

constexpr ModelFormat kFormat{"CNN model", "reach-cnn-extractor", 1};

}  // namespace

void saveCnnModel(const std::string& path, const CnnLocator& model) {
  saveModelFile(path, kFormat, [&](nn::BinaryWriter& w) {
    const CnnConfig& c = model.config();
    for (int v : {c.width, c.height, c.channels1, c.channels2, c.channels3}) {
      w.pod(static_cast<std::int32_t>(v));
    }
    model.save(w);
  });
}

CnnLocator loadCnnModel(const std::string& path, int max_batch) {
  std::optional<CnnLocator> model;
  loadModelFile(path, kFormat, [&](nn::BinaryReader& r) {
    CnnConfig c;
    c.width = r.pod<std::int32_t>();
    c.height = r.pod<std::int32_t>();
    c.channels1 = r.pod<std::int32_t>();
    c.channels2 = r.pod<std::int32_t>();
    c.channels3 = r.pod<std::int32_t>();
    for (int v : {c.width, c.height}) {
      if (v < 8 || v > 4096) throw std::runtime_error("frame size out of range");
    }
    for (int v : {c.channels1, c.channels2, c.channels3}) {
      if (v < 1 || v > 1024) throw std::runtime_error("channel count out of range");
    }
    model.emplace(c, max_batch);
    model->load(r);
  });
  return std::move(*model);
}

CnnExtractor::CnnExtractor(CnnLocator model, CylinderGeometry geometry, CnnExtractorConfig config)
    : model_(std::move(model)), geometry_(geometry), config_(config) {}

Extraction CnnExtractor::extract(const Frame& frame) {
  frame.validate();
  const CnnConfig& c = model_.config();
  if (frame.view.width != c.width || frame.view.height != c.height) {
    throw std::invalid_argument("frame of " + std::to_string(frame.view.width) + "x" +
                                std::to_string(frame.view.height) +
                                " pixels; the CNN was trained on " + std::to_string(c.width) + "x" +
                                std::to_string(c.height));
  }
  model_.setInput(0, frame.rgb.data());
  model_.forward(1);
  Extraction out;
  out.pixel = model_.pixel(0);
  out.visible_fraction = model_.visible(0);
  const double upright = geometry_.uprightCentreZ(), lying = geometry_.lyingCentreZ();
  out.lying = std::abs(model_.z(0) - lying) < std::abs(model_.z(0) - upright);
  const double z = out.lying ? lying : upright;
  const auto p = frame.view.unproject(out.pixel, z);
  if (p) out.position = *p;
  out.pixels = 1;  // the CNN always points somewhere
  const double spread = model_.spread(0);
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
