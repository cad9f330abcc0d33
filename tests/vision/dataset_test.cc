// Data sets on disk: a round trip, files that lie give errors naming the file, and a recording
// that the same seed repeats label for label.
#include "reach/vision/dataset.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "frame_recorder.h"
#include "reach/common/png.h"
#include "server_process.h"

namespace reach::vision {
namespace {

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d = fs::temp_directory_path() / ("reach_vision_" + std::string(info->name()) +
                                                  "_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

std::string blankPng(int w, int h) {
  return png::encode(w, h, std::vector<std::uint8_t>(3u * w * h, 90).data(), 3u * w * h);
}

DatasetInfo info() {
  DatasetInfo i;
  i.view = viewOf(CameraParams{});
  i.seed = 7;
  i.server_version = "test";
  return i;
}

fs::path writeSmall(const std::string& name) {
  const fs::path dir = freshDir(name);
  DatasetWriter w(dir.string(), info());
  for (std::size_t i = 0; i < 3; ++i) {
    FrameLabel l;
    l.seed = 100 + i;
    l.target = {0.1 * i, -0.2, 1.12};
    l.q = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
    l.visible_fraction = 0.5;
    w.addFrame(2 - i, l, blankPng(120, 120));  // out of order: rows follow the index
  }
  w.addBackground(0, blankPng(120, 120));
  w.finish();
  return dir;
}

TEST(Dataset, RoundTripKeepsLabelsCameraAndFrames) {
  const fs::path dir = writeSmall("rt");
  const Dataset d = Dataset::open(dir.string());
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d.labels()[0].seed, 102u);
  EXPECT_DOUBLE_EQ(d.labels()[2].target.x(), 0.0);
  EXPECT_DOUBLE_EQ(d.labels()[1].q[5], 0.6);
  EXPECT_EQ(d.labels()[1].file, "frames/000001.png");
  EXPECT_TRUE(d.info().view.world_from_camera.isApprox(info().view.world_from_camera));
  EXPECT_DOUBLE_EQ(d.info().view.intrinsics.fx, info().view.intrinsics.fx);
  EXPECT_EQ(d.frame(1).rgb.size(), 120u * 120u * 3u);
  EXPECT_EQ(d.backgroundFiles().size(), 1u);
  EXPECT_THROW(DatasetWriter(dir.string(), info()), std::runtime_error);  // never overwritten
  fs::remove_all(dir);
}

TEST(Dataset, BrokenPartsAreNamed) {
  const fs::path dir = writeSmall("broken");
  // A row with a word where a number belongs.
  {
    std::ifstream in(dir / "index.csv");
    std::string all((std::istreambuf_iterator<char>(in)), {});
    const auto pos = all.find("0.5\n");
    all.replace(pos, 3, "half");
    std::ofstream(dir / "index.csv") << all;
  }
  try {
    Dataset::open(dir.string());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("index.csv:2"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);

  const fs::path dir2 = writeSmall("frame");
  std::ofstream(dir2 / "frames" / "000001.png") << "truncated";
  const Dataset d = Dataset::open(dir2.string());
  try {
    d.frame(1);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("000001.png"), std::string::npos) << e.what();
  }
  png::writeFile((dir2 / "frames" / "000002.png").string(),
                 {64, 64, std::vector<std::uint8_t>(64 * 64 * 3)});
  EXPECT_THROW(d.frame(2), std::runtime_error);  // 64x64 where the camera has 120x120
  fs::remove(dir2 / "meta.json");
  EXPECT_THROW(Dataset::open(dir2.string()), std::runtime_error);
  fs::remove_all(dir2);
}

TEST(Dataset, FramesThatDoNotMatchTheirCameraAreRefused) {
  Frame f;
  f.view = viewOf(CameraParams{});
  EXPECT_THROW(f.validate(), std::invalid_argument);  // empty
  f.rgb.assign(100, 0);
  EXPECT_THROW(f.validate(), std::invalid_argument);  // wrong size
  f.rgb.assign(120 * 120 * 3, 0);
  EXPECT_NO_THROW(f.validate());
  f.view.intrinsics.fx = 0;
  EXPECT_THROW(f.validate(), std::invalid_argument);
}

// Arms at random poses that push and topple a physical cylinder: the two recording threads
// deal the waves in turn, so each session's history, and with it every episode, repeats.
TEST(DatasetRecording, TheSameSeedRecordsTheSameLabelsWithAPhysicalCylinder) {
  testing::ServerProcess server;
  std::vector<std::vector<FrameLabel>> recordings;
  for (int r = 0; r < 2; ++r) {
    RecordOptions o;
    o.out = freshDir("rec" + std::to_string(r)).string();
    o.frames = 240;
    o.background = 0;
    o.arm = "random";
    o.cylinder = "physical";
    o.sessions = 8;
    o.seed = 4;
    o.visibility = false;
    recordDataset(server.address(), {}, o);
    recordings.push_back(Dataset::open(o.out).labels());
    fs::remove_all(o.out);
  }
  ASSERT_EQ(recordings[0].size(), 240u);
  int toppled = 0;
  for (std::size_t i = 0; i < recordings[0].size(); ++i) {
    const FrameLabel &a = recordings[0][i], &b = recordings[1][i];
    EXPECT_EQ(a.target, b.target) << "frame " << i;
    EXPECT_EQ(a.axis, b.axis) << "frame " << i;
    EXPECT_EQ(a.q, b.q) << "frame " << i;
    toppled += a.lying;
  }
  EXPECT_GT(toppled, 0) << "no arm toppled a cylinder: the test shows nothing about contacts";
}

// An appearance recording: every frame its own draw and camera, an empty frame of the same
// episode, and the same seed repeats it byte for byte.
TEST(DatasetRecording, AnAppearanceRecordingCarriesDrawsCamerasAndEmptyFramesAndRepeats) {
  testing::ServerProcess server;
  std::vector<std::string> dirs;
  for (int r = 0; r < 2; ++r) {
    RecordOptions o;
    o.out = freshDir("app" + std::to_string(r)).string();
    o.frames = 40;
    o.background = 0;
    o.sessions = 8;
    o.seed = 5;
    o.appearance = "strong";
    recordDataset(server.address(), {}, o);
    dirs.push_back(o.out);
  }
  const Dataset a = Dataset::open(dirs[0]), b = Dataset::open(dirs[1]);
  EXPECT_EQ(a.info().appearance, "strong");
  ASSERT_EQ(a.size(), 40u);
  int distinct_cameras = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const FrameLabel& l = a.labels()[i];
    ASSERT_TRUE(l.view.has_value()) << "frame " << i;
    EXPECT_NE(l.appearance.find("clutter"), std::string::npos);
    EXPECT_EQ(l.appearance, b.labels()[i].appearance);
    EXPECT_EQ(a.frame(i).rgb, b.frame(i).rgb) << "frame " << i;
    const std::optional<Frame> empty = a.emptyFrame(i);
    ASSERT_TRUE(empty.has_value());
    EXPECT_NE(empty->rgb, a.frame(i).rgb);
    EXPECT_GT(l.visible_fraction, 0.3) << "frame " << i;  // the arm at its initial pose
    distinct_cameras += !l.view->world_from_camera.isApprox(a.info().view.world_from_camera, 1e-9);
  }
  EXPECT_GT(distinct_cameras, 35);
  // A hidden perturbation: the same frames and labels, each frame reporting the nominal camera.
  RecordOptions hidden;
  hidden.out = freshDir("hidden").string();
  hidden.frames = 40;
  hidden.background = 0;
  hidden.sessions = 8;
  hidden.seed = 5;
  hidden.appearance = "strong";
  hidden.hide_camera = true;
  recordDataset(server.address(), {}, hidden);
  dirs.push_back(hidden.out);
  const Dataset h = Dataset::open(hidden.out);
  EXPECT_TRUE(h.info().camera_hidden);
  for (std::size_t i = 0; i < h.size(); ++i) {
    EXPECT_EQ(h.frame(i).rgb, a.frame(i).rgb) << "frame " << i;
    EXPECT_EQ(h.labels()[i].visible_fraction, a.labels()[i].visible_fraction) << "frame " << i;
    EXPECT_TRUE(
        h.labels()[i].view->world_from_camera.isApprox(h.info().view.world_from_camera, 1e-12));
  }
  // The data set's camera is the nominal one the server takes frames with under preset none.
  RecordOptions plain = hidden;
  plain.out = freshDir("plain").string();
  plain.frames = 8;
  plain.appearance = "none";
  plain.hide_camera = false;
  recordDataset(server.address(), {}, plain);
  dirs.push_back(plain.out);
  const CameraView nominal = Dataset::open(plain.out).info().view;
  EXPECT_TRUE(a.info().view.world_from_camera.isApprox(nominal.world_from_camera, 1e-12));
  EXPECT_DOUBLE_EQ(a.info().view.intrinsics.fy, nominal.intrinsics.fy);
  for (const auto& d : dirs) fs::remove_all(d);
}

}  // namespace
}  // namespace reach::vision
