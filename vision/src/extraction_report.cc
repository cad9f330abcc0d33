#include "reach/vision/extraction_report.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace reach::vision {

ErrorStats errorStats(std::vector<double> e) {
  ErrorStats s;
  if (e.empty()) return s;
  std::sort(e.begin(), e.end());
  double sum = 0;
  for (double v : e) sum += v;
  s.mean = sum / static_cast<double>(e.size());
  // Nearest-rank percentile: the smallest error that 95 % of the frames do not exceed.
  const auto rank = static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(e.size())));
  s.p95 = e[std::max<std::size_t>(rank, 1) - 1];
  s.max = e.back();
  return s;
}

ExtractionReport evaluateExtractor(TargetExtractor& extractor, const Dataset& data,
                                   std::size_t limit) {
  ExtractionReport r;
  r.extractor = extractor.name();
  r.data = data.dir();
  const std::size_t n = limit ? std::min(limit, data.size()) : data.size();
  std::vector<double> ex, ey, exy;
  double seconds = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Frame frame = data.frame(i);
    if (const std::optional<Frame> empty = data.emptyFrame(i))
      extractor.setEpisodeBackground(*empty);
    const auto t0 = std::chrono::steady_clock::now();
    FrameResult fr;
    fr.index = i;
    fr.extraction = extractor.extract(frame);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++r.by_status[static_cast<int>(fr.extraction.status)];
    if (fr.extraction.found()) {
      const FrameLabel& l = data.labels()[i];
      fr.error = fr.extraction.position.head<2>() - l.target.head<2>();
      ex.push_back(std::abs(fr.error.x()));
      ey.push_back(std::abs(fr.error.y()));
      exy.push_back(fr.error.norm());
      r.bias += fr.error;
      ++r.found;
    }
    r.results.push_back(std::move(fr));
  }
  r.frames = static_cast<int>(n);
  if (r.found) r.bias /= r.found;
  r.x = errorStats(ex);
  r.y = errorStats(ey);
  r.xy = errorStats(exy);
  r.microseconds_per_frame = n ? 1e6 * seconds / static_cast<double>(n) : 0.0;
  return r;
}

std::string ExtractionReport::json() const {
  const auto stats = [](const ErrorStats& s) {
    return nlohmann::json{{"mean_m", s.mean}, {"p95_m", s.p95}, {"max_m", s.max}};
  };
  nlohmann::json declined;
  for (int s = 1; s < static_cast<int>(by_status.size()); ++s) {
    declined[statusName(static_cast<ExtractionStatus>(s))] = by_status[s];
  }
  const nlohmann::json j = {{"extractor", extractor},
                            {"data", data},
                            {"frames", frames},
                            {"found", found},
                            {"declined_share", declinedShare()},
                            {"declined", declined},
                            {"error_x", stats(x)},
                            {"error_y", stats(y)},
                            {"error_xy", stats(xy)},
                            {"bias_m", {bias.x(), bias.y()}},
                            {"microseconds_per_frame", microseconds_per_frame}};
  return j.dump(2) + "\n";
}

std::string ExtractionReport::csv(const Dataset& data) const {
  std::string out =
      "frame,status,x,y,z,true_x,true_y,true_z,error_m,visible,true_visible,uncertainty_m,lying\n";
  char buf[320];
  for (const FrameResult& fr : results) {
    const Extraction& e = fr.extraction;
    const FrameLabel& l = data.labels()[fr.index];
    std::snprintf(buf, sizeof buf, "%zu,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f,%.4f,%.6f,%d\n",
                  fr.index, statusName(e.status), e.position.x(), e.position.y(), e.position.z(),
                  l.target.x(), l.target.y(), l.target.z(), e.found() ? fr.error.norm() : -1.0,
                  e.visible_fraction, l.visible_fraction, e.uncertainty, e.lying ? 1 : 0);
    out += buf;
  }
  return out;
}

std::string ExtractionReport::markdownRow() const {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "| %s | %d | %.3f | %.2f / %.2f / %.2f | %.2f / %.2f / %.2f | %.0f |",
                extractor.c_str(), frames, declinedShare(), 1e3 * x.mean, 1e3 * x.p95, 1e3 * x.max,
                1e3 * y.mean, 1e3 * y.p95, 1e3 * y.max, microseconds_per_frame);
  return buf;
}

}  // namespace reach::vision
