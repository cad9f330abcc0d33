// Evaluation with the target taken from the top-view camera, against a real headless
// reach-server: the agent is given the extractor's estimate, the server scores the true
// distance, and eval.json keeps both.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#ifdef REACH_APP_WITH_SERVER
#include <nlohmann/json.hpp>

#include "reach/agent/agent_factory.h"
#include "reach/agent/checkpoint_evaluation.h"
#include "reach/agent/reach_env_provider.h"
#include "reach/common/child_process.h"
#include "reach/vision/cnn_extractor.h"
#endif

namespace reach::agent {
namespace {

#ifdef REACH_APP_WITH_SERVER
const char* kConfig = R"(
name: image_eval_test
algorithm: sac
reward: sparse
action_space: A3
episodes: 100
num_envs: 8
seed: 3
evaluation: {episodes: 40, seed: 777}
)";

class ImageEval : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ =
        startLocalReachServer(REACH_SERVER_BIN, {"--log-level", "warn"}, std::chrono::seconds(30));
    envs_ = std::make_unique<ReachEnvProvider>(std::vector<std::string>{server_.address});
    config_ = parseExperimentConfig(kConfig);
    rl::EnvSpec spec{12, 3, 6, 1};
    agent_ = makeAgent(config_, spec, envs_->goalOffsetInObs(), config_.curriculum.start);
    out_ =
        std::filesystem::temp_directory_path() / ("reach_image_eval_" + std::to_string(::getpid()));
    std::filesystem::remove_all(out_);
  }
  void TearDown() override { std::filesystem::remove_all(out_); }
  EvalReport evaluate(const std::string& from, const std::string& dir) {
    EvalOptions o;
    o.out_dir = (out_ / dir).string();
    o.target_from = from;
    return evaluateAgent(*agent_, config_, "A3", 0, *envs_, o);
  }

  LocalReachServer server_;
  std::unique_ptr<ReachEnvProvider> envs_;
  ExperimentConfig config_;
  std::unique_ptr<rl::OffPolicyAgent> agent_;
  std::filesystem::path out_;
};

TEST_F(ImageEval, ClassicalTargetsAreWithinMillimetresAndTheServerScores) {
  const EvalReport truth = evaluate("truth", "truth");
  const EvalReport image = evaluate("classical", "classical");
  ASSERT_TRUE(image.image.has_value());
  EXPECT_FALSE(truth.image.has_value());
  EXPECT_EQ(image.image->declined(), 0);
  EXPECT_NE(image.markdown.find("image: classical extraction"), std::string::npos)
      << image.markdown;
  std::ifstream in(image.json_path);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["outcomes"].size(), 40u);
  std::ifstream tin(truth.json_path);
  const nlohmann::json t = nlohmann::json::parse(tin);
  for (std::size_t k = 0; k < 40; ++k) {
    const auto& o = j["outcomes"][k];
    ASSERT_TRUE(o.contains("estimated_target"));
    EXPECT_EQ(o["extraction"], "found");
    const double ex = o["estimated_target"][0].get<double>() - o["target"][0].get<double>();
    const double ey = o["estimated_target"][1].get<double>() - o["target"][1].get<double>();
    EXPECT_LT(std::hypot(ex, ey), 0.003) << "episode " << k;
    // The same evaluation targets as the ground-truth run: the true target is recorded.
    EXPECT_DOUBLE_EQ(o["target"][0].get<double>(), t["outcomes"][k]["target"][0].get<double>());
  }
  // The same (untrained) agent, given targets a millimetre off: nearly the same distances.
  EXPECT_NEAR(image.summary.mean_distance, truth.summary.mean_distance, 0.003);
}

// Under an appearance each episode's frame is compared with its own frame without the target
// (clutter and light change with the session; a start-up background would not match).
TEST_F(ImageEval, ClassicalUnderAMildAppearanceUsesEachEpisodesBackground) {
  config_.env.appearance = "mild";
  const EvalReport r = evaluate("classical", "mild");
  ASSERT_TRUE(r.image.has_value());
  EXPECT_NE(r.markdown.find("appearance mild"), std::string::npos) << r.markdown;
  ASSERT_EQ(r.image->errors.size(), 40u);
  int found = 0;
  for (std::size_t k = 0; k < r.image->errors.size(); ++k) {
    if (!r.image->found[k]) continue;
    ++found;
    EXPECT_LT(r.image->errors[k], 0.003) << "episode " << k;
  }
  EXPECT_GE(found, 36);
}

// 13 episodes on 8 sessions: the second batch's unused lanes are neither scored nor counted.
TEST_F(ImageEval, CountsTheEpisodesAskedForNotTheBatchesLanes) {
  EvalOptions o;
  o.out_dir = (out_ / "thirteen").string();
  o.target_from = "classical";
  o.episodes = 13;
  const EvalReport r = evaluateAgent(*agent_, config_, "A3", 0, *envs_, o);
  ASSERT_TRUE(r.image.has_value());
  EXPECT_EQ(r.image->episodes, 13);
  EXPECT_EQ(r.summary.episodes, 13);
}

TEST_F(ImageEval, CnnModelFilesArePluggedIn) {
  // An untrained network: the plumbing, not the accuracy (tests/vision trains one).
  vision::CnnLocator net(vision::CnnConfig{}, 1);
  Rng rng(1);
  net.init(rng);
  std::filesystem::create_directories(out_);
  const std::string model = (out_ / "cnn.bin").string();
  vision::saveCnnModel(model, net);
  EvalOptions o;
  o.out_dir = (out_ / "cnn").string();
  o.target_from = "cnn";
  o.cnn_model = model;
  const EvalReport r = evaluateAgent(*agent_, config_, "A3", 0, *envs_, o);
  ASSERT_TRUE(r.image.has_value());
  EXPECT_GE(r.image->episodes, 40);
  EXPECT_NE(r.markdown.find("image: CNN extraction"), std::string::npos) << r.markdown;
  EXPECT_EQ(r.summary.episodes, 40);
}

TEST_F(ImageEval, CnnWithoutAModelIsAClearError) {
  try {
    evaluate("cnn", "cnn");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--cnn-model"), std::string::npos) << e.what();
  }
}
#else
TEST(ImageEval, ClassicalTargetsAreWithinMillimetresAndTheServerScores) {
  GTEST_SKIP() << "built without reach_agent_env";
}
#endif

}  // namespace
}  // namespace reach::agent
