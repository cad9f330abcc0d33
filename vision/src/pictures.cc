#include "reach/vision/pictures.h"

#include <algorithm>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace reach::vision {
namespace {

cv::Mat matOf(const png::RgbImage& im) {
  return cv::Mat(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.rgb.data())).clone();
}
png::RgbImage imageOf(const cv::Mat& m) {
  png::RgbImage im{m.cols, m.rows, {}};
  cv::Mat c = m.isContinuous() ? m : m.clone();
  im.rgb.assign(c.data, c.data + c.total() * 3);
  return im;
}

cv::Mat enlarged(const cv::Mat& rgb, int scale) {
  cv::Mat big;
  cv::resize(rgb, big, cv::Size(), scale, scale, cv::INTER_NEAREST);
  return big;
}

cv::Mat maskImage(const std::vector<std::uint8_t>& mask, int w, int h) {
  cv::Mat grey(h, w, CV_8U, const_cast<std::uint8_t*>(mask.data()));
  cv::Mat rgb;
  cv::cvtColor(grey, rgb, cv::COLOR_GRAY2RGB);
  return rgb;
}

cv::Point at(const Eigen::Vector2d& uv, int scale) {
  return {static_cast<int>(std::lround(uv.x() * scale)),
          static_cast<int>(std::lround(uv.y() * scale))};
}

void drawMarks(cv::Mat& img, const CameraView& view, const Marks& m, int scale) {
  if (m.outline && !m.outline->empty()) {
    std::vector<cv::Point> pts;
    for (const auto& v : m.outline->vertices()) pts.push_back(at(v, scale));
    cv::polylines(img, pts, true, cv::Scalar(0, 255, 0), 1, cv::LINE_AA);
  }
  if (m.centroid) {
    cv::drawMarker(img, at(*m.centroid, scale), cv::Scalar(255, 60, 60), cv::MARKER_CROSS,
                   2 * scale, 1);
  }
  if (m.truth) {
    if (auto uv = view.project(*m.truth))
      cv::circle(img, at(*uv, scale), scale, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  if (m.extraction && m.extraction->found()) {
    cv::drawMarker(img, at(m.extraction->pixel, scale), cv::Scalar(255, 230, 0),
                   cv::MARKER_TILTED_CROSS, 2 * scale, 1);
  }
  if (!m.caption.empty()) {
    cv::putText(img, m.caption, {4, img.rows - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.35,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
}

}  // namespace

png::RgbImage annotatedFrame(const Frame& frame, const Marks& marks, int scale) {
  frame.validate();
  const png::RgbImage im{frame.view.width, frame.view.height, frame.rgb};
  cv::Mat big = enlarged(matOf(im), scale);
  drawMarks(big, frame.view, marks, scale);
  return imageOf(big);
}

png::RgbImage stagesPicture(const Frame& frame, const ClassicalStages& st,
                            const Extraction& extraction, std::optional<Eigen::Vector3d> truth,
                            int scale) {
  const int w = st.width, h = st.height;
  const png::RgbImage im{w, h, frame.rgb};
  std::vector<cv::Mat> panels;
  panels.push_back(enlarged(matOf(im), scale));
  for (const auto* mask : {&st.difference, &st.changed, &st.target, &st.occluder}) {
    panels.push_back(enlarged(maskImage(*mask, w, h), scale));
  }
  cv::Mat fit = enlarged(maskImage(st.target, w, h), scale);
  Marks marks;
  marks.extraction = &extraction;
  marks.outline = &st.outline;
  if (extraction.pixels > 0) marks.centroid = st.centroid;
  marks.truth = truth;
  drawMarks(fit, frame.view, marks, scale);
  panels.push_back(fit);
  const char* names[] = {"frame", "difference", "changed", "target", "occluder", "fit"};
  for (std::size_t i = 0; i < panels.size(); ++i) {
    cv::putText(panels[i], names[i], {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(255, 255, 0), 1, cv::LINE_AA);
  }
  cv::Mat row;
  cv::hconcat(panels, row);
  return imageOf(row);
}

png::RgbImage reconstructionPicture(const Frame& frame, FeaturePointAutoencoder& model, int scale) {
  frame.validate();
  model.setInput(0, frame.rgb.data());
  model.forward(1);
  const png::RgbImage im{frame.view.width, frame.view.height, frame.rgb};
  cv::Mat input = enlarged(matOf(im), scale);
  // Each point a circle of its own colour, on the input.
  const int k = model.config().points;
  for (int i = 0; i < k; ++i) {
    cv::Mat hue(1, 1, CV_8UC3, cv::Scalar(static_cast<double>(180 * i / k), 255, 255));
    cv::Mat rgb;
    cv::cvtColor(hue, rgb, cv::COLOR_HSV2RGB);
    const cv::Vec3b c = rgb.at<cv::Vec3b>(0, 0);
    cv::circle(input, at(model.point(0, i), scale), 2 * scale, cv::Scalar(c[0], c[1], c[2]), 2,
               cv::LINE_AA);
  }
  const int rw = model.reconWidth(), rh = model.reconHeight();
  const auto recon = model.reconstruction(1).col(0);
  png::RgbImage r{rw, rh, std::vector<std::uint8_t>(static_cast<std::size_t>(rw) * rh * 3)};
  for (int i = 0; i < model.reconSize(); ++i) {
    r.rgb[i] =
        static_cast<std::uint8_t>(std::clamp(std::lround(255.0 * (recon(i) + 0.5)), 0L, 255L));
  }
  cv::Mat output = enlarged(matOf(r), scale * model.config().downsample);
  cv::putText(input, "input + feature points", {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(255, 255, 0), 1, cv::LINE_AA);
  cv::putText(output, "reconstruction", {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(255, 255, 0), 1, cv::LINE_AA);
  cv::Mat row;
  cv::hconcat(std::vector<cv::Mat>{input, output}, row);
  return imageOf(row);
}

png::RgbImage tile(const std::vector<png::RgbImage>& pictures, int columns) {
  if (pictures.empty()) return {1, 1, {0, 0, 0}};
  int cw = 0, ch = 0;
  for (const auto& p : pictures) {
    cw = std::max(cw, p.width);
    ch = std::max(ch, p.height);
  }
  const int n = static_cast<int>(pictures.size());
  const int cols = std::max(1, std::min(columns, n));
  const int rows = (n + cols - 1) / cols;
  cv::Mat out(rows * (ch + 4), cols * (cw + 4), CV_8UC3, cv::Scalar(24, 24, 24));
  for (int i = 0; i < n; ++i) {
    const cv::Mat m = matOf(pictures[i]);
    m.copyTo(out(cv::Rect((i % cols) * (cw + 4), (i / cols) * (ch + 4), m.cols, m.rows)));
  }
  return imageOf(out);
}

}  // namespace reach::vision
