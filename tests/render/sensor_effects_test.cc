#include "reach/render/sensor_effects.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "reach/common/rng.h"
#include "sensor_normal.h"

namespace reach::render {
namespace {

using sim::SensorParams;

Image flat(int width, int height, std::uint8_t level) {
  Image image;
  image.width = width;
  image.height = height;
  image.rgb.assign(3 * static_cast<std::size_t>(width) * height, level);
  return image;
}

// Colour gradients: smooth but not flat, different per channel.
Image scene(int width, int height) {
  Image image = flat(width, height, 0);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      std::uint8_t* p = &image.rgb[3 * (static_cast<std::size_t>(y) * width + x)];
      // Slopes in levels per pixel, not per image, so that small images are smooth too.
      p[0] = static_cast<std::uint8_t>(40 + std::min(x, 320) / 2);
      p[1] = static_cast<std::uint8_t>(200 - std::min(y, 150));
      p[2] = static_cast<std::uint8_t>(90 + std::min(x * y / 100, 110));
    }
  }
  return image;
}

SensorParams allOn() {
  SensorParams p;
  p.blur_sigma_px = 1.0f;
  p.noise_sigma = 3.0f;
  p.shot_noise = 0.05f;
  p.jpeg_quality = 85;
  return p;
}

double meanAbsDifference(const Image& a, const Image& b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i) sum += std::abs(a.rgb[i] - b.rgb[i]);
  return sum / static_cast<double>(a.rgb.size());
}

std::uint64_t fnv1a(const std::vector<std::uint8_t>& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::uint8_t b : bytes) h = (h ^ b) * 0x100000001b3ULL;
  return h;
}

TEST(SensorEffects, ZeroParamsLeaveTheImageUntouched) {
  const Image original = scene(37, 23);
  Image image = original;
  applySensor(SensorParams{}, 12345, image);
  EXPECT_EQ(image.rgb, original.rgb);
  EXPECT_EQ(image.width, original.width);
  EXPECT_EQ(image.height, original.height);
}

TEST(SensorEffects, SameSeedSameBytesOtherSeedOtherBytes) {
  const Image original = scene(120, 120);
  Image a = original;
  Image b = original;
  Image c = original;
  applySensor(allOn(), 7, a);
  applySensor(allOn(), 7, b);
  applySensor(allOn(), 8, c);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_NE(a.rgb, c.rgb);
  EXPECT_NE(a.rgb, original.rgb);
}

// Blur and noise are this file's integer arithmetic alone: these bytes must not move between
// machines, compilers or optimisation levels. (JPEG's are libjpeg's and stay out of it.)
TEST(SensorEffects, BlurAndNoiseBytesArePinned) {
  Image image = scene(64, 48);
  SensorParams p;
  p.blur_sigma_px = 1.3f;
  p.noise_sigma = 4.0f;
  p.shot_noise = 0.2f;
  applySensor(p, 0xfeedULL, image);
  EXPECT_EQ(fnv1a(image.rgb), 16202677123785660554ULL);
}

TEST(SensorEffects, ThreadsGiveTheSameBytes) {
  const Image original = scene(121, 77);
  Image here = original;
  applySensor(allOn(), 99, here);
  Image there = original;
  std::thread([&] { applySensor(allOn(), 99, there); }).join();
  EXPECT_EQ(here.rgb, there.rgb);
}

TEST(SensorBlur, PointSpreadsAsTheGaussian) {
  constexpr int kSide = 41;
  constexpr int kCentre = kSide / 2;
  for (const float sigma : {0.6f, 1.0f, 2.5f}) {
    SCOPED_TRACE(sigma);
    Image image = flat(kSide, kSide, 0);
    for (int c = 0; c < 3; ++c) image.rgb[3 * (kCentre * kSide + kCentre) + c] = 255;
    SensorParams p;
    p.blur_sigma_px = sigma;
    applySensor(p, 0, image);
    const int radius = static_cast<int>(std::ceil(3.0 * sigma));
    double norm = 0.0;
    for (int k = -radius; k <= radius; ++k) norm += std::exp(-k * k / (2.0 * sigma * sigma));
    const auto at = [&](int dx, int dy, int c) {
      return static_cast<int>(image.rgb[3 * ((kCentre + dy) * kSide + kCentre + dx) + c]);
    };
    int sum = 0;
    for (int dy = -kCentre; dy <= kCentre; ++dy) {
      for (int dx = -kCentre; dx <= kCentre; ++dx) {
        const int v = at(dx, dy, 0);
        sum += v;
        EXPECT_EQ(v, at(dx, dy, 1));
        EXPECT_EQ(v, at(dx, dy, 2));
        EXPECT_EQ(v, at(-dx, dy, 0));
        EXPECT_EQ(v, at(dx, -dy, 0));
        EXPECT_EQ(v, at(dy, dx, 0));
        if (std::max(std::abs(dx), std::abs(dy)) > radius) {
          EXPECT_EQ(v, 0) << dx << "," << dy;
          continue;
        }
        const double expected =
            255.0 * std::exp(-(dx * dx + dy * dy) / (2.0 * sigma * sigma)) / (norm * norm);
        EXPECT_NEAR(v, expected, 0.6) << dx << "," << dy;
      }
    }
    // Each non-zero output is within half a level of its exact value.
    EXPECT_NEAR(sum, 255, 0.5 * (2 * radius + 1) * (2 * radius + 1) / 4.0);
  }
}

TEST(SensorBlur, FlatStaysFlatUpToTheBorders) {
  Image image = flat(30, 20, 201);
  SensorParams p;
  p.blur_sigma_px = 5.0f;  // radius 15: the kernel is wider than the image is tall
  applySensor(p, 0, image);
  EXPECT_EQ(image.rgb, flat(30, 20, 201).rgb);
}

TEST(SensorBlur, TinySigmaIsTheIdentity) {
  const Image original = scene(33, 17);
  Image image = original;
  SensorParams p;
  p.blur_sigma_px = 0.1f;  // radius 1, edge weights below 2^-14
  applySensor(p, 0, image);
  EXPECT_EQ(image.rgb, original.rgb);
}

TEST(SensorBlur, OneColumnAndOnePixelImages) {
  SensorParams p;
  p.blur_sigma_px = 2.0f;
  Image column = scene(1, 50);
  applySensor(p, 0, column);
  EXPECT_EQ(column.rgb.size(), 150u);
  Image pixel = scene(1, 1);
  const Image original = pixel;
  applySensor(p, 0, pixel);
  EXPECT_EQ(pixel.rgb, original.rgb);  // clamped borders: only itself to average
}

struct Moments {
  double mean;
  double stddev;
};

Moments moments(const Image& image) {
  double sum = 0.0;
  double sq = 0.0;
  for (std::uint8_t v : image.rgb) {
    sum += v;
    sq += static_cast<double>(v) * v;
  }
  const double n = static_cast<double>(image.rgb.size());
  const double mean = sum / n;
  return {mean, std::sqrt(sq / n - mean * mean)};
}

TEST(SensorNoise, GreyImageHasTheModelsSpread) {
  const struct {
    float sigma, shot;
  } cases[] = {{3.0f, 0.05f}, {3.0f, 0.0f}, {0.0f, 0.5f}, {10.0f, 0.5f}};
  for (const auto& c : cases) {
    SCOPED_TRACE(testing::Message() << "sigma " << c.sigma << " shot " << c.shot);
    Image image = flat(256, 256, 128);
    SensorParams p;
    p.noise_sigma = c.sigma;
    p.shot_noise = c.shot;
    applySensor(p, 4242, image);
    const Moments m = moments(image);
    const double expected = std::sqrt(c.sigma * c.sigma + c.shot * 128.0);
    EXPECT_NEAR(m.mean, 128.0, 0.2);
    EXPECT_NEAR(m.stddev, expected, 0.03 * expected);
  }
}

TEST(SensorNoise, ShotNoiseAloneLeavesBlackBlack) {
  Image image = flat(64, 64, 0);
  SensorParams p;
  p.shot_noise = 4.0f;
  applySensor(p, 1, image);
  EXPECT_EQ(image.rgb, flat(64, 64, 0).rgb);
}

TEST(SensorNoise, ClampsAtBothEnds) {
  Image image = flat(64, 64, 0);
  for (std::size_t i = 0; i < image.rgb.size(); i += 2) image.rgb[i] = 255;
  SensorParams p;
  p.noise_sigma = 64.0f;
  applySensor(p, 3, image);
  const auto [lo, hi] = std::minmax_element(image.rgb.begin(), image.rgb.end());
  EXPECT_EQ(*lo, 0);
  EXPECT_EQ(*hi, 255);
}

double normalCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

TEST(SensorNormal, InverseCdfMatchesKnownQuantiles) {
  using detail::NormalSampler;
  EXPECT_NEAR(NormalSampler::inverseNormalCdf(0.5), 0.0, 1e-15);
  EXPECT_NEAR(NormalSampler::inverseNormalCdf(0.975), 1.959963984540054, 1e-13);
  EXPECT_NEAR(NormalSampler::inverseNormalCdf(0.001), -3.090232306167814, 1e-13);
  EXPECT_NEAR(NormalSampler::inverseNormalCdf(1e-10), -6.361340902404056, 1e-12);
  EXPECT_NEAR(NormalSampler::inverseNormalCdf(1.0 - 1e-6), 4.753424308822899, 1e-9);
}

TEST(SensorNormal, MillionDrawsAreStandardNormal) {
  constexpr int kDraws = 1'000'000;
  constexpr double kScale = 1.0 / (1 << detail::NormalSampler::kFracBits);
  Rng rng(2024);
  std::vector<std::int32_t> fixed(kDraws);
  detail::NormalSampler::fill(rng, fixed.data(), fixed.size());
  std::vector<double> z(kDraws);
  double sum = 0.0;
  double sq = 0.0;
  int beyond3 = 0;
  int beyond4 = 0;
  int tail_cells = 0;  // |z| past the outer cells' edge, Phi^-1(2^-16) = 4.17
  for (int i = 0; i < kDraws; ++i) {
    const double v = fixed[i] * kScale;
    z[i] = v;
    sum += v;
    sq += v * v;
    beyond3 += std::abs(v) > 3.0;
    beyond4 += std::abs(v) > 4.0;
    tail_cells += std::abs(v) > 4.17;
  }
  const double mean = sum / kDraws;
  const double variance = sq / kDraws - mean * mean;
  // Tolerances are about 4 standard errors of each estimate.
  EXPECT_NEAR(mean, 0.0, 4.0 / std::sqrt(kDraws));
  EXPECT_NEAR(variance, 1.0, 4.0 * std::sqrt(2.0 / kDraws));
  const double p3 = 2.0 * normalCdf(-3.0);  // 0.0027
  EXPECT_NEAR(beyond3, p3 * kDraws, 4.0 * std::sqrt(p3 * kDraws));
  const double p4 = 2.0 * normalCdf(-4.0);  // 6.3e-5
  EXPECT_NEAR(beyond4, p4 * kDraws, 4.0 * std::sqrt(p4 * kDraws));
  // Expected 2^-15 * 1e6 = 31 draws in the exactly sampled outer cells.
  EXPECT_GT(tail_cells, 10);
  EXPECT_LT(tail_cells, 60);

  // Kolmogorov-Smirnov: sup |F_n - Phi| against the 1 % critical value 1.63 / sqrt(n). Equal
  // values (the table's) count as one step of the empirical CDF.
  std::sort(z.begin(), z.end());
  double d = 0.0;
  for (int i = 0; i < kDraws;) {
    int j = i;
    while (j < kDraws && z[j] == z[i]) ++j;
    const double f = normalCdf(z[i]);
    d = std::max({d, f - static_cast<double>(i) / kDraws, static_cast<double>(j) / kDraws - f});
    i = j;
  }
  EXPECT_LT(d, 1.63 / std::sqrt(kDraws));
}

TEST(SensorNormal, FillIsItsOwnSequenceWhateverTheLength) {
  // fill(n) is a prefix of fill(m > n): a frame's draws do not depend on how they are split.
  Rng a(77);
  Rng b(77);
  std::vector<std::int32_t> longer(4001);
  std::vector<std::int32_t> shorter(4001);
  detail::NormalSampler::fill(a, longer.data(), longer.size());
  detail::NormalSampler::fill(b, shorter.data(), 3999);
  EXPECT_TRUE(std::equal(shorter.begin(), shorter.begin() + 3999, longer.begin()));
}

TEST(SensorJpeg, QualityHundredKeepsASmoothImage) {
  const Image original = scene(120, 120);
  Image image = original;
  SensorParams p;
  p.jpeg_quality = 100;
  applySensor(p, 0, image);
  EXPECT_EQ(image.width, 120);
  EXPECT_EQ(image.height, 120);
  ASSERT_EQ(image.rgb.size(), original.rgb.size());
  EXPECT_LE(meanAbsDifference(image, original), 2.0);
}

TEST(SensorJpeg, QualityTenSmearsACheckerboard) {
  Image original = flat(64, 64, 0);
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      if ((x + y) % 2) std::fill_n(&original.rgb[3 * (y * 64 + x)], 3, 255);
    }
  }
  Image coarse = original;
  SensorParams p;
  p.jpeg_quality = 10;
  applySensor(p, 0, coarse);
  Image fine = original;
  p.jpeg_quality = 95;
  applySensor(p, 0, fine);
  ASSERT_EQ(coarse.rgb.size(), original.rgb.size());
  // A one-pixel checkerboard is all highest frequency, which quality 10 quantises hardest.
  EXPECT_GT(meanAbsDifference(coarse, original), 10.0);
  EXPECT_GT(meanAbsDifference(coarse, original), 3.0 * meanAbsDifference(fine, original));
}

TEST(SensorJpeg, OddSizesRoundTrip) {
  for (const auto& [w, h] : {std::pair{121, 77}, {1, 1}, {1, 33}, {17, 1}, {255, 3}}) {
    SCOPED_TRACE(testing::Message() << w << "x" << h);
    const Image original = scene(w, h);
    Image image = original;
    SensorParams p;
    p.jpeg_quality = 95;
    applySensor(p, 0, image);
    EXPECT_EQ(image.width, w);
    EXPECT_EQ(image.height, h);
    ASSERT_EQ(image.rgb.size(), original.rgb.size());
    EXPECT_LE(meanAbsDifference(image, original), 6.0);
  }
}

TEST(SensorJpeg, NoisyFrameAtQualityHundredGrowsTheBuffer) {
  // Noise at full quality compresses worst: the output buffer has to grow mid-frame.
  Image image = flat(200, 200, 128);
  SensorParams p;
  p.noise_sigma = 64.0f;
  p.jpeg_quality = 100;
  applySensor(p, 11, image);
  Image again = flat(200, 200, 128);
  applySensor(p, 11, again);
  EXPECT_EQ(image.rgb, again.rgb);
}

void expectRefused(SensorParams p, const std::string& field) {
  try {
    validateSensor(p);
    ADD_FAILURE() << field << " accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
  Image image = flat(4, 4, 9);
  EXPECT_THROW(applySensor(p, 0, image), std::invalid_argument) << field;
  EXPECT_EQ(image.rgb, flat(4, 4, 9).rgb);
}

TEST(SensorValidation, RefusesEachBadField) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (const float bad : {nan, inf, -0.5f, 5.01f}) {
    SensorParams p;
    p.blur_sigma_px = bad;
    expectRefused(p, "blur_sigma_px");
  }
  for (const float bad : {nan, -inf, -1.0f, 64.5f}) {
    SensorParams p;
    p.noise_sigma = bad;
    expectRefused(p, "noise_sigma");
  }
  for (const float bad : {nan, inf, -0.01f, 4.5f}) {
    SensorParams p;
    p.shot_noise = bad;
    expectRefused(p, "shot_noise");
  }
  for (const int bad : {-1, 101, 1000}) {
    SensorParams p;
    p.jpeg_quality = bad;
    expectRefused(p, "jpeg_quality");
  }
  try {
    SensorParams p;
    p.noise_sigma = 65.0f;
    validateSensor(p);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("[0, 64]"), std::string::npos) << e.what();
  }
}

TEST(SensorValidation, AcceptsTheRangesEnds) {
  SensorParams p;
  EXPECT_NO_THROW(validateSensor(p));
  p.blur_sigma_px = 5.0f;
  p.noise_sigma = 64.0f;
  p.shot_noise = 4.0f;
  p.jpeg_quality = 100;
  EXPECT_NO_THROW(validateSensor(p));
  Image image = scene(20, 10);
  EXPECT_NO_THROW(applySensor(p, 0, image));
}

TEST(SensorValidation, RefusesAnImageOfTheWrongSize) {
  Image image = flat(4, 4, 0);
  image.rgb.pop_back();
  EXPECT_THROW(applySensor(allOn(), 0, image), std::invalid_argument);
  Image empty;
  EXPECT_NO_THROW(applySensor(allOn(), 0, empty));
}

}  // namespace
}  // namespace reach::render
