// The classical pipeline on frames a real reach-server renders: accuracy at the initial
// pose, at random arm poses and with toppled cylinders, and the frames it must decline.
#include "reach/vision/classical_extractor.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "frame_recorder.h"
#include "reach/vision/dataset.h"
#include "reach/vision/extraction_report.h"
#include "server_process.h"

namespace reach::vision {
namespace {

namespace fs = std::filesystem;

class ClassicalOnServerFrames : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("reach_vision_classical_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    server_ = std::make_unique<testing::ServerProcess>();
    record("initial", 300, "initial", "ghost", 0.0, 11);
    record("random", 300, "random", "ghost", 0.0, 12);
    record("side", 100, "initial", "ghost", 1.0, 13);
  }
  static void TearDownTestSuite() {
    server_.reset();
    fs::remove_all(root_);
  }
  static void record(const std::string& name, int frames, const std::string& arm,
                     const std::string& cylinder, double on_side, std::uint64_t seed) {
    RecordOptions o;
    o.out = (root_ / name).string();
    o.frames = frames;
    o.arm = arm;
    o.cylinder = cylinder;
    o.on_side = on_side;
    o.background = 4;
    o.seed = seed;
    recordDataset(server_->address(), {}, o);
  }
  static Dataset data(const std::string& name) { return Dataset::open((root_ / name).string()); }
  static ClassicalExtractor extractorFor(const Dataset& d) {
    BackgroundModel bg;
    for (const auto& f : d.backgroundFiles()) bg.add(d.loadFrame(f));
    return ClassicalExtractor(bg, d.info().geometry);
  }

  static inline fs::path root_;
  static inline std::unique_ptr<testing::ServerProcess> server_;
};

TEST_F(ClassicalOnServerFrames, InitialPoseIsSubMillimetre) {
  const Dataset d = data("initial");
  ClassicalExtractor ex = extractorFor(d);
  const ExtractionReport r = evaluateExtractor(ex, d);
  EXPECT_EQ(r.found, r.frames) << "no frame at the initial pose may be declined";
  for (const ErrorStats& e : {r.x, r.y}) {
    EXPECT_LE(e.mean, 0.0005);
    EXPECT_LE(e.p95, 0.0015);
    EXPECT_LE(e.max, 0.003);
  }
  // The estimate's pixel is the server's projection of the target, within a fraction of a
  // pixel: image and table agree through the camera the Camera RPC reports.
  for (const FrameResult& fr : r.results) {
    const auto uv = d.info().view.project(d.labels()[fr.index].target);
    ASSERT_TRUE(uv.has_value());
    EXPECT_LT((fr.extraction.pixel - *uv).norm(), 0.4) << "frame " << fr.index;
  }
}

TEST_F(ClassicalOnServerFrames, RandomPosesAnswerWhatIsVisibleAndDeclineTheRest) {
  const Dataset d = data("random");
  ClassicalExtractor ex = extractorFor(d);
  const ExtractionReport r = evaluateExtractor(ex, d);
  int visible = 0;
  for (const FrameResult& fr : r.results) {
    const FrameLabel& l = d.labels()[fr.index];
    visible += l.visible_fraction >= 0.5;
    if (l.visible_fraction < 0.2) {
      EXPECT_FALSE(fr.extraction.found())
          << "frame " << fr.index << " is " << 100 * l.visible_fraction << " % visible";
    }
    if (fr.extraction.found()) {
      EXPECT_LT(fr.error.norm(), 0.005) << "frame " << fr.index;
    }
  }
  EXPECT_GE(r.found, visible) << "every frame at least half visible is answered";
  EXPECT_LE(r.x.p95, 0.003);
  EXPECT_LE(r.y.p95, 0.003);
}

TEST_F(ClassicalOnServerFrames, CylindersOnTheirSideAreFoundAsLying) {
  const Dataset d = data("side");
  ClassicalExtractor ex = extractorFor(d);
  const ExtractionReport r = evaluateExtractor(ex, d);
  EXPECT_GE(r.found, r.frames * 95 / 100);
  int lying = 0;
  for (const FrameResult& fr : r.results) lying += fr.extraction.found() && fr.extraction.lying;
  EXPECT_EQ(lying, r.found);
  EXPECT_LE(r.xy.p95, 0.003);
  EXPECT_NEAR(r.results.front().extraction.position.z(), d.info().geometry.lyingCentreZ(), 1e-9);
}

TEST_F(ClassicalOnServerFrames, DeclinesEmptyFramesAndTwoCylinders) {
  const Dataset d = data("initial");
  ClassicalExtractor ex = extractorFor(d);
  // A background frame: no target.
  const Frame empty = d.loadFrame(d.backgroundFiles().front());
  const Extraction none = ex.extract(empty);
  EXPECT_EQ(none.status, ExtractionStatus::kNoTarget);
  EXPECT_FALSE(none.why.empty());
  // Two frames' cylinders in one: two blobs far apart.
  Frame two = d.frame(0);
  const Frame other = d.frame(1);
  const auto& bg = d.loadFrame(d.backgroundFiles().front()).rgb;
  for (std::size_t i = 0; i < two.rgb.size(); ++i) {
    if (other.rgb[i] != bg[i]) two.rgb[i] = other.rgb[i];
  }
  ASSERT_GT((d.labels()[0].target - d.labels()[1].target).norm(), 0.2);
  const Extraction both = ex.extract(two);
  EXPECT_EQ(both.status, ExtractionStatus::kSeveralBlobs) << statusName(both.status);
  EXPECT_NE(both.why.find("blobs"), std::string::npos) << both.why;
}

TEST_F(ClassicalOnServerFrames, BadFramesGiveClearErrors) {
  const Dataset d = data("initial");
  ClassicalExtractor ex = extractorFor(d);
  Frame f = d.frame(0);
  f.rgb.clear();
  EXPECT_THROW(ex.extract(f), std::invalid_argument);
  Frame small;
  small.view = d.info().view;
  small.view.width = small.view.height = 60;
  small.rgb.assign(60 * 60 * 3, 0);
  try {
    ex.extract(small);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("background"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ClassicalExtractor(BackgroundModel{}, d.info().geometry), std::logic_error);
}

// Frames recorded at random arm poses (reach-vision dataset --arm random, seeds 20, 21, 25
// and 29) where the arm's hand covers much of the cylinder. The positions the pixels allow
// reach 2.6-3.9 mm from the estimate; the set of them, linearised, was taken for 4.0-4.3 mm
// wide in the three frames 50-60 % visible (declined as uncertain) and for 2.1 mm wide in the
// 37 % one, whose answer was 3.1 mm off. The last, 60 % visible, shows only the cap poking
// through the hand: the pixels leave the position open by 6 mm, and the centre of what they
// allow is 5.8 mm off.
TEST(ClassicalOnRecordedFrames, AnswersWhatThePixelsFixUnderTheArmAndDeclinesTheRest) {
  const Dataset d = Dataset::open(std::string(REACH_VISION_TEST_DATA) + "/occluded_frames");
  BackgroundModel bg;
  for (const auto& f : d.backgroundFiles()) bg.add(d.loadFrame(f));
  ClassicalExtractor ex(bg, d.info().geometry);
  ASSERT_EQ(d.size(), 5u);
  for (std::size_t i = 0; i < d.size(); ++i) {
    const FrameLabel& l = d.labels()[i];
    const Extraction e = ex.extract(d.frame(i));
    if (l.file == "frames/seed20_002110.png") {
      EXPECT_EQ(e.status, ExtractionStatus::kUncertain) << statusName(e.status);
      EXPECT_GT(e.uncertainty, 0.005);
      continue;
    }
    EXPECT_TRUE(e.found()) << l.file << " (" << 100 * l.visible_fraction
                           << " % visible): " << statusName(e.status) << ", " << e.why;
    if (!e.found()) continue;
    EXPECT_LT((e.position.head<2>() - l.target.head<2>()).norm(), 0.003) << l.file;
    EXPECT_LE(e.uncertainty, 0.004) << l.file;
  }
}

}  // namespace
}  // namespace reach::vision
