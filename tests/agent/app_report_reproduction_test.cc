// `reach-agent report`: the paper blocks of the shipped experiments, and the aggregation of
// hand-written runs into means, stds and verdicts.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "reach/agent/checkpoint.h"
#include "reach/agent/experiment_config.h"
#include "reach/agent/report.h"
#include "reach/agent/trainer.h"
#include "reach/agent/training_metrics.h"
#include "reach/common/atomic_file.h"
#include "scratch_dir.h"

namespace reach::agent {
namespace {

namespace fs = std::filesystem;

ExperimentConfig shipped(const std::string& name) {
  return loadExperimentConfig(std::string(REACH_EXPERIMENTS_DIR) + "/" + name + ".yaml");
}

double paperRate(const ExperimentConfig& c, double threshold) {
  for (const auto& [t, r] : c.paper->success) {
    if (std::abs(t - threshold) < 1e-9) return r;
  }
  ADD_FAILURE() << "no paper rate at " << threshold;
  return -1.0;
}

TEST(PaperBlock, EveryShippedExperimentHasOne) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(REACH_EXPERIMENTS_DIR)) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    const ExperimentConfig c = loadExperimentConfig(e.path().string());
    ASSERT_TRUE(c.paper.has_value());
    EXPECT_FALSE(c.paper->note.empty());
    if (c.name.rfind("ddpg", 0) == 0 || c.observation.fromCamera()) {
      // The paper describes the custom DDPG and its latent and pixel agents only in words.
      EXPECT_FALSE(c.paper->avg_distance.has_value());
      EXPECT_TRUE(c.paper->success.empty());
    } else {
      ASSERT_TRUE(c.paper->avg_distance.has_value());
      EXPECT_GT(*c.paper->avg_distance, 0.0);
      EXPECT_EQ(c.paper->success.size(), 4u);
    }
    ++files;
  }
  EXPECT_EQ(files, 23);
}

TEST(PaperBlock, HoldsTheFactsNumbers) {
  const ExperimentConfig her = shipped("td3_a1_dense_her");
  EXPECT_DOUBLE_EQ(*her.paper->avg_distance, 0.052);
  EXPECT_DOUBLE_EQ(paperRate(her, 0.20), 0.998);
  EXPECT_DOUBLE_EQ(paperRate(her, 0.05), 0.658);
  const ExperimentConfig custom = shipped("td3_custom_eval_schedule");
  EXPECT_DOUBLE_EQ(*custom.paper->avg_distance, 0.057);
  EXPECT_DOUBLE_EQ(paperRate(custom, 0.15), 0.979);
  EXPECT_DOUBLE_EQ(paperRate(custom, 0.05), 0.498);
  const ExperimentConfig six = shipped("td3_a3_dense_her");
  EXPECT_DOUBLE_EQ(paperRate(six, 0.07), 0.806);
  EXPECT_DOUBLE_EQ(paperRate(six, 0.03), 0.534);
  // default.yaml aims at the paper's best row.
  EXPECT_EQ(shipped("default").paper->success, shipped("sac_a3_sparse_her").paper->success);
}

TEST(PaperBlock, IsValidated) {
  const std::string base = "name: x\nepisodes: 10\n";
  EXPECT_FALSE(parseExperimentConfig(base).paper.has_value());
  const ExperimentConfig ok =
      parseExperimentConfig(base + "paper: {avg_distance: 0.05, success: {0.10: 0.9}, note: hi}",
                            {"paper.avg_distance=0.04"});
  EXPECT_DOUBLE_EQ(*ok.paper->avg_distance, 0.04);
  EXPECT_EQ(ok.paper->note, "hi");
  auto fails = [&](const std::string& paper, const std::string& what) {
    try {
      parseExperimentConfig(base + paper);
      ADD_FAILURE() << "accepted: " << paper;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  fails("paper: {avg_d: 0.05}", "paper.avg_d: unknown key");
  fails("paper: {avg_distance: -0.1}", "paper.avg_distance");
  fails("paper: {success: {0.10: 1.2}}", "in [0, 1]");
  fails("paper: {success: {0.04: 0.5}}", "not one of evaluation.thresholds");
  fails("paper: {success: [0.5]}", "expected a mapping");
  // The scene's measured ceiling, checked like the paper's numbers.
  const ExperimentConfig c = parseExperimentConfig(
      base +
      "paper: {success: {0.15: 0.985}, ceiling: {avg_distance: 0.02, success: {0.15: 0.974}}}");
  EXPECT_DOUBLE_EQ(c.paper->ceiling_success.at(0.15), 0.974);
  EXPECT_DOUBLE_EQ(*c.paper->ceiling_avg_distance, 0.02);
  fails("paper: {ceiling: {success: {0.15: 2}}}", "paper.ceiling.success.0.15");
  fails("paper: {ceiling: {at: 1}}", "paper.ceiling.at: unknown key");
}

using Rates = std::vector<std::pair<double, double>>;

void writeEvalJson(const fs::path& seed_dir, double d, const Rates& rates,
                   std::optional<double> wall) {
  nlohmann::json j;
  j["algorithm"] = "TD3";
  j["joints"] = "1-3";
  j["reward"] = "dense";
  j["her"] = false;
  j["training_episodes"] = 100;
  j["mean_distance"] = d;
  j["success"] = nlohmann::json::array();
  for (const auto& [t, r] : rates) j["success"].push_back({{"threshold", t}, {"success_rate", r}});
  if (wall) j["training_wall_time_s"] = *wall;
  fs::create_directories(seed_dir / "eval");
  writeFileAtomically(seed_dir / "eval" / "eval.json", j.dump(2));
}

// The config copy a run leaves in its checkpoint.
void writeConfig(const fs::path& seed_dir, const std::string& yaml) {
  CheckpointDir(checkpointDirOf(seed_dir.string()))
      .write(
          100, 0, [](const std::string& path) { writeFileAtomically(path, "agent"); }, "state",
          yaml);
}

std::string experimentYaml(const std::string& name, const std::string& paper) {
  return "name: " + name + "\nalgorithm: td3\nreward: dense\naction_space: A1\n" +
         "episodes: 100\npaper: " + paper + "\n";
}

const ExperimentResult& find(const ReproductionReport& r, const std::string& experiment) {
  for (const auto& e : r.experiments) {
    if (e.experiment == experiment) return e;
  }
  throw std::runtime_error("no experiment " + experiment);
}

const SeedStat& successAt(const ExperimentResult& e, double threshold) {
  for (const auto& [t, s] : e.success) {
    if (std::abs(t - threshold) < 1e-9) return s;
  }
  throw std::runtime_error("no success at threshold");
}

class ReproductionRuns : public ::testing::Test {
 protected:
  void SetUp() override {
    runs_ = test::scratchDir("runs");
    const double d_a[] = {0.05, 0.06, 0.07}, r20_a[] = {1.0, 0.99, 0.98}, r5_a[] = {0.5, 0.6, 0.7};
    const double d_b[] = {0.04, 0.05, 0.09}, r10_b[] = {0.95, 0.9, 0.94}, r5_b[] = {0.5, 0.6, 0.4};
    for (int s = 0; s < 3; ++s) {
      const fs::path a = runs_ / "exp_a" / ("seed" + std::to_string(s + 1));
      writeEvalJson(a, d_a[s], {{0.20, r20_a[s]}, {0.10, 0.9}, {0.05, r5_a[s]}}, 100.0 + 10 * s);
      writeConfig(
          a, experimentYaml("td3_a", "{avg_distance: 0.07, success: {0.20: 0.98, 0.05: 0.55}}"));
      // Seeds 1, 2 and 10 sort numerically, not as text.
      const fs::path b = runs_ / "exp_b" / ("seed" + std::to_string(s == 2 ? 10 : s + 1));
      writeEvalJson(b, d_b[s], {{0.20, 1.0}, {0.10, r10_b[s]}, {0.05, r5_b[s]}}, std::nullopt);
      writeConfig(
          b, experimentYaml("td3_b", "{avg_distance: 0.05, success: {0.10: 0.90, 0.05: 0.80}}"));
      // No wall time in eval.json: the metrics CSV's last row gives it.
      MetricsCsv csv(metricsCsvOf(b.string()), std::nullopt);
      csv.append({100, 100, 10, 0.2, 0.5, 0.1, 280.0 + 20 * s});
    }
  }
  fs::path runs_;
};

TEST_F(ReproductionRuns, AggregatesMeansAndStdsOverSeeds) {
  const ReproductionReport r = collectRuns(runs_.string());
  EXPECT_TRUE(r.problems.empty());
  ASSERT_EQ(r.experiments.size(), 2u);
  const ExperimentResult& a = find(r, "exp_a");
  EXPECT_EQ(a.name, "td3_a");
  EXPECT_EQ(a.avg_distance.n, 3);
  EXPECT_NEAR(a.avg_distance.mean, 0.06, 1e-12);
  EXPECT_NEAR(a.avg_distance.std, 0.01, 1e-12);  // sample std, n - 1
  EXPECT_NEAR(successAt(a, 0.20).mean, 0.99, 1e-12);
  EXPECT_NEAR(successAt(a, 0.20).std, 0.01, 1e-12);
  EXPECT_NEAR(successAt(a, 0.05).mean, 0.6, 1e-12);
  EXPECT_NEAR(successAt(a, 0.05).std, 0.1, 1e-12);
  EXPECT_NEAR(successAt(a, 0.10).std, 0.0, 1e-12);
  ASSERT_TRUE(a.wall_time_s.has_value());
  EXPECT_NEAR(a.wall_time_s->mean, 110.0, 1e-9);

  const ExperimentResult& b = find(r, "exp_b");
  ASSERT_EQ(b.seeds.size(), 3u);
  EXPECT_EQ(b.seeds.back().seed, 10u);
  EXPECT_NEAR(b.avg_distance.mean, 0.06, 1e-12);
  EXPECT_NEAR(b.avg_distance.std, std::sqrt((4e-4 + 1e-4 + 9e-4) / 2.0), 1e-12);
  EXPECT_NEAR(successAt(b, 0.10).mean, 0.93, 1e-12);
  EXPECT_NEAR(successAt(b, 0.05).mean, 0.5, 1e-12);
  ASSERT_TRUE(b.wall_time_s.has_value());
  EXPECT_NEAR(b.wall_time_s->mean, 300.0, 1e-9);
}

TEST_F(ReproductionRuns, JudgesAgainstThePaper) {
  const ReproductionReport r = collectRuns(runs_.string());
  // a: every mean beats the paper (0.06 < 0.07, 0.99 > 0.98, 0.6 > 0.55), but seed 1's 5 cm
  // (0.5) does not: a poor seed may not hide behind the mean.
  const ExperimentResult& a = find(r, "exp_a");
  EXPECT_EQ(a.verdict, Verdict::kMatches);
  EXPECT_EQ(a.short_seeds, std::vector<std::string>{"5cm: seed 1 0.500 < 0.550"});
  // b: avg d 0.01 worse but within its std (0.026); 5 cm 0.3 worse, std 0.1.
  const ExperimentResult& b = find(r, "exp_b");
  EXPECT_EQ(b.verdict, Verdict::kBelow);
  EXPECT_EQ(b.below, std::vector<std::string>{"5cm"});
  EXPECT_EQ(b.short_seeds, (std::vector<std::string>{"avg d: seed 10 0.090 > 0.050",
                                                     "5cm: seed 10 0.400 < 0.800"}));

  ExperimentResult m = b;
  m.paper->success[0.05] = 0.55;  // 0.05 worse, within std 0.1
  judge(m);
  EXPECT_EQ(m.verdict, Verdict::kMatches);
  // Every seed at least the paper: 0.09 >= each d, 0.90 <= each 10 cm, 0.40 <= each 5 cm; a
  // seed equal at three decimals (0.9 against 0.9004) counts.
  m.paper = PaperResult{0.09, {{0.10, 0.9004}, {0.05, 0.40}}, "", std::nullopt, {}};
  judge(m);
  EXPECT_EQ(m.verdict, Verdict::kBeats);
  EXPECT_TRUE(m.short_seeds.empty());
  // The paper's 10 cm lies beyond the scene's ceiling: the ceiling is the bar, and named.
  m.paper->success[0.10] = 0.95;
  judge(m);
  EXPECT_EQ(m.verdict, Verdict::kMatches);
  m.paper->ceiling_success[0.10] = 0.90;
  judge(m);
  EXPECT_EQ(m.verdict, Verdict::kBeats);
  EXPECT_EQ(m.at_ceiling,
            std::vector<std::string>{"10cm: the scene's ceiling 0.900 (paper 0.950)"});
  // A ceiling above the paper's number changes nothing.
  m.paper->ceiling_success[0.10] = 0.99;
  m.paper->success[0.10] = 0.90;
  judge(m);
  EXPECT_TRUE(m.at_ceiling.empty());
  m.paper->success[0.07] = 0.5;  // a threshold the runs did not measure
  judge(m);
  EXPECT_EQ(m.below, std::vector<std::string>{"7cm not measured"});
  m.paper = PaperResult{std::nullopt, {}, "words only", std::nullopt, {}};
  judge(m);
  EXPECT_EQ(m.verdict, Verdict::kNoPaperNumbers);
}

TEST_F(ReproductionRuns, WritesThePaperTable) {
  const std::string md = reproductionMarkdown(collectRuns(runs_.string()));
  EXPECT_NE(
      md.find("| experiment | algo | joints | reward | HER | avg d (m) | 20cm | 10cm | 5cm |"),
      std::string::npos)
      << md;
  // Each cell's worst seed (the largest distance, the smallest rate) beside mean ± std.
  EXPECT_NE(md.find("| td3_a | TD3 | 1-3 | dense | no | 0.060 ± 0.010 (3), worst 0.070 / 0.070 | "
                    "0.990 ± 0.010 (3), worst 0.980 / 0.980 | 0.900 ± 0.000 (3), worst 0.900 / - | "
                    "0.600 ± 0.100 (3), worst 0.500 / 0.550 | 100 | 110 s | "
                    "matches; seeds short of the bar: 5cm: seed 1 0.500 < 0.550 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| 100 | 5.0 min | below: 5cm; seeds short of the bar: avg d: seed 10 0.090 > "
                    "0.050, 5cm: seed 10 0.400 < 0.800 |"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("left out"), std::string::npos);
}

TEST_F(ReproductionRuns, ReportsBadRunsWithoutFailing) {
  fs::create_directories(runs_ / "exp_a" / "seed4");  // started, never evaluated
  const fs::path corrupt = runs_ / "exp_a" / "seed5";
  fs::create_directories(corrupt / "eval");
  writeFileAtomically(corrupt / "eval" / "eval.json", "{\"mean_distance\": 0.0");
  const fs::path no_config = runs_ / "exp_c" / "seed1";
  writeEvalJson(no_config, 0.03, {{0.05, 0.9}}, 5.0);
  fs::create_directories(runs_ / "not_a_run");  // no seed directories: ignored

  const ReproductionReport r = collectRuns(runs_.string());
  ASSERT_EQ(r.experiments.size(), 3u);
  EXPECT_EQ(find(r, "exp_a").avg_distance.n, 3);
  EXPECT_NEAR(find(r, "exp_a").avg_distance.mean, 0.06, 1e-12);
  const ExperimentResult& c = find(r, "exp_c");
  EXPECT_EQ(c.name, "exp_c");
  EXPECT_FALSE(c.paper.has_value());
  EXPECT_EQ(c.verdict, Verdict::kNoPaperNumbers);
  ASSERT_EQ(r.problems.size(), 3u);
  auto problemOf = [&](const fs::path& dir) {
    for (const auto& p : r.problems) {
      if (p.dir == dir.string()) return p.what;
    }
    return std::string("(none)");
  };
  EXPECT_NE(problemOf(runs_ / "exp_a" / "seed4").find("no eval/eval.json"), std::string::npos);
  EXPECT_NE(problemOf(corrupt).find("unreadable eval/eval.json"), std::string::npos);
  EXPECT_NE(problemOf(no_config).find("config:"), std::string::npos);
  const std::string md = reproductionMarkdown(r);
  EXPECT_NE(md.find("## Runs left out or incomplete"), std::string::npos);
  EXPECT_NE(md.find((runs_ / "exp_a" / "seed5").string()), std::string::npos);
}

TEST(CollectRuns, MissingRunsDirectoryThrows) {
  EXPECT_THROW(collectRuns((test::scratchDir("none") / "absent").string()), std::runtime_error);
  EXPECT_TRUE(collectRuns(test::scratchDir("empty").string()).experiments.empty());
}

}  // namespace
}  // namespace reach::agent
