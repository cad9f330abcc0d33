#include "reach/render/png_codec.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "test_scene.h"

namespace reach::render::testing {
namespace {

TEST(PngCodec, RenderedFrameRoundTripsThroughOpenCv) {
  const std::vector<sim::PosedShape> scene = {table(), target(0.1, 0.2)};
  const Image image = sharedRenderer().render(scene, CameraParams{}, false);
  const std::string png = encodePng(image);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const std::vector<std::uint8_t> bytes(png.begin(), png.end());
  const cv::Mat bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
  ASSERT_EQ(bgr.rows, image.height);
  ASSERT_EQ(bgr.cols, image.width);
  int mismatches = 0;
  for (int row = 0; row < bgr.rows; ++row) {
    for (int col = 0; col < bgr.cols; ++col) {
      const auto px = bgr.at<cv::Vec3b>(row, col);
      const std::uint8_t* rgb = &image.rgb[(static_cast<std::size_t>(row) * image.width + col) * 3];
      if (px[2] != rgb[0] || px[1] != rgb[1] || px[0] != rgb[2]) ++mismatches;
    }
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(decodePng(png).rgb, image.rgb);
}

TEST(PngCodec, ChannelOrderIsRgb) {
  Image image;
  image.width = 2;
  image.height = 1;
  image.rgb = {255, 0, 0, 0, 0, 255};  // red, blue
  const std::string png = encodePng(image);
  const cv::Mat bgr =
      cv::imdecode(std::vector<std::uint8_t>(png.begin(), png.end()), cv::IMREAD_COLOR);
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 1), cv::Vec3b(255, 0, 0));
}

TEST(PngCodec, MismatchedBufferIsRejected) {
  Image image;
  image.width = 4;
  image.height = 4;
  image.rgb.resize(10);
  EXPECT_THROW(encodePng(image), std::invalid_argument);
  EXPECT_THROW(decodePng("not a png"), std::invalid_argument);
}

}  // namespace
}  // namespace reach::render::testing
