#pragma once
// `reach-agent report`: the reproduction of the paper's results table. Collects the finished
// runs under RUNS/<experiment>/seed<N>/ (eval/eval.json and the config the run saved in its
// checkpoint), aggregates each experiment over its seeds and sets the paper's numbers beside.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "reach/agent/experiment_config.h"

namespace reach::agent {

// Mean and standard deviation over seeds. The std is the sample std (n - 1): the seeds are a
// sample of the training runs the code can produce; 0 for a single seed.
struct SeedStat {
  double mean = 0.0, std = 0.0;
  double min = 0.0, max = 0.0;  // the worst seed is min for a rate, max for a distance
  int n = 0;
};
SeedStat seedStat(const std::vector<double>& values);

// One seed's final evaluation.
struct SeedRun {
  std::uint64_t seed = 0;
  double mean_distance = 0.0;
  std::vector<std::pair<double, double>> success;  // (threshold m, rate) as eval.json lists
  std::optional<double> wall_time_s;               // training wall time
};

enum class Verdict { kBeats, kMatches, kBelow, kNoPaperNumbers };

struct ExperimentResult {
  std::string experiment;  // the directory name under RUNS
  std::string name, algorithm, joints, reward;
  bool her = false;
  std::int64_t episodes = 0;
  std::optional<PaperResult> paper;
  std::vector<SeedRun> seeds;  // in seed order
  SeedStat avg_distance;
  std::vector<std::pair<double, SeedStat>> success;  // thresholds every seed measured
  std::optional<SeedStat> wall_time_s;               // over the seeds that recorded it
  Verdict verdict = Verdict::kNoPaperNumbers;
  std::vector<std::string> below;  // the paper's numbers the mean falls short of ("avg d", "5cm")
  // The columns where some seed falls short of its bar, with the worst seed:
  // "5cm: seed 1 0.500 < 0.550".
  std::vector<std::string> short_seeds;
  // The columns judged against the scene's measured ceiling instead of the paper's number,
  // which lies beyond it: "15cm: the scene's ceiling 0.974 (paper 0.985)".
  std::vector<std::string> at_ceiling;
};

// A run directory that could not be used (no eval.json yet, a corrupt one, a bad config).
struct RunProblem {
  std::string dir;
  std::string what;
};

struct ReproductionReport {
  std::vector<ExperimentResult> experiments;  // by directory name
  std::vector<RunProblem> problems;
};

// Only the numbers the paper reports are compared, each against its bar: the paper's number,
// or the scene's measured ceiling where the paper's lies beyond it. *beats*: every seed meets
// every bar (equal to it at the paper's three decimals counts). *matches*: some seed does not,
// but no mean is worse than a bar by more than one std over the seeds (or 0.0005). *below*:
// otherwise, naming the numbers.
void judge(ExperimentResult& e);

// Throws only when runs_dir is not a directory; bad runs become problems.
ReproductionReport collectRuns(const std::string& runs_dir);

// The paper's table with, per cell, "ours mean ± std (n) / paper", the training wall time and
// the verdict, then the problems.
std::string reproductionMarkdown(const ReproductionReport& report);

const char* verdictName(Verdict v);

}  // namespace reach::agent
