#include "reach/agent/pictures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "reach/common/atomic_file.h"
#include "reach/common/png.h"

namespace reach::agent {
namespace {

const cv::Scalar kBlack(0, 0, 0), kGrey(200, 200, 200), kWhite(255, 255, 255);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// A data rectangle mapped onto a pixel rectangle (y grows upward in data); log_y: y0 > 0 and
// the y axis is logarithmic.
struct Axes {
  cv::Rect area;
  double x0, x1, y0, y1;
  bool log_y = false;
  double yFraction(double y) const {
    if (!log_y) return (y - y0) / (y1 - y0);
    return (std::log10(std::max(y, y0)) - std::log10(y0)) / (std::log10(y1) - std::log10(y0));
  }
  cv::Point px(double x, double y) const {
    const double u = (x - x0) / (x1 - x0), v = yFraction(y);
    return {area.x + static_cast<int>(std::lround(u * area.width)),
            area.y + area.height - static_cast<int>(std::lround(v * area.height))};
  }
};

std::string label(double v) {
  char buf[32];
  if (std::fabs(v) >= 1000) {
    std::snprintf(buf, sizeof(buf), "%.0f", v);
  } else {
    std::snprintf(buf, sizeof(buf), "%g", std::round(v * 1000.0) / 1000.0);
  }
  return buf;
}

// A tick spacing of 1, 2 or 5 times a power of ten giving about `count` ticks.
double niceStep(double span, int count) {
  const double raw = span / std::max(count, 1);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10.0 * p;
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45,
          bool centred = false) {
  int base = 0;
  const cv::Size size = cv::getTextSize(s, kFont, scale, 1, &base);
  if (centred) at.x -= size.width / 2;
  cv::putText(img, s, at, kFont, scale, kBlack, 1, cv::LINE_AA);
}

// 1, 2 and 5 times the powers of ten inside a log axis; steps of ys on a linear one.
std::vector<double> yTicks(const Axes& a, double ys) {
  std::vector<double> ticks;
  if (!a.log_y) {
    for (double y = std::ceil(a.y0 / ys) * ys; y <= a.y1 + 1e-9; y += ys) ticks.push_back(y);
    return ticks;
  }
  for (double decade = std::pow(10.0, std::floor(std::log10(a.y0))); decade <= a.y1;
       decade *= 10.0) {
    for (double m : {1.0, 2.0, 5.0}) {
      const double y = m * decade;
      if (y >= a.y0 * (1 - 1e-9) && y <= a.y1 * (1 + 1e-9)) ticks.push_back(y);
    }
  }
  return ticks;
}

void drawAxes(cv::Mat& img, const Axes& a, const std::string& xlabel, const std::string& ylabel,
              const std::string& title) {
  cv::rectangle(img, a.area, kBlack, 1);
  const double xs = niceStep(a.x1 - a.x0, 6), ys = niceStep(a.y1 - a.y0, 5);
  for (double x = std::ceil(a.x0 / xs) * xs; x <= a.x1 + 1e-9; x += xs) {
    const cv::Point p = a.px(x, a.y0);
    cv::line(img, {p.x, a.area.y}, {p.x, p.y}, kGrey, 1);
    cv::line(img, p, {p.x, p.y + 5}, kBlack, 1);
    text(img, label(x), {p.x, p.y + 20}, 0.4, true);
  }
  for (double y : yTicks(a, ys)) {
    const cv::Point p = a.px(a.x0, y);
    cv::line(img, p, {a.area.x + a.area.width, p.y}, kGrey, 1);
    cv::line(img, {p.x - 5, p.y}, p, kBlack, 1);
    const std::string s = label(y);
    int base = 0;
    const int w = cv::getTextSize(s, kFont, 0.4, 1, &base).width;
    text(img, s, {p.x - 8 - w, p.y + 5}, 0.4);
  }
  cv::rectangle(img, a.area, kBlack, 1);
  text(img, xlabel, {a.area.x + a.area.width / 2, a.area.y + a.area.height + 42}, 0.5, true);
  // A vertical label: draw horizontally and rotate.
  int base = 0;
  const cv::Size ts = cv::getTextSize(ylabel, kFont, 0.5, 1, &base);
  cv::Mat strip(ts.height + 8, ts.width + 4, CV_8UC3, kWhite);
  cv::putText(strip, ylabel, {2, ts.height + 2}, kFont, 0.5, kBlack, 1, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(strip, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int x = std::max(0, a.area.x - 75);
  const int y =
      std::clamp(a.area.y + a.area.height / 2 - rotated.rows / 2, 0, img.rows - rotated.rows);
  if (x + rotated.cols <= img.cols) rotated.copyTo(img(cv::Rect(x, y, rotated.cols, rotated.rows)));
  text(img, title, {a.area.x + a.area.width / 2, a.area.y - 12}, 0.55, true);
}

cv::Vec3b colourOf(double fraction) {
  cv::Mat one(1, 1, CV_8UC1,
              cv::Scalar(static_cast<int>(std::lround(255.0 * std::clamp(fraction, 0.0, 1.0)))));
  cv::Mat rgb;
  cv::applyColorMap(one, rgb, cv::COLORMAP_VIRIDIS);
  return rgb.at<cv::Vec3b>(0, 0);
}

// The pictures are drawn in OpenCV's BGR order; PNG files hold RGB.
void writePng(const std::string& path, const cv::Mat& bgr) {
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  const std::size_t bytes = rgb.total() * rgb.elemSize();
  writeFileAtomically(path, png::encode(rgb.cols, rgb.rows, rgb.data, bytes));
}

void drawColourBar(cv::Mat& img, cv::Rect bar, double max_d) {
  for (int y = 0; y < bar.height; ++y) {
    const cv::Vec3b c = colourOf(1.0 - static_cast<double>(y) / (bar.height - 1));
    cv::line(img, {bar.x, bar.y + y}, {bar.x + bar.width - 1, bar.y + y}, cv::Scalar(c), 1);
  }
  cv::rectangle(img, bar, kBlack, 1);
  const double step = niceStep(max_d * 100.0, 5);
  for (double cm = 0.0; cm <= max_d * 100.0 + 1e-9; cm += step) {
    const int y = bar.y + bar.height - 1 -
                  static_cast<int>(std::lround(cm / (max_d * 100.0) * (bar.height - 1)));
    cv::line(img, {bar.x + bar.width, y}, {bar.x + bar.width + 5, y}, kBlack, 1);
    text(img, label(cm), {bar.x + bar.width + 8, y + 5}, 0.4);
  }
  text(img, "distance (cm)", {bar.x + bar.width / 2, bar.y - 12}, 0.45, true);
}

// The region of the targets and the base circle with a margin, square pixels.
Axes targetAxes(const std::vector<EpisodeOutcome>& outcomes,
                const std::optional<ExclusionCircle>& base) {
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  const auto cover = [&](double xl, double xh, double yl, double yh) {
    x0 = std::min(x0, xl);
    x1 = std::max(x1, xh);
    y0 = std::min(y0, yl);
    y1 = std::max(y1, yh);
  };
  for (const auto& o : outcomes) cover(o.target[0], o.target[0], o.target[1], o.target[1]);
  if (base)
    cover(base->x - base->radius, base->x + base->radius, base->y - base->radius,
          base->y + base->radius);
  if (x0 > x1) cover(-0.5, 0.5, -0.5, 0.5);  // nothing to show
  const double half = 0.5 * std::max({x1 - x0, y1 - y0, 0.1}) + 0.03;
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  return {cv::Rect(100, 60, 620, 620), cx - half, cx + half, cy - half, cy + half};
}

}  // namespace

void writeTargetsPicture(const std::string& path, const std::vector<EpisodeOutcome>& outcomes,
                         const std::string& title, const std::optional<ExclusionCircle>& base) {
  cv::Mat img(kTargetsPictureHeight, kTargetsPictureWidth, CV_8UC3, kWhite);
  const Axes a = targetAxes(outcomes, base);
  drawAxes(img, a, "x (m)", "y (m)", title);
  cv::Mat plot = img(a.area);
  if (base) {
    const cv::Point centre = a.px(base->x, base->y);
    const int radius = static_cast<int>(std::lround(base->radius / (a.x1 - a.x0) * a.area.width));
    cv::circle(plot, centre - a.area.tl(), radius, cv::Scalar(230, 230, 230), cv::FILLED,
               cv::LINE_AA);
    cv::circle(plot, centre - a.area.tl(), radius, kBlack, 1, cv::LINE_AA);
    text(img, "base", {centre.x, centre.y + 5}, 0.45, true);
  }
  double max_d = 0.0;
  for (const auto& o : outcomes) max_d = std::max(max_d, o.distance);
  // Colour scale: up to the worst distance, in whole centimetres, at least 2 cm.
  max_d = std::clamp(std::ceil(max_d * 100.0) / 100.0, 0.02, 0.5);
  // Worst last, so the bad targets are not hidden under good ones.
  std::vector<const EpisodeOutcome*> order;
  for (const auto& o : outcomes) order.push_back(&o);
  std::sort(order.begin(), order.end(), [](auto* l, auto* r) { return l->distance < r->distance; });
  for (const auto* o : order) {
    const cv::Point p = a.px(o->target[0], o->target[1]) - a.area.tl();
    cv::circle(plot, p, 5, cv::Scalar(colourOf(o->distance / max_d)), cv::FILLED, cv::LINE_AA);
    cv::circle(plot, p, 5, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  cv::rectangle(img, a.area, kBlack, 1);
  drawColourBar(img, cv::Rect(780, 90, 30, 560), max_d);
  writePng(path, img);
}

void writeLearningCurves(const std::string& path, const std::vector<MetricsRow>& rows,
                         const std::string& title) {
  cv::Mat img(kCurvesPictureHeight, kCurvesPictureWidth, CV_8UC3, kWhite);
  const double last = rows.empty() ? 1.0 : std::max<double>(1.0, rows.back().episode);
  // Threshold and distance on log axes: most of a run's progress (2 cm down to a few mm)
  // happens after the first few thousand episodes, where a linear axis is flat.
  double max_thr = 0.01, max_dist = 0.01, min_log = 1.0;
  for (const auto& r : rows) {
    max_thr = std::max(max_thr, r.threshold);
    max_dist = std::max(max_dist, r.rolling_distance);
    for (double v : {r.threshold, r.rolling_distance}) {
      if (v > 0) min_log = std::min(min_log, v);
    }
  }
  const double log_floor = std::pow(10.0, std::floor(std::log10(std::min(min_log, 0.005))));
  struct Panel {
    const char* ylabel;
    double bottom, top;
    bool log;
    double MetricsRow::*field;
    cv::Scalar colour;
  };
  const Panel panels[] = {{"success rate (rolling)", 0.0, 1.0, false, &MetricsRow::rolling_success,
                           cv::Scalar(60, 140, 30)},
                          {"threshold (m, log)", log_floor, max_thr * 1.25, true,
                           &MetricsRow::threshold, cv::Scalar(180, 90, 20)},
                          {"mean distance (m, rolling, log)", log_floor, max_dist * 1.25, true,
                           &MetricsRow::rolling_distance, cv::Scalar(30, 30, 200)}};
  for (int k = 0; k < 3; ++k) {
    const Axes a{cv::Rect(110, 50 + k * 285, 750, 215),
                 0.0,
                 last,
                 panels[k].bottom,
                 panels[k].top,
                 panels[k].log};
    drawAxes(img, a, k == 2 ? "episodes" : "", panels[k].ylabel, k == 0 ? title : "");
    std::vector<cv::Point> line;
    line.reserve(rows.size());
    for (const auto& r : rows)
      line.push_back(a.px(static_cast<double>(r.episode), r.*(panels[k].field)));
    if (line.size() >= 2) {
      cv::polylines(img, line, false, panels[k].colour, 2, cv::LINE_AA);
    } else if (line.size() == 1) {
      cv::circle(img, line[0], 3, panels[k].colour, cv::FILLED);
    }
  }
  writePng(path, img);
}

}  // namespace reach::agent
