#include "reach/agent/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "reach/agent/checkpoint.h"
#include "reach/agent/trainer.h"
#include "reach/agent/training_metrics.h"
#include "reach/nn/binary_io.h"

namespace fs = std::filesystem;

namespace reach::agent {
namespace {

// The paper prints three decimals: a difference below half the last digit is no difference.
constexpr double kPaperRounding = 0.0005;
constexpr double kSameThreshold = 1e-9;

std::string fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

std::string centimetres(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%gcm", std::round(metres * 1000.0) / 10.0);
  return buf;
}

template <typename T>
const T* atThreshold(const std::vector<std::pair<double, T>>& list, double threshold) {
  for (const auto& [t, v] : list) {
    if (std::abs(t - threshold) < kSameThreshold) return &v;
  }
  return nullptr;
}

const double* atThreshold(const std::map<double, double>& m, double threshold) {
  for (const auto& [t, v] : m) {
    if (std::abs(t - threshold) < kSameThreshold) return &v;
  }
  return nullptr;
}

// "seed7" -> 7; nullopt for any other name.
std::optional<std::uint64_t> seedOfDir(const std::string& name) {
  if (name.size() <= 4 || name.compare(0, 4, "seed") != 0) return std::nullopt;
  const std::string digits = name.substr(4);
  if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  return std::stoull(digits);
}

// Labels that eval.json carries (they describe the agent that was evaluated).
struct EvalFile {
  SeedRun run;
  std::string algorithm, joints, reward;
  bool her = false;
  std::int64_t episodes = 0;
};

EvalFile readEvalJson(const fs::path& path) {
  const nlohmann::json j = nlohmann::json::parse(nn::loadBytes(path.string()));
  EvalFile e;
  e.algorithm = j.at("algorithm").get<std::string>();
  e.joints = j.at("joints").get<std::string>();
  e.reward = j.at("reward").get<std::string>();
  e.her = j.at("her").get<bool>();
  e.episodes = j.at("training_episodes").get<std::int64_t>();
  e.run.mean_distance = j.at("mean_distance").get<double>();
  for (const auto& s : j.at("success")) {
    e.run.success.emplace_back(s.at("threshold").get<double>(), s.at("success_rate").get<double>());
  }
  if (j.contains("training_wall_time_s")) {
    e.run.wall_time_s = j.at("training_wall_time_s").get<double>();
  }
  return e;
}

// Runs evaluated before eval.json recorded the wall time: the last metrics row's.
std::optional<double> wallTimeFromMetrics(const fs::path& seed_dir) {
  const std::string csv = metricsCsvOf(seed_dir.string());
  if (!fs::exists(csv)) return std::nullopt;
  try {
    const auto rows = readMetricsCsv(csv);
    if (!rows.empty()) return rows.back().wall_time_s;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

// The configuration the run trained with (its checkpoint's copy).
ExperimentConfig savedConfig(const fs::path& seed_dir) {
  const auto dir = CheckpointDir::locate(seed_dir.string());
  if (!dir) throw std::runtime_error("no checkpoint with the run's config");
  const auto files = CheckpointDir(*dir).latest();
  if (!files) throw std::runtime_error("no complete checkpoint with the run's config");
  try {
    return parseExperimentConfig(nn::loadBytes(files->config));
  } catch (const std::invalid_argument&) {
    rethrowConfigErrorFrom(files->config);
  }
}

struct SeedDir {
  std::uint64_t seed;
  fs::path path;
};

std::vector<SeedDir> seedDirsOf(const fs::path& experiment_dir) {
  std::vector<SeedDir> out;
  for (const auto& e : fs::directory_iterator(experiment_dir)) {
    if (!e.is_directory()) continue;
    if (auto seed = seedOfDir(e.path().filename().string())) out.push_back({*seed, e.path()});
  }
  std::sort(out.begin(), out.end(),
            [](const SeedDir& a, const SeedDir& b) { return a.seed < b.seed; });
  return out;
}

void aggregate(ExperimentResult& e) {
  std::vector<double> d, wall;
  for (const auto& s : e.seeds) {
    d.push_back(s.mean_distance);
    if (s.wall_time_s) wall.push_back(*s.wall_time_s);
  }
  e.avg_distance = seedStat(d);
  if (!wall.empty()) e.wall_time_s = seedStat(wall);
  // Only the thresholds every seed measured, so each cell has n seeds.
  for (const auto& [threshold, unused] : e.seeds.front().success) {
    (void)unused;
    std::vector<double> rates;
    for (const auto& s : e.seeds) {
      if (const double* r = atThreshold(s.success, threshold)) rates.push_back(*r);
    }
    if (rates.size() == e.seeds.size()) e.success.emplace_back(threshold, seedStat(rates));
  }
}

// Reads one experiment's seed runs; the bad ones go to `problems`.
std::optional<ExperimentResult> collectExperiment(const fs::path& dir,
                                                  std::vector<RunProblem>& problems) {
  ExperimentResult e;
  e.experiment = dir.filename().string();
  e.name = e.experiment;
  bool labelled = false, configured = false;
  for (const auto& [seed, path] : seedDirsOf(dir)) {
    const fs::path json = path / "eval" / "eval.json";
    if (!fs::exists(json)) {
      problems.push_back({path.string(), "no eval/eval.json (not finished?)"});
      continue;
    }
    EvalFile f;
    try {
      f = readEvalJson(json);
    } catch (const std::exception& ex) {
      problems.push_back({path.string(), std::string("unreadable eval/eval.json: ") + ex.what()});
      continue;
    }
    f.run.seed = seed;
    if (!f.run.wall_time_s) f.run.wall_time_s = wallTimeFromMetrics(path);
    if (!labelled) {
      e.algorithm = f.algorithm;
      e.joints = f.joints;
      e.reward = f.reward;
      e.her = f.her;
      e.episodes = f.episodes;
      labelled = true;
    }
    if (!configured) {
      try {
        const ExperimentConfig c = savedConfig(path);
        e.name = c.name;
        e.paper = c.paper;
        configured = true;
      } catch (const std::exception& ex) {
        problems.push_back({path.string(), std::string("config: ") + ex.what() +
                                               " (eval.json used, no paper numbers from it)"});
      }
    }
    e.seeds.push_back(std::move(f.run));
  }
  if (e.seeds.empty()) return std::nullopt;
  aggregate(e);
  judge(e);
  return e;
}

// "mean ± std (n)", and the worst seed when there are several.
std::string ours(const SeedStat& s, bool higher_is_better) {
  std::string out = fixed(s.mean, 3);
  out.append(" ± ").append(fixed(s.std, 3)).append(" (").append(std::to_string(s.n)).append(")");
  if (s.n > 1) out.append(", worst ").append(fixed(higher_is_better ? s.min : s.max, 3));
  return out;
}

std::string duration(double seconds) {
  if (seconds < 120.0) return fixed(seconds, 0) + " s";
  if (seconds < 7200.0) return fixed(seconds / 60.0, 1) + " min";
  return fixed(seconds / 3600.0, 2) + " h";
}

// The thresholds of the table's columns: those the paper reports anywhere, or, when no run
// has paper numbers, those the runs measured.
std::vector<double> columnThresholds(const ReproductionReport& r) {
  std::vector<double> t;
  auto add = [&](double v) {
    if (std::none_of(t.begin(), t.end(),
                     [&](double x) { return std::abs(x - v) < kSameThreshold; })) {
      t.push_back(v);
    }
  };
  for (const auto& e : r.experiments) {
    if (e.paper) {
      for (const auto& [threshold, rate] : e.paper->success) add(threshold);
    }
  }
  if (t.empty()) {
    for (const auto& e : r.experiments) {
      for (const auto& [threshold, stat] : e.success) add(threshold);
    }
  }
  std::sort(t.begin(), t.end(), std::greater<>());
  return t;
}

// ", "-joined, after a separator.
std::string listed(const char* separator, const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out.append(i ? ", " : separator).append(items[i]);
  return out;
}

std::string verdictCell(const ExperimentResult& e) {
  std::string out = verdictName(e.verdict);
  if (e.verdict == Verdict::kBelow) out.append(listed(": ", e.below));
  if (!e.short_seeds.empty()) out.append(listed("; seeds short of the bar: ", e.short_seeds));
  if (!e.at_ceiling.empty()) out.append(listed("; judged at ", e.at_ceiling));
  if (e.verdict == Verdict::kNoPaperNumbers && e.paper && !e.paper->note.empty()) {
    out.append(" (paper: ").append(e.paper->note).append(")");
  }
  return out;
}

std::string row(const ExperimentResult& e, const std::vector<double>& columns) {
  // A pointer, not a copied optional: GCC 12 warns falsely (-Wmaybe-uninitialized) on that.
  const double* paper_d = e.paper && e.paper->avg_distance ? &*e.paper->avg_distance : nullptr;
  std::string r;
  r.append("| ").append(e.name).append(" | ").append(e.algorithm).append(" | ").append(e.joints);
  r.append(" | ").append(e.reward).append(" | ").append(e.her ? "yes" : "no").append(" | ");
  r.append(ours(e.avg_distance, false)).append(" / ").append(paper_d ? fixed(*paper_d, 3) : "-");
  for (double t : columns) {
    const SeedStat* s = atThreshold(e.success, t);
    const double* p = e.paper ? atThreshold(e.paper->success, t) : nullptr;
    r.append(" | ").append(s ? ours(*s, true) : "-").append(" / ").append(p ? fixed(*p, 3) : "-");
  }
  r.append(" | ").append(std::to_string(e.episodes)).append(" | ");
  r.append(e.wall_time_s ? duration(e.wall_time_s->mean) : "-");
  r.append(" | ").append(verdictCell(e)).append(" |\n");
  return r;
}

}  // namespace

SeedStat seedStat(const std::vector<double>& values) {
  SeedStat s;
  s.n = static_cast<int>(values.size());
  if (values.empty()) return s;
  double sum = 0.0;
  for (double v : values) sum += v;
  s.mean = sum / s.n;
  s.min = *std::min_element(values.begin(), values.end());
  s.max = *std::max_element(values.begin(), values.end());
  if (s.n < 2) return s;
  double ss = 0.0;
  for (double v : values) ss += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(ss / (s.n - 1));
  return s;
}

const char* verdictName(Verdict v) {
  switch (v) {
    case Verdict::kBeats:
      return "beats";
    case Verdict::kMatches:
      return "matches";
    case Verdict::kBelow:
      return "below";
    case Verdict::kNoPaperNumbers:
      return "no paper numbers";
  }
  return "?";
}

namespace {

// One number of the paper's row, judged: bar and ours, larger-is-better for rates.
struct Column {
  std::string name;
  double paper = 0.0, bar = 0.0;
  bool higher_is_better = true;
  const SeedStat* ours = nullptr;
  double paper_threshold = 0.0;  // for a rate
};

// How much worse than the bar a value is (negative: better).
double shortfall(const Column& c, double value) {
  return c.higher_is_better ? c.bar - value : value - c.bar;
}

void judgeColumn(const Column& c, const std::vector<SeedRun>& seeds, ExperimentResult& e) {
  if (c.bar != c.paper) {
    e.at_ceiling.push_back(c.name + ": the scene's ceiling " + fixed(c.bar, 3) + " (paper " +
                           fixed(c.paper, 3) + ")");
  }
  if (shortfall(c, c.ours->mean) > std::max(c.ours->std, kPaperRounding)) e.below.push_back(c.name);
  const double worst = c.higher_is_better ? c.ours->min : c.ours->max;
  if (shortfall(c, worst) <= kPaperRounding) return;
  // The worst seed by name, as the row shows its value.
  std::uint64_t seed = 0;
  for (const SeedRun& s : seeds) {
    const double* v =
        c.name == "avg d" ? &s.mean_distance : atThreshold(s.success, c.paper_threshold);
    if (v && *v == worst) seed = s.seed;
  }
  e.short_seeds.push_back(c.name + ": seed " + std::to_string(seed) + " " + fixed(worst, 3) +
                          (c.higher_is_better ? " < " : " > ") + fixed(c.bar, 3));
}

}  // namespace

void judge(ExperimentResult& e) {
  e.below.clear();
  e.short_seeds.clear();
  e.at_ceiling.clear();
  std::vector<Column> columns;
  if (e.paper && e.paper->avg_distance) {
    const double p = *e.paper->avg_distance;
    const double c = e.paper->ceiling_avg_distance.value_or(p);
    columns.push_back({"avg d", p, std::max(p, c), false, &e.avg_distance, 0.0});
  }
  if (e.paper) {
    // Largest threshold first, as the table's columns.
    for (auto it = e.paper->success.rbegin(); it != e.paper->success.rend(); ++it) {
      const auto& [threshold, rate] = *it;
      const SeedStat* s = atThreshold(e.success, threshold);
      if (!s) {
        e.below.push_back(centimetres(threshold) + " not measured");
        continue;
      }
      const double* ceiling = atThreshold(e.paper->ceiling_success, threshold);
      columns.push_back({centimetres(threshold), rate, ceiling ? std::min(rate, *ceiling) : rate,
                         true, s, threshold});
    }
  }
  for (const Column& c : columns) judgeColumn(c, e.seeds, e);
  if (columns.empty() && e.below.empty()) {
    e.verdict = Verdict::kNoPaperNumbers;
  } else if (!e.below.empty()) {
    e.verdict = Verdict::kBelow;
  } else {
    e.verdict = e.short_seeds.empty() ? Verdict::kBeats : Verdict::kMatches;
  }
}

ReproductionReport collectRuns(const std::string& runs_dir) {
  if (!fs::is_directory(runs_dir)) throw std::runtime_error("report: no directory " + runs_dir);
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(runs_dir)) {
    if (e.is_directory()) dirs.push_back(e.path());
  }
  std::sort(dirs.begin(), dirs.end());
  ReproductionReport r;
  for (const auto& d : dirs) {
    if (auto e = collectExperiment(d, r.problems)) r.experiments.push_back(std::move(*e));
  }
  return r;
}

std::string reproductionMarkdown(const ReproductionReport& r) {
  const std::vector<double> columns = columnThresholds(r);
  std::size_t runs = 0;
  for (const auto& e : r.experiments) runs += e.seeds.size();
  std::string md = "# Reproduction of the paper's results table\n\n";
  md.append(std::to_string(r.experiments.size()) + " experiments, " + std::to_string(runs) +
            " seed runs. Each cell: ours mean ± std over the seeds (number of seeds), the worst "
            "seed / the paper's value (- where the paper gives none). Each number's bar is the "
            "paper's, or the scene's measured ceiling where the paper's lies beyond it (named in "
            "the verdict). Verdict: *beats* when every seed meets every bar (equal at three "
            "decimals counts), *matches* when some seed does not but no mean is worse than a "
            "bar by more than one std (or 0.0005), else *below* with the numbers that are. "
            "Train time: mean over seeds.\n\n");
  std::string header = "| experiment | algo | joints | reward | HER | avg d (m) |";
  std::string rule = "|---|---|---|---|---|---|";
  for (double t : columns) {
    header.append(" ").append(centimetres(t)).append(" |");
    rule.append("---|");
  }
  md.append(header).append(" episodes | train time | verdict |\n");
  md.append(rule).append("---|---|---|\n");
  for (const auto& e : r.experiments) md.append(row(e, columns));
  if (!r.problems.empty()) {
    md.append("\n## Runs left out or incomplete\n\n");
    for (const auto& p : r.problems)
      md.append("- `").append(p.dir).append("`: ").append(p.what).append("\n");
  }
  return md;
}

}  // namespace reach::agent
