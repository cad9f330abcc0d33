#include "reach/agent/progress.h"

#include <algorithm>
#include <cmath>

namespace reach::agent {
namespace {

std::string duration(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600) {
    std::snprintf(buf, sizeof(buf), "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%02ld:%02ld", t / 60, t % 60);
  }
  return buf;
}

}  // namespace

ProgressDisplay::ProgressDisplay(std::FILE* out, bool interactive,
                                 std::chrono::milliseconds log_interval)
    : out_(out),
      interactive_(interactive),
      interval_(interactive ? std::chrono::milliseconds(100) : log_interval),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

std::string ProgressDisplay::render(const ProgressInfo& info, double elapsed_s,
                                    int bar_width) const {
  const double done =
      info.total_episodes > 0
          ? std::clamp(static_cast<double>(info.episodes) / info.total_episodes, 0.0, 1.0)
          : 0.0;
  const double new_eps =
      static_cast<double>(info.episodes - std::max<std::int64_t>(start_episodes_, 0));
  const double rate = elapsed_s > 0 ? new_eps / elapsed_s : 0.0;
  const double eta = rate > 0 ? (info.total_episodes - info.episodes) / rate : NAN;
  std::string bar;
  if (bar_width > 0) {
    const int full = static_cast<int>(done * bar_width);
    bar.append("[").append(full, '#').append(bar_width - full, '.').append("] ");
  }
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "%s%lld/%lld ep (%3.0f%%) %.0f ep/s ETA %s | stage %d/%d thr %.3f m | "
                "success %.2f | dist %.4f m",
                bar.c_str(), static_cast<long long>(info.episodes),
                static_cast<long long>(info.total_episodes), 100.0 * done, rate,
                duration(eta).c_str(), info.stage + 1, info.stages, info.threshold,
                info.rolling_success, info.rolling_distance);
  return buf;
}

void ProgressDisplay::draw(const ProgressInfo& info, std::chrono::steady_clock::time_point now) {
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (interactive_) {
    std::fprintf(out_, "\r\033[2K%s", render(info, elapsed, 24).c_str());
  } else {
    std::fprintf(out_, "%s\n", render(info, elapsed, 0).c_str());
  }
  std::fflush(out_);
  last_draw_ = now;
  drawn_ = true;
}

void ProgressDisplay::update(const ProgressInfo& info) {
  if (start_episodes_ < 0) start_episodes_ = info.episodes;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ >= interval_) draw(info, now);
}

void ProgressDisplay::finish(const ProgressInfo& info) {
  if (start_episodes_ < 0) start_episodes_ = info.episodes;
  draw(info, std::chrono::steady_clock::now());
  if (interactive_) std::fprintf(out_, "\n");
  std::fflush(out_);
}

}  // namespace reach::agent
