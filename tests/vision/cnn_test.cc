// The CNN locator: its composed backward against finite differences, model files that
// lie, and learning to find the cylinder on frames a real reach-server renders.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "archive_file_checks.h"
#include "frame_recorder.h"
#include "reach/vision/cnn_extractor.h"
#include "reach/vision/cnn_training.h"
#include "reach/vision/extraction_report.h"
#include "server_process.h"

namespace reach::vision {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("reach_cnn_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

CnnConfig tiny() {
  CnnConfig c;
  c.width = c.height = 16;
  c.channels = {3, 3, 3};
  c.head_kernel = 3;  // the heads. padding too
  return c;
}

// loss = a . uv + b * z + c * visible_logit, summed over the batch.
double probeLoss(BasicCnnLocator<double>& net, int batch) {
  net.forward(batch);
  double l = 0;
  for (int s = 0; s < batch; ++s) {
    l += 0.3 * net.pixel(s).x() - 0.7 * net.pixel(s).y() + 2.0 * net.z(s) +
         0.5 * net.visibleLogit(s);
  }
  return l;
}

TEST(CnnLocator, BackwardMatchesFiniteDifferences) {
  BasicCnnLocator<double> net(tiny(), 2);
  Rng rng(3);
  net.init(rng);
  std::vector<std::uint8_t> frame(16 * 16 * 3);
  for (int s = 0; s < 2; ++s) {
    for (auto& v : frame) v = static_cast<std::uint8_t>(rng.next() % 256);
    net.setInput(s, frame.data());
  }
  net.zeroGrad();
  probeLoss(net, 2);
  nn::Mat<double> duv(2, 2), dz(1, 2), dv(1, 2);
  duv.row(0).setConstant(0.3);
  duv.row(1).setConstant(-0.7);
  dz.setConstant(2.0);
  dv.setConstant(0.5);
  net.backward(2, duv, dz, dv);
  // Every parameter block, a few entries each, in double on a step small enough that no ReLU
  // unit crosses its kink.
  auto params = net.params();
  int checked = 0;
  for (auto& p : params) {
    for (Eigen::Index k = 0; k < p.size; k += std::max<Eigen::Index>(1, p.size / 3)) {
      const double keep = p.value[k];
      const double h = 1e-6;
      p.value[k] = keep + h;
      const double up = probeLoss(net, 2);
      p.value[k] = keep - h;
      const double down = probeLoss(net, 2);
      p.value[k] = keep;
      const double numeric = (up - down) / (2 * h);
      EXPECT_NEAR(p.grad[k], numeric, 1e-6 + 1e-5 * std::abs(numeric))
          << "parameter block of " << p.size << ", entry " << k;
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

TEST(CnnModelFile, RoundTripAndFilesThatLie) {
  const fs::path dir = scratch("model");
  fs::create_directories(dir);
  CnnLocator net(tiny(), 1);
  Rng rng(5);
  net.init(rng);
  const std::string path = (dir / "m.bin").string();
  saveCnnModel(path, net);
  CnnLocator back = std::move(loadCnnModel(path).locator);
  std::vector<std::uint8_t> frame(16 * 16 * 3, 77);
  net.setInput(0, frame.data());
  back.setInput(0, frame.data());
  net.forward(1);
  back.forward(1);
  EXPECT_EQ(net.pixel(0), back.pixel(0));
  EXPECT_EQ(net.z(0), back.z(0));
  EXPECT_FALSE(loadCnnModel(path).refiner.has_value());
  // With a refiner (here on 8x8 crops at stride 1): both networks come back.
  CnnConfig rc = tiny();
  rc.width = rc.height = 8;
  rc.strides = {1, 1, 1};
  CnnLocator refiner(rc, 1);
  refiner.init(rng);
  saveCnnModel(path, CnnModel(net, refiner));
  CnnModel both = loadCnnModel(path);
  ASSERT_TRUE(both.refiner.has_value());
  EXPECT_EQ(both.refiner->config().strides, rc.strides);
  refiner.setInput(0, frame.data());
  both.refiner->setInput(0, frame.data());
  refiner.forward(1);
  both.refiner->forward(1);
  EXPECT_EQ(refiner.pixel(0), both.refiner->pixel(0));
  EXPECT_EQ(refiner.visible(0), both.refiner->visible(0));

  test::expectFilesThatLieRefused(path, "m.bin", "CNN model",
                                  [](const std::string& p) { loadCnnModel(p); });
  fs::remove_all(dir);
  EXPECT_THROW(loadCnnModel((dir / "missing.bin").string()), std::runtime_error);
}

TEST(CnnOnServerFrames, LearnsToFindTheCylinderAndRefinesIt) {
  const fs::path root = scratch("learn");
  testing::ServerProcess server;
  RecordOptions o;
  o.out = (root / "train").string();
  o.frames = 400;
  o.background = 2;
  o.seed = 21;
  recordDataset(server.address(), {}, o);
  o.out = (root / "test").string();
  o.frames = 200;
  o.seed = 22;
  recordDataset(server.address(), {}, o);

  TrainingSet set;
  set.add(Dataset::open((root / "train").string()));
  set.addBackgrounds(Dataset::open((root / "train").string()));
  CnnTrainOptions opt;
  opt.epochs = 10;
  std::vector<EpochLog> logs;
  CnnLocator locator = trainCnn(set, opt, [&](const EpochLog& l) { logs.push_back(l); });
  ASSERT_EQ(logs.size(), 10u);
  EXPECT_LT(logs.back().pixel_error, 0.25 * logs.front().pixel_error);
  const Dataset test = Dataset::open((root / "test").string());
  const CylinderGeometry geometry = test.info().geometry;
  const ExtractionReport alone = [&] {
    CnnExtractor e(locator, geometry);
    return evaluateExtractor(e, test);
  }();
  EXPECT_GE(alone.found, alone.frames * 95 / 100);
  EXPECT_LT(alone.xy.mean, 0.008) << "after ten short epochs on 400 frames (0.0057 when written)";
  // A refiner on crops around the cylinder, with arms drawn over some: the cascade is closer.
  CnnTrainOptions ro = opt;
  ro.crop = 32;
  ro.network.channels = {8, 16, 16};
  ro.network.strides = {1, 2, 1};
  ro.network.head_kernel = 3;
  ro.occlusion = 0.3;
  CnnModel model(locator, trainCnn(set, ro));
  ASSERT_EQ(model.refiner->config().width, 32);
  const fs::path file = root / "cascade.bin";
  saveCnnModel(file.string(), model);
  CnnExtractor extractor(loadCnnModel(file.string()), geometry);
  const ExtractionReport r = evaluateExtractor(extractor, test);
  std::printf("mean error: locator %.2f mm, with the refiner %.2f mm\n", 1e3 * alone.xy.mean,
              1e3 * r.xy.mean);
  EXPECT_GE(r.found, r.frames * 95 / 100);
  EXPECT_LT(r.xy.mean, 0.75 * alone.xy.mean)
      << "alone " << alone.xy.mean << ", cascade " << r.xy.mean;
  // Blue the answer's cylinder does not explain (here a patch painted 20 px from the first
  // answered frame's cylinder) declines the frame: wherever the CNN then points, some blue
  // pixels lie outside its outline.
  std::size_t answered = 0;
  while (!r.results[answered].extraction.found()) ++answered;
  Frame painted = test.frame(r.results[answered].index);
  const Eigen::Vector2d at = r.results[answered].extraction.pixel;
  const int pu = static_cast<int>(at.x()) + (at.x() < 60 ? 20 : -24);
  const int pv = static_cast<int>(at.y()) + (at.y() < 60 ? 20 : -24);
  for (int v = pv; v < pv + 4; ++v) {
    for (int u = pu; u < pu + 4; ++u) {
      std::uint8_t* px = painted.rgb.data() + 3 * (v * painted.view.width + u);
      px[0] = px[1] = 0;
      px[2] = 255;
    }
  }
  const Extraction stray = extractor.extract(painted);
  EXPECT_EQ(stray.status, ExtractionStatus::kNotACylinder) << statusName(stray.status);
  EXPECT_NE(stray.why.find("blue pixels lie outside"), std::string::npos) << stray.why;
  // A frame without the target is declined.
  const Extraction none = extractor.extract(test.loadFrame(test.backgroundFiles().front()));
  EXPECT_FALSE(none.found()) << statusName(none.status);
  // A frame of another size than the network's is refused, saying so.
  Frame small = test.frame(0);
  small.view.width = small.view.height = 60;
  small.rgb.resize(60 * 60 * 3);
  try {
    extractor.extract(small);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("trained on 120x120"), std::string::npos) << e.what();
  }
  fs::remove_all(root);
}

}  // namespace
}  // namespace reach::vision
