// The feature-point autoencoder: its composed backward against finite differences, keeping
// a small target in the reconstruction (the paper's autoencoder erased it), and model files
// that lie.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "archive_file_checks.h"
#include "reach/vision/autoencoder_training.h"
#include "reach/vision/feature_point_autoencoder.h"

namespace reach::vision {
namespace {

namespace fs = std::filesystem;

AutoencoderConfig tiny() {
  AutoencoderConfig c;
  c.width = c.height = 12;
  c.channels1 = c.channels2 = 3;
  c.points = 2;
  c.decoder_hidden = 5;
  c.downsample = 2;
  return c;
}

// loss = sum_i a_i * recon_i over the batch, a fixed pseudo-random a.
double probeLoss(BasicFeaturePointAutoencoder<double>& net, int batch, const nn::Mat<double>& a) {
  net.forward(batch);
  return (net.reconstruction(batch).array() * a.array()).sum();
}

TEST(FeaturePointAutoencoder, BackwardMatchesFiniteDifferences) {
  BasicFeaturePointAutoencoder<double> net(tiny(), 2);
  Rng rng(4);
  net.init(rng);
  std::vector<std::uint8_t> frame(12 * 12 * 3);
  for (int s = 0; s < 2; ++s) {
    for (auto& v : frame) v = static_cast<std::uint8_t>(rng.next() % 256);
    net.setInput(s, frame.data());
  }
  nn::Mat<double> a(net.reconSize(), 2);
  for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = rng.uniform(-1.0, 1.0);
  net.zeroGrad();
  probeLoss(net, 2, a);
  net.backward(2, a);
  // Every block (convolutions, soft-argmax temperatures, decoder), a few entries each, on a
  // step small enough that no ReLU unit crosses its kink.
  int checked = 0;
  for (auto& p : net.params()) {
    for (Eigen::Index k = 0; k < p.size; k += std::max<Eigen::Index>(1, p.size / 3)) {
      const double keep = p.value[k];
      const double h = 1e-6;
      p.value[k] = keep + h;
      const double up = probeLoss(net, 2, a);
      p.value[k] = keep - h;
      const double down = probeLoss(net, 2, a);
      p.value[k] = keep;
      const double numeric = (up - down) / (2 * h);
      EXPECT_NEAR(p.grad[k], numeric, 1e-6 + 1e-5 * std::abs(numeric))
          << "parameter block of " << p.size << ", entry " << k;
      ++checked;
    }
  }
  EXPECT_GT(checked, 25);
}

// A 32x32 table with a dark strip (a fixed "arm") and a 3x3 blue square at a random place,
// 1 % of the frame: what the paper's autoencoder learnt to erase.
FrameSet squares(int n, std::uint64_t seed, std::vector<Eigen::Vector2d>* centres) {
  FrameSet set;
  Rng rng(seed);
  for (int i = 0; i < n; ++i) {
    Frame f;
    f.view.width = f.view.height = 32;
    f.rgb.assign(32 * 32 * 3, 0);
    for (int p = 0; p < 32 * 32; ++p) {
      const bool arm = p % 32 < 6 && p / 32 > 12 && p / 32 < 18;
      f.rgb[3 * p] = arm ? 40 : 150;
      f.rgb[3 * p + 1] = arm ? 40 : 110;
      f.rgb[3 * p + 2] = arm ? 40 : 70;
    }
    const int x = 8 + static_cast<int>(rng.below(22)), y = 1 + static_cast<int>(rng.below(29));
    for (int dy = 0; dy < 3; ++dy) {
      for (int dx = 0; dx < 3; ++dx) {
        std::uint8_t* px = &f.rgb[3 * ((y + dy) * 32 + x + dx)];
        px[0] = 20;
        px[1] = 30;
        px[2] = 230;
      }
    }
    if (centres) centres->push_back({x + 1.5, y + 1.5});
    set.add(f);
  }
  return set;
}

TEST(AutoencoderTraining, KeepsASmallTargetThatAPlainLossErases) {
  AutoencoderTrainOptions o;
  o.network.channels1 = o.network.channels2 = 8;
  o.network.points = 4;
  o.network.decoder_hidden = 64;
  o.network.downsample = 2;
  o.epochs = 40;
  o.batch = 32;
  o.threads = 2;
  o.seed = 3;
  const FrameSet train = squares(400, 1, nullptr);
  std::vector<Eigen::Vector2d> centres;
  const FrameSet test = squares(100, 2, &centres);
  FeaturePointAutoencoder model = trainAutoencoder(train, o);
  const ReconstructionReport r = evaluateReconstruction(model, test, o.foreground_threshold);
  // The square is drawn where it is: closer to the frame than the background is, in nearly
  // every frame, and far closer on average.
  EXPECT_GE(r.kept_share, 0.9) << "foreground RMS " << r.foreground_rms;
  EXPECT_LT(r.foreground_rms, 0.6 * r.erased_rms);
  // One feature point follows the square: an affine map of it gives the square's centre
  // (a check of the latent, with the labels the training never saw).
  double best = 1e9, spread = 0;
  for (int k = 0; k < o.network.points; ++k) {
    Eigen::MatrixXd x(test.size(), 3), y(test.size(), 2);
    for (std::size_t i = 0; i < test.size(); ++i) {
      model.setInput(0, test.frame(i));
      model.encode(1);
      const Eigen::Vector2d uv = model.point(0, k);
      x.row(i) << uv.x(), uv.y(), 1.0;
      y.row(i) = centres[i].transpose();
    }
    const Eigen::MatrixXd fit = x.colPivHouseholderQr().solve(y);
    best = std::min(best, std::sqrt((x * fit - y).rowwise().squaredNorm().mean()));
    spread = std::sqrt((y.rowwise() - y.colwise().mean()).rowwise().squaredNorm().mean());
  }
  // The squares spread over some 9 px RMS; a point that ignored them would miss by as much.
  EXPECT_LT(best, 0.3 * spread) << "no feature point tracks the square (spread " << spread
                                << " px)";

  // The same training with a plain loss: the square is (mostly) erased.
  o.foreground_weight = 0;
  FeaturePointAutoencoder plain = trainAutoencoder(train, o);
  const ReconstructionReport p = evaluateReconstruction(plain, test, o.foreground_threshold);
  EXPECT_GT(p.foreground_rms, r.foreground_rms);
}

TEST(AutoencoderModelFile, RoundTripAndFilesThatLie) {
  const fs::path dir =
      fs::temp_directory_path() / ("reach_autoencoder_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  FeaturePointAutoencoder net(tiny(), 1);
  Rng rng(5);
  net.init(rng);
  const std::string path = (dir / "ae.bin").string();
  saveAutoencoderModel(path, net);
  FeaturePointAutoencoder back = loadAutoencoderModel(path, 3);
  EXPECT_EQ(back.config(), net.config());
  EXPECT_EQ(back.maxBatch(), 3);
  std::vector<std::uint8_t> frame(12 * 12 * 3, 77);
  net.setInput(0, frame.data());
  back.setInput(0, frame.data());
  net.forward(1);
  back.forward(1);
  EXPECT_EQ(net.latent(1), back.latent(1));
  EXPECT_EQ(net.reconstruction(1), back.reconstruction(1));

  test::expectFilesThatLieRefused(path, "ae.bin", "autoencoder model",
                                  [](const std::string& p) { loadAutoencoderModel(p, 1); });
  fs::remove_all(dir);
  EXPECT_THROW(loadAutoencoderModel((dir / "missing.bin").string(), 1), std::runtime_error);
}

TEST(FeaturePointAutoencoder, RefusesSizesItCannotUse) {
  AutoencoderConfig c = tiny();
  c.downsample = 5;  // does not divide 12
  EXPECT_THROW(FeaturePointAutoencoder(c, 1), std::invalid_argument);
  c = tiny();
  c.points = 0;
  EXPECT_THROW(FeaturePointAutoencoder(c, 1), std::invalid_argument);
  FrameSet empty;
  EXPECT_THROW(trainAutoencoder(empty, {}), std::invalid_argument);
}

}  // namespace
}  // namespace reach::vision
