// The classical pipeline on frames a real reach-server renders under appearance randomisation
// (light, surfaces, clutter, perturbed camera, sensor noise; docs/vision.md, "Under appearance
// randomisation"), each frame against its own episode's empty frame. The bars are looser than
// the figures measured on 1000-frame sets, so that 60 frames hold them, but tight enough that
// the pipeline before appearance support fails them (under strong it answered 6 % of frames).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "frame_recorder.h"
#include "reach/common/png.h"
#include "reach/vision/classical_extractor.h"
#include "reach/vision/cnn_training.h"
#include "reach/vision/extraction_report.h"
#include "server_process.h"

namespace reach::vision {
namespace {

namespace fs = std::filesystem;

struct Outcome {
  int half_visible = 0, half_visible_answered = 0, answered = 0;
  double mean_m = 0, max_m = 0;
};

Outcome extractRecorded(const std::string& server, const std::string& preset, std::uint64_t seed) {
  RecordOptions o;
  o.out = (fs::temp_directory_path() /
           ("reach_vision_appearance_" + preset + "_" + std::to_string(::getpid())))
              .string();
  fs::remove_all(o.out);
  o.frames = 60;
  o.background = 0;
  o.sessions = 12;
  o.seed = seed;
  o.appearance = preset;
  recordDataset(server, {}, o);
  const Dataset data = Dataset::open(o.out);
  BackgroundModel first;
  first.add(*data.emptyFrame(0));
  ClassicalExtractor extractor(std::move(first), data.info().geometry);
  const ExtractionReport r = evaluateExtractor(extractor, data);
  Outcome out;
  double sum = 0;
  for (const FrameResult& fr : r.results) {
    const bool half = data.labels()[fr.index].visible_fraction >= 0.5;
    out.half_visible += half;
    if (!fr.extraction.found()) continue;
    ++out.answered;
    out.half_visible_answered += half;
    sum += fr.error.norm();
    out.max_m = std::max(out.max_m, fr.error.norm());
  }
  out.mean_m = out.answered ? sum / out.answered : 0.0;
  ::testing::Test::RecordProperty("half_visible", out.half_visible);
  ::testing::Test::RecordProperty("half_visible_answered", out.half_visible_answered);
  ::testing::Test::RecordProperty("mean_um", static_cast<int>(1e6 * out.mean_m));
  ::testing::Test::RecordProperty("max_um", static_cast<int>(1e6 * out.max_m));
  fs::remove_all(o.out);
  return out;
}

TEST(AppearanceExtraction, MildFramesAreAnsweredToAFractionOfAMillimetre) {
  testing::ServerProcess server;
  const Outcome o = extractRecorded(server.address(), "mild", 31);
  ASSERT_GT(o.half_visible, 50);
  EXPECT_GE(o.half_visible_answered, 0.95 * o.half_visible);
  EXPECT_LE(o.mean_m, 0.001);  // 0.34 mm on 1000 frames
  EXPECT_LE(o.max_m, 0.005);
}

TEST(AppearanceExtraction, StrongFramesAreAnsweredWithinMillimetresAndNeverFarOff) {
  testing::ServerProcess server;
  const Outcome o = extractRecorded(server.address(), "strong", 32);
  ASSERT_GT(o.half_visible, 50);
  EXPECT_GE(o.half_visible_answered, 0.65 * o.half_visible);  // 85 % on 1000 frames
  EXPECT_LE(o.mean_m, 0.003);                                 // 1.9 mm on 1000 frames
  EXPECT_LE(o.max_m, 0.02) << "an answer off by more than 2 cm: it should have been declined";
}

TEST(AppearanceExtraction, AnEpisodeBackgroundOfAnotherSizeIsRefused) {
  BackgroundModel bg;
  Frame f;
  f.view = viewOf(CameraParams{});
  f.rgb.assign(3u * f.view.width * f.view.height, 90);
  bg.add(f);
  ClassicalExtractor extractor(std::move(bg), CylinderGeometry{});
  Frame small = f;
  small.view.width /= 2;
  small.rgb.resize(3u * small.view.width * small.view.height);
  EXPECT_THROW(extractor.setEpisodeBackground(small), std::invalid_argument);
}

// Each frame has its own camera: the CNN learns the target's image through it, not through
// the data set's nominal camera (2 cm and a degree off under strong, several pixels).
TEST(AppearanceExtraction, CnnTrainingLabelsFollowEachFramesOwnCamera) {
  const fs::path dir =
      fs::temp_directory_path() / ("reach_vision_appearance_labels_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  DatasetInfo info;
  info.view = viewOf(CameraParams{});
  info.appearance = "strong";
  const CameraView moved = [&] {
    CameraView v = info.view;
    v.world_from_camera.translate(Eigen::Vector3d(0.02, -0.01, 0.0));
    v.world_from_camera.rotate(Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitX()));
    return v;
  }();
  const std::string png =
      png::encode(120, 120, std::vector<std::uint8_t>(3u * 120 * 120, 90).data(), 3u * 120 * 120);
  {
    DatasetWriter w(dir.string(), info);
    FrameLabel l;
    l.target = {0.2, -0.1, 1.12};
    l.axis = Eigen::Vector3d::UnitZ();
    l.view = moved;
    w.addFrame(0, l, png, png);
    w.finish();
  }
  TrainingSet set;
  set.add(Dataset::open(dir.string()));
  ASSERT_EQ(set.size(), 1u);
  const Eigen::Vector2d own = *moved.project({0.2, -0.1, 1.12});
  const Eigen::Vector2d nominal = *info.view.project({0.2, -0.1, 1.12});
  EXPECT_GT((own - nominal).norm(), 2.0) << "the test's camera moves too little to tell";
  EXPECT_LT((set.labels[0].uv - own).norm(), 1e-6);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace reach::vision
