// Reports: metrics CSV, evaluation arithmetic on known distances, JSON and Markdown, and the
// two PNG pictures.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app_toy_provider.h"
#include "reach/agent/agent_factory.h"
#include "reach/agent/checkpoint_evaluation.h"
#include "reach/agent/evaluation.h"
#include "reach/agent/pictures.h"
#include "reach/agent/progress.h"
#include "reach/agent/training_metrics.h"
#include "reach/common/png.h"
#include "reach/common/rng.h"
#include "scratch_dir.h"

namespace reach::agent {
namespace {

namespace fs = std::filesystem;

TEST(RollingStats, KeepsTheLastWindow) {
  RollingStats r(3);
  r.add(true, 1.0);
  r.add(false, 2.0);
  r.add(true, 3.0);
  r.add(true, 5.0);
  EXPECT_DOUBLE_EQ(r.successRate(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.meanDistance(), 10.0 / 3.0);
  nn::BinaryWriter w;
  r.save(w);
  RollingStats back(1);
  nn::BinaryReader rd(w.bytes());
  back.load(rd);
  EXPECT_EQ(back.size(), 3);
  EXPECT_DOUBLE_EQ(back.meanDistance(), 10.0 / 3.0);
}

TEST(MetricsCsv, WritesReadsAndCutsBackOnResume) {
  const std::string path = (test::scratchDir("csv") / "metrics.csv").string();
  std::uint64_t after_two = 0;
  {
    MetricsCsv csv(path, std::nullopt);
    csv.append({100, 100, 40, 0.2, 0.5, 0.12345, 1.5});
    csv.append({200, 200, 90, 0.18, 0.75, 0.1, 3.0});
    after_two = csv.length();
    csv.append({300, 300, 140, 0.16, 0.8, 0.09, 4.5});
  }
  EXPECT_EQ(fs::file_size(path),
            after_two + std::string("300,300,140,0.1600,0.8000,0.09000,4.500\n").size());
  auto rows = readMetricsCsv(path);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1].updates, 90);
  EXPECT_DOUBLE_EQ(rows[0].rolling_distance, 0.12345);
  EXPECT_DOUBLE_EQ(rows[2].threshold, 0.16);
  {
    MetricsCsv resumed(path, after_two);
    resumed.append({250, 250, 100, 0.17, 0.7, 0.095, 3.7});
  }
  rows = readMetricsCsv(path);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[2].episode, 250);
}

TEST(Evaluation, EpisodeSeedsFollowTheEvaluationSeed) {
  EXPECT_EQ(evaluationEpisodeSeed(7, 4), evaluationEpisodeSeed(7, 4));
  EXPECT_NE(evaluationEpisodeSeed(7, 4), evaluationEpisodeSeed(7, 5));
  EXPECT_NE(evaluationEpisodeSeed(7, 4), evaluationEpisodeSeed(8, 4));
}

TEST(Evaluation, SummaryOfKnownDistances) {
  const std::vector<double> d = {0.005, 0.015, 0.025, 0.045, 0.3};
  const EvaluationSummary s = summarize(d, {0.20, 0.05, 0.02, 0.01});
  EXPECT_EQ(s.episodes, 5);
  EXPECT_NEAR(s.mean_distance, 0.078, 1e-12);
  double var = 0;
  for (double x : d) var += (x - 0.078) * (x - 0.078);
  EXPECT_NEAR(s.std_distance, std::sqrt(var / 5), 1e-12);
  EXPECT_DOUBLE_EQ(s.median_distance, 0.025);
  EXPECT_DOUBLE_EQ(s.max_distance, 0.3);
  EXPECT_EQ(s.success, (std::vector<double>{0.8, 0.8, 0.4, 0.2}));
}

TEST(Evaluation, MarkdownRowInThePapersFormat) {
  const EvaluationSummary s = summarize({0.01, 0.04, 0.12}, {0.20, 0.15, 0.10, 0.05, 0.03});
  const RunLabels labels{"SAC", "1-6", "sparse", true, 18000, 0.02};
  EXPECT_EQ(
      markdownTable(labels, s),
      "| algo | joints | reward | HER | avg d | 20cm | 15cm | 10cm | 5cm | 3cm | episodes |\n"
      "|------|--------|--------|-----|-------|------|------|------|-----|-----|----------|\n"
      "| SAC | 1-6 | sparse | yes | 0.057 | 1.000 | 1.000 | 0.667 | 0.667 | 0.333 | 18000 |\n");
}

TEST(Evaluation, RunsEveryTargetOnceAndWritesReports) {
  const ExperimentConfig c = parseExperimentConfig(
      "algorithm: td3\nnum_envs: 4\nreward: dense\nhyperparameters: {hidden: [8]}\n"
      "evaluation: {episodes: 10, seed: 3, thresholds: [0.2, 0.1]}\n");
  testing::ToyProvider toys;
  auto agent = makeAgent(c, {6, 2, 2, 1}, 2, 0.05);
  // The scripted env reaches |target x| of the target it draws from the episode's reset
  // seed: the expected numbers follow from the evaluation seed.
  std::vector<TargetXyz> targets;
  for (int k = 0; k < 10; ++k)
    targets.push_back(testing::scriptedTarget(evaluationEpisodeSeed(3, k)));
  double sum = 0;
  int within_10 = 0;
  for (const auto& t : targets) {
    sum += std::fabs(t[0]);
    within_10 += std::fabs(t[0]) < 0.1;
  }
  const fs::path out = test::scratchDir("eval");
  EvalOptions o;
  o.out_dir = out.string();
  const EvalReport r = evaluateAgent(*agent, c, "A1", 1234, toys, o);
  EXPECT_EQ(r.summary.episodes, 10);
  EXPECT_NEAR(r.summary.mean_distance, sum / 10, 1e-6);
  EXPECT_NEAR(r.summary.success[1], within_10 / 10.0, 1e-12);

  std::ifstream in(r.json_path);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["algorithm"], "TD3");
  EXPECT_EQ(j["joints"], "1-3");
  EXPECT_EQ(j["training_episodes"], 1234);
  EXPECT_EQ(j["evaluation_seed"], 3);
  EXPECT_EQ(j["refine_iterations"], 0);  // the policy alone
  {  // configured, but an agent without a replay has nothing to refine on: recorded as not done
    ExperimentConfig refined = c;
    refined.hp.refine_iterations = 3;
    const EvalReport r2 = evaluateAgent(*agent, refined, "A1", 1234, toys, o);
    EXPECT_EQ(r2.refine_iterations, 0);
    std::ifstream in2(r2.json_path);
    EXPECT_EQ(nlohmann::json::parse(in2)["refine_iterations"], 0);
  }
  EXPECT_NEAR(j["mean_distance"].get<double>(), sum / 10, 1e-6);
  ASSERT_EQ(j["outcomes"].size(), 10u);
  // The targets come from the observations (float).
  EXPECT_NEAR(j["outcomes"][7]["target"][0].get<double>(), targets[7][0], 1e-6);
  EXPECT_NEAR(j["outcomes"][7]["target"][1].get<double>(), targets[7][1], 1e-6);
  EXPECT_NEAR(j["outcomes"][7]["distance"].get<double>(), std::fabs(targets[7][0]), 1e-6);
  EXPECT_EQ(j["touched_table"], 0);  // the scripted env has no table
  EXPECT_EQ(j["outcomes"][7]["touched_table"], false);
  EXPECT_EQ(r.touched, 0);
  EXPECT_DOUBLE_EQ(j["success"][1]["threshold"].get<double>(), 0.1);
  std::ifstream md(r.markdown_path);
  std::string header;
  std::getline(md, header);
  EXPECT_EQ(header, "| algo | joints | reward | HER | avg d | 20cm | 10cm | episodes |");
  const png::RgbImage picture = png::readFile(r.targets_picture);
  EXPECT_EQ(picture.width, kTargetsPictureWidth);
  EXPECT_EQ(picture.height, kTargetsPictureHeight);
  EXPECT_TRUE(r.curves_picture.empty());  // no metrics CSV given
}

bool isPng(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  return std::string(sig, 8) == std::string("\x89PNG\r\n\x1a\n", 8);
}

TEST(Pictures, ArePngsOfTheRightSizeWithContent) {
  const fs::path d = test::scratchDir("pictures");
  std::vector<EpisodeOutcome> outcomes;
  Rng rng(11);
  for (int k = 0; k < 200; ++k) {
    const TargetXyz t{rng.uniform(-0.4, 0.45), rng.uniform(-0.45, 0.4), 1.12};
    EpisodeOutcome o;
    o.target = t;
    o.distance = 0.002 + 0.1 * std::fabs(t[0]);
    o.steps = 1;
    outcomes.push_back(o);
  }
  const std::string targets = (d / "targets.png").string();
  writeTargetsPicture(targets, outcomes, "test");
  ASSERT_TRUE(isPng(targets));
  const png::RgbImage t = png::readFile(targets);
  ASSERT_EQ(t.width, kTargetsPictureWidth);
  ASSERT_EQ(t.height, kTargetsPictureHeight);
  // Coloured markers: some pixels are neither grey nor white.
  int coloured = 0;
  for (std::size_t i = 0; i + 2 < t.rgb.size(); i += 3) {
    const int r = t.rgb[i], g = t.rgb[i + 1], b = t.rgb[i + 2];
    coloured += (std::abs(r - g) > 40 || std::abs(g - b) > 40);
  }
  EXPECT_GT(coloured, 2000);

  std::vector<MetricsRow> rows;
  for (int e = 100; e <= 5000; e += 100) {
    rows.push_back({e, e, e / 2, std::max(0.02, 0.2 - e * 4e-5), std::min(1.0, e / 4000.0),
                    0.2 / (1 + e / 500.0), e / 100.0});
  }
  const std::string curves = (d / "curves.png").string();
  writeLearningCurves(curves, rows, "test curves");
  ASSERT_TRUE(isPng(curves));
  const png::RgbImage c = png::readFile(curves);
  EXPECT_EQ(c.width, kCurvesPictureWidth);
  EXPECT_EQ(c.height, kCurvesPictureHeight);
  double sum = 0;
  for (std::uint8_t v : c.rgb) sum += v;
  EXPECT_LT(sum / static_cast<double>(c.rgb.size()), 254.0);  // something was drawn
}

TEST(Progress, RendersRateThresholdAndSuccess) {
  ProgressDisplay p(stderr, false);
  ProgressInfo info{500, 1000, 0.08, 0.75, 0.0312, 0, 1};
  const std::string s = p.render(info, 2.0, 10);
  EXPECT_NE(s.find("[#####.....]"), std::string::npos) << s;
  EXPECT_NE(s.find("500/1000 ep"), std::string::npos) << s;
  EXPECT_NE(s.find("250 ep/s"), std::string::npos) << s;
  EXPECT_NE(s.find("ETA 00:02"), std::string::npos) << s;
  EXPECT_NE(s.find("thr 0.080 m"), std::string::npos) << s;
  EXPECT_NE(s.find("success 0.75"), std::string::npos) << s;
}

}  // namespace
}  // namespace reach::agent
