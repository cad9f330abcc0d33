#include "reach/agent/experiment_config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "reach/common/action_space.h"
#include "reach/common/utf8.h"

namespace reach::agent {
namespace {

[[noreturn]] void fail(const std::string& key, const std::string& what) {
  throw std::invalid_argument("config: " + key + ": " + what);
}

// A YAML mapping read key by key; keys never asked for are reported as unknown, so a typo
// fails loudly instead of silently falling back to a default.
class Section {
 public:
  Section(YAML::Node node, std::string path) : node_(std::move(node)), path_(std::move(path)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) fail(pathTo(""), "expected a mapping");
  }

  bool has(const std::string& key) const { return node_.IsMap() && node_[key]; }
  std::string pathTo(const std::string& key) const {
    return path_.empty() ? key : (key.empty() ? path_ : path_ + "." + key);
  }
  // An undefined node (false in a condition) when the key is absent.
  YAML::Node raw(const std::string& key) {
    seen_.insert(key);
    if (!node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    return YAML::Node(node_)[key];
  }

  template <typename T>
  void get(const std::string& key, T& out) {
    YAML::Node v = raw(key);
    if (!v) return;
    try {
      out = v.as<T>();
    } catch (const YAML::Exception&) {
      fail(pathTo(key), "bad value '" + YAML::Dump(v) + "'");
    }
  }
  template <typename T>
  void get(const std::string& key, T& out, const std::function<bool(const T&)>& ok,
           const char* expectation) {
    get(key, out);
    if (has(key) && !ok(out)) fail(pathTo(key), std::string("must be ") + expectation);
  }
  void require(const std::string& key, bool ok, const char* expectation) const {
    if (!ok) fail(pathTo(key), std::string("must be ") + expectation);
  }

  void rejectUnknown() const {
    if (!node_.IsMap()) return;
    for (const auto& kv : node_) {
      const auto key = kv.first.as<std::string>();
      if (!seen_.count(key)) fail(pathTo(key), "unknown key");
    }
  }

 private:
  YAML::Node node_;
  std::string path_;
  std::set<std::string> seen_;
};

const auto positive = [](const double& v) { return v > 0.0; };
const auto unit = [](const double& v) { return v > 0.0 && v <= 1.0; };
const auto fraction = [](const double& v) { return v >= 0.0 && v <= 1.0; };
const auto nonneg = [](const double& v) { return v >= 0.0; };
const auto atLeastOne = [](const int& v) { return v >= 1; };

void parseHyperparameters(Section s, Hyperparameters& hp) {
  if (s.has("lr")) {
    double lr = 0;
    s.get<double>("lr", lr, positive, "> 0");
    hp.actor_lr = hp.critic_lr = lr;
  }
  s.get<double>("actor_lr", hp.actor_lr, positive, "> 0");
  s.get<double>("critic_lr", hp.critic_lr, positive, "> 0");
  s.get<int>("buffer_size", hp.buffer_size, atLeastOne, ">= 1");
  s.get<int>("batch_size", hp.batch_size, atLeastOne, ">= 1");
  s.get<double>("gamma", hp.gamma, unit, "in (0, 1]");
  s.get<double>("tau", hp.tau, unit, "in (0, 1]");
  s.get("hidden", hp.hidden);
  s.require("hidden", !hp.hidden.empty(), "a non-empty list of widths");
  for (int w : hp.hidden) s.require("hidden", w >= 1 && w <= 4096, "widths in 1..4096");
  s.get<std::int64_t>(
      "learning_starts", hp.learning_starts, [](const std::int64_t& v) { return v >= 0; }, ">= 0");
  s.get<int>("train_freq", hp.train_freq, atLeastOne, ">= 1");
  s.get<int>(
      "gradient_steps", hp.gradient_steps, [](const int& v) { return v >= 0; }, ">= 0");
  s.get<bool>("normalize", hp.normalize);
  s.get<bool>("overlap_collection", hp.overlap_collection);
  s.get<double>("bc_weight", hp.bc_weight, nonneg, ">= 0");
  s.get<double>(
      "policy_average", hp.policy_average, [](const double& v) { return v >= 0 && v <= 1; },
      "in [0, 1] (0: off)");
  s.get<int>(
      "refine_iterations", hp.refine_iterations, [](const int& v) { return v >= 0 && v <= 100; },
      "in 0..100 (0: off)");
  s.get<int>(
      "refine_neighbours", hp.refine_neighbours, [](const int& v) { return v >= 8 && v <= 4096; },
      "in 8..4096");
  s.get<double>("refine_damping", hp.refine_damping, positive, "> 0");
  s.get<double>("refine_trust", hp.refine_trust, positive, "> 0");
  s.get<double>("refine_explore_fraction", hp.refine_explore_fraction, fraction, "in [0, 1]");
  s.get<double>("refine_explore_noise", hp.refine_explore_noise, nonneg, ">= 0");
  s.get<bool>("refine_restart", hp.refine_restart);
  s.get<bool>("refine_contact_free", hp.refine_contact_free);
  s.get<bool>("refine_anchor", hp.refine_anchor);
  s.get<std::string>(
      "bc_filter", hp.bc_filter, [](const std::string& v) { return v == "q" || v == "success"; },
      "q or success");
  s.get<double>("lr_final_fraction", hp.lr_final_fraction, unit, "in (0, 1]");
  s.get<double>("exploration_noise", hp.exploration_noise, nonneg, ">= 0");
  s.get<double>("policy_noise", hp.policy_noise, nonneg, ">= 0");
  s.get<double>("noise_clip", hp.noise_clip, nonneg, ">= 0");
  s.get<int>("policy_delay", hp.policy_delay, atLeastOne, ">= 1");
  s.get<double>("random_action_fraction", hp.random_action_fraction, fraction, "in [0, 1]");
  if (YAML::Node e = s.raw("entropy_coef")) {
    if (e.IsScalar() && e.Scalar() == "auto") {
      hp.entropy_coef.reset();
    } else {
      double v = 0;
      s.get<double>("entropy_coef", v, positive, "'auto' or > 0");
      hp.entropy_coef = v;
    }
  }
  s.get<double>("initial_alpha", hp.initial_alpha, positive, "> 0");
  s.get<double>("alpha_lr", hp.alpha_lr, positive, "> 0");
  if (s.has("target_entropy")) {
    double v = 0;
    s.get("target_entropy", v);
    hp.target_entropy = v;
  }
  s.rejectUnknown();
  s.require("batch_size", hp.batch_size <= hp.buffer_size, "<= buffer_size");
}

void parseHer(Section s, HerSettings& her) {
  s.get<std::string>(
      "strategy", her.strategy,
      [](const std::string& v) {
        return v == "none" || v == "future" || v == "final" || v == "episode" || v == "neighbour";
      },
      "none, future, final, episode or neighbour");
  s.get<int>(
      "k", her.k, [](const int& v) { return v >= 0 && v <= 64; }, "in 0..64");
  s.get<double>(
      "tolerance_fraction", her.tolerance_fraction,
      [](const double& v) { return v >= 0 && v <= 1; }, "in [0, 1] (0: off)");
  s.get<double>(
      "tolerance_scale", her.tolerance_scale, [](const double& v) { return v >= 1 && v <= 100; },
      "in [1, 100]");
  s.get<int>(
      "candidates", her.candidates, [](const int& v) { return v >= 1 && v <= 100000; },
      "in 1..100000");
  s.rejectUnknown();
}

void parseObservation(Section s, ObservationSettings& o) {
  s.get<std::string>(
      "source", o.source,
      [](const std::string& v) { return v == "truth" || v == "latent" || v == "pixels"; },
      "truth, latent or pixels");
  s.get("critic_sees_target", o.critic_sees_target);
  s.get<int>(
      "frames", o.frames, [](const int& v) { return v >= 16 && v <= 100000; }, "in 16..100000");
  s.get<int>(
      "epochs", o.epochs, [](const int& v) { return v >= 1 && v <= 1000; }, "in 1..1000");
  s.get<int>(
      "points", o.points, [](const int& v) { return v >= 1 && v <= 64; }, "in 1..64");
  s.get<double>(
      "foreground_weight", o.foreground_weight, [](const double& v) { return v >= 0 && v <= 1e4; },
      "in [0, 10000]");
  s.get<int>(
      "pixel_downsample", o.pixel_downsample, [](const int& v) { return v >= 1 && v <= 16; },
      "in 1..16");
  s.get("channels", o.channels);
  s.require("channels",
            o.channels.size() == 2 && o.channels[0] >= 1 && o.channels[1] >= 1 &&
                o.channels[0] <= 256 && o.channels[1] <= 256,
            "two channel counts in 1..256");
  s.rejectUnknown();
}

// A latent agent's actor never sees the target's position, so refinement (which aims at it)
// and cloning are out; HER relabels a goal that only critics that see the target can use.
void checkLatent(const ExperimentConfig& c) {
  if (c.observation.pixels()) {
    if (c.algorithm != Algorithm::kSac)
      fail("algorithm", "must be sac with observation.source pixels");
    if (c.hp.policy_average > 0) {
      fail("hyperparameters.policy_average", "must be 0 with observation.source pixels");
    }
  }
  if (!c.observation.fromCamera()) return;
  const bool goal_relabelling = c.her.strategy != "none" && c.her.strategy != "neighbour";
  if (goal_relabelling && c.her.k > 0 && !c.observation.critic_sees_target) {
    fail("her.strategy",
         "must be none or neighbour when the actor sees the camera (unless critic_sees_target)");
  }
  if (c.hp.bc_weight > 0)
    fail("hyperparameters.bc_weight", "must be 0 when the actor sees the camera");
  if (c.hp.refine_iterations > 0) {
    fail("hyperparameters.refine_iterations", "must be 0 when the actor sees the camera");
  }
}

bool knownActionSpace(const std::string& name) { return findActionSpace(name).has_value(); }

Stage parseStage(Section s) {
  Stage st;
  s.get<std::string>("action_space", st.action_space, knownActionSpace, "A1, A2 or A3");
  s.get<std::int64_t>(
      "episodes", st.episodes, [](const std::int64_t& v) { return v >= 1; }, ">= 1");
  s.require("episodes", s.has("episodes"), "given for every stage");
  s.get("init_from_previous", st.init_from_previous);
  s.rejectUnknown();
  return st;
}

// `steps` / `step`: one number (the same step everywhere) or {large, small, switch_at}.
void parseSteps(Section& parent, const std::string& key, CurriculumSettings& c) {
  YAML::Node v = parent.raw(key);
  if (!v) return;
  if (v.IsScalar()) {
    parent.get<double>(key, c.large_step, positive, "> 0");
    c.small_step = c.large_step;
    return;
  }
  Section s(v, parent.pathTo(key));
  s.get<double>("large", c.large_step, positive, "> 0");
  s.get<double>("small", c.small_step, positive, "> 0");
  s.get<double>("switch_at", c.switch_at, positive, "> 0");
  s.rejectUnknown();
}

void parseCurriculum(Section s, CurriculumSettings& c) {
  std::string type = "consecutive";
  s.get<std::string>(
      "type", type,
      [](const std::string& v) { return v == "none" || v == "consecutive" || v == "evaluation"; },
      "none, consecutive or evaluation");
  if (type == "none") {
    c.type = CurriculumType::kNone;
    s.get<double>("threshold", c.start, positive, "> 0");
    c.floor = c.start;
  } else {
    s.get<double>("start", c.start, positive, "> 0");
    s.get<double>("floor", c.floor, positive, "> 0");
    s.require("floor", c.floor <= c.start, "<= start");
  }
  if (type == "consecutive") {
    c.type = CurriculumType::kConsecutive;
    s.get<int>("count", c.count, atLeastOne, ">= 1");
    parseSteps(s, "steps", c);
  } else if (type == "evaluation") {
    c.type = CurriculumType::kEvaluation;
    s.get<std::int64_t>(
        "every_steps", c.every_steps, [](const std::int64_t& v) { return v >= 1; }, ">= 1");
    s.get<int>("episodes", c.episodes, atLeastOne, ">= 1");
    s.get<double>("success_rate", c.success_rate, unit, "in (0, 1]");
    parseSteps(s, "step", c);
  }
  s.rejectUnknown();
}

void parseEvaluation(Section s, EvaluationSettings& e) {
  s.get<int>("episodes", e.episodes, atLeastOne, ">= 1");
  s.get("seed", e.seed);
  s.get("thresholds", e.thresholds);
  s.require("thresholds", !e.thresholds.empty(), "a non-empty list");
  for (double t : e.thresholds) s.require("thresholds", t > 0.0, "positive distances in m");
  s.rejectUnknown();
}

// A threshold the paper reports must be one the evaluation measures, or the report could not
// compare it.
bool evaluated(const EvaluationSettings& e, double threshold) {
  for (double t : e.thresholds) {
    if (std::abs(t - threshold) < 1e-9) return true;
  }
  return false;
}

// threshold: rate pairs of `key` (thresholds among the evaluated ones, rates in [0, 1]).
std::map<double, double> parseRates(Section& s, const char* key, const EvaluationSettings& e) {
  std::map<double, double> out;
  YAML::Node rates = s.raw(key);
  if (!rates) return out;
  if (!rates.IsMap()) fail(s.pathTo(key), "expected a mapping threshold: success rate");
  for (const auto& kv : rates) {
    double threshold = 0, rate = 0;
    try {
      threshold = kv.first.as<double>();
      rate = kv.second.as<double>();
    } catch (const YAML::Exception&) {
      fail(s.pathTo(key), "bad entry '" + YAML::Dump(kv.first) + "'");
    }
    const std::string where = s.pathTo(key) + "." + kv.first.as<std::string>();
    if (!(threshold > 0.0)) fail(where, "thresholds must be positive distances in m");
    if (!evaluated(e, threshold)) fail(where, "not one of evaluation.thresholds");
    if (!(rate >= 0.0 && rate <= 1.0)) fail(where, "success rates must be in [0, 1]");
    out[threshold] = rate;
  }
  return out;
}

std::optional<double> parseDistance(Section& s, const char* key) {
  if (!s.has(key)) return std::nullopt;
  double d = 0;
  s.get<double>(key, d, nonneg, ">= 0 (m)");
  return d;
}

PaperResult parsePaper(Section s, const EvaluationSettings& e) {
  PaperResult p;
  s.get("note", p.note);
  p.avg_distance = parseDistance(s, "avg_distance");
  p.success = parseRates(s, "success", e);
  if (YAML::Node ceiling = s.raw("ceiling")) {
    Section c(ceiling, s.pathTo("ceiling"));
    p.ceiling_avg_distance = parseDistance(c, "avg_distance");
    p.ceiling_success = parseRates(c, "success", e);
    c.rejectUnknown();
  }
  s.rejectUnknown();
  return p;
}

Algorithm parseAlgorithm(Section& s) {
  std::string name = "sac";
  s.get<std::string>(
      "algorithm", name,
      [](const std::string& v) { return v == "td3" || v == "sac" || v == "ddpg"; },
      "td3, sac or ddpg");
  if (name == "td3") return Algorithm::kTd3;
  if (name == "ddpg") return Algorithm::kDdpg;
  return Algorithm::kSac;
}

void parseStages(Section& root, ExperimentConfig& c) {
  const bool top = root.has("action_space") || root.has("episodes");
  if (YAML::Node stages = root.raw("stages")) {
    if (top) fail("stages", "give either stages or the top-level action_space/episodes");
    if (!stages.IsSequence() || stages.size() == 0) fail("stages", "must be a non-empty list");
    for (std::size_t i = 0; i < stages.size(); ++i) {
      c.stages.push_back(parseStage(Section(stages[i], "stages." + std::to_string(i))));
    }
    c.stages.front().init_from_previous = false;
    return;
  }
  Stage st;
  st.episodes = 18000;
  root.get<std::string>("action_space", st.action_space, knownActionSpace, "A1, A2 or A3");
  root.get<std::int64_t>(
      "episodes", st.episodes, [](const std::int64_t& v) { return v >= 1; }, ">= 1");
  st.init_from_previous = false;
  c.stages.push_back(st);
}

// The local model (rl/local_refiner.h) takes an action's outcome to depend on the action
// alone: one-step episodes, and no transitions of an earlier stage in the replay (their
// unmoved joints ignored the action).
void checkRefinement(const ExperimentConfig& c) {
  const std::string key = "hyperparameters.refine_iterations";
  if (c.hp.refine_iterations == 0) {
    if (c.hp.refine_explore_fraction > 0) fail(key, "> 0 needed by refine_explore_fraction");
    return;
  }
  if (c.max_tries > 1) fail(key, "needs one-step episodes (max_tries 1)");
  if (c.stages.size() > 1 && c.stages.back().episodes < c.hp.buffer_size) {
    fail(key,
         "needs a last stage at least buffer_size episodes long (the replay must hold "
         "none of an earlier stage's transitions)");
  }
}

void parseEnv(Section s, EnvSettings& e) {
  s.get<std::string>(
      "appearance", e.appearance,
      [](const std::string& v) { return v == "none" || v == "mild" || v == "strong"; },
      "none, mild or strong");
  s.get<bool>("appearance_redraw_per_reset", e.appearance_redraw_per_reset);
  s.get<bool>("hide_camera_perturbation", e.hide_camera_perturbation);
  s.rejectUnknown();
}

ExperimentConfig parseRoot(const YAML::Node& node) {
  if (!node.IsMap()) fail("(root)", "expected a mapping");
  Section root(node, "");
  ExperimentConfig c;
  root.get("name", c.name);
  c.algorithm = parseAlgorithm(root);
  if (c.algorithm == Algorithm::kDdpg) c.hp.random_action_fraction = 0.1;
  parseHyperparameters(Section(root.raw("hyperparameters"), "hyperparameters"), c.hp);
  root.get<std::string>(
      "reward", c.reward,
      [](const std::string& v) { return v == "sparse" || v == "dense" || v == "extra_dense"; },
      "sparse, dense or extra_dense");
  parseHer(Section(root.raw("her"), "her"), c.her);
  parseStages(root, c);
  parseCurriculum(Section(root.raw("curriculum"), "curriculum"), c.curriculum);
  root.get<int>(
      "max_tries", c.max_tries, [](const int& v) { return v >= 1 && v <= 100; }, "in 1..100");
  root.get<int>(
      "num_envs", c.num_envs, [](const int& v) { return v >= 1 && v <= 1024; }, "in 1..1024");
  root.get("seed", c.seed);
  parseEvaluation(Section(root.raw("evaluation"), "evaluation"), c.evaluation);
  parseObservation(Section(root.raw("observation"), "observation"), c.observation);
  root.get<std::int64_t>(
      "checkpoint_every", c.checkpoint_every, [](const std::int64_t& v) { return v >= 1; }, ">= 1");
  root.get<std::int64_t>(
      "metrics_every", c.metrics_every, [](const std::int64_t& v) { return v >= 1; }, ">= 1");
  root.get<std::string>(
      "target_mode", c.target_mode,
      [](const std::string& v) { return v == "whole_table" || v == "half_table" || v == "fixed"; },
      "whole_table, half_table or fixed");
  root.get<double>(
      "physics_rate_hz", c.physics_rate_hz,
      [](const double& v) { return v == 0.0 || (v >= 60.0 && v <= 2000.0); }, "0 or 60..2000");
  root.get<double>(
      "sim_timeout_s", c.sim_timeout_s, [](const double& v) { return v >= 0.0 && v <= 30.0; },
      "in 0..30");
  parseEnv(Section(root.raw("env"), "env"), c.env);
  if (YAML::Node paper = root.raw("paper"))
    c.paper = parsePaper(Section(paper, "paper"), c.evaluation);
  root.rejectUnknown();
  checkRefinement(c);
  checkLatent(c);
  // Another episode's observation with this one's action: the same start state, one step.
  if (c.her.strategy == "neighbour" && c.max_tries > 1) {
    fail("her.strategy", "neighbour needs one-step episodes (max_tries 1)");
  }
  return c;
}

// Line and column (from 1) of a byte offset, for messages.
std::string lineAndColumn(const std::string& text, std::size_t offset) {
  const std::size_t line_start = offset == 0 ? 0 : text.rfind('\n', offset - 1);
  const std::size_t begin = line_start == std::string::npos ? 0 : line_start + 1;
  const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(offset), '\n');
  return "line " + std::to_string(line) + ", column " + std::to_string(offset - begin + 1);
}

YAML::Node loadYaml(const std::string& text) {
  // YAML and JSON (run status, reports) are Unicode: text in another encoding is refused here,
  // where it can be said where.
  if (const auto bad = firstInvalidUtf8(text)) {
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned char>(text[*bad]));
    fail("(text)",
         lineAndColumn(text, *bad) + ": byte " + byte + " is not UTF-8; save the file as UTF-8");
  }
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(std::string("config: YAML syntax: ") + e.what());
  }
}

// --set keys address existing structure (hyperparameters.hidden.0, stages.1.episodes): a
// handful of segments. The bounds keep a hostile key from building a deep tree that the
// emitter would recurse through (reach-web passes request fields here).
constexpr std::size_t kMaxKeyLength = 256;
constexpr int kMaxKeySegments = 8;
constexpr std::size_t kMaxValueLength = 64 * 1024;

std::vector<std::string> keySegments(const std::string& key) {
  if (key.size() > kMaxKeyLength) {
    fail(key.substr(0, 40) + "...", "--set key longer than " + std::to_string(kMaxKeyLength));
  }
  std::vector<std::string> parts;
  std::stringstream in(key);
  for (std::string part; std::getline(in, part, '.');) {
    if (part.empty()) fail(key, "--set key with an empty segment");
    parts.push_back(part);
  }
  if (key.back() == '.') fail(key, "--set key with an empty segment");
  if (static_cast<int>(parts.size()) > kMaxKeySegments) {
    fail(key, "--set key deeper than " + std::to_string(kMaxKeySegments) + " segments");
  }
  return parts;
}

// The element of a list that a key segment names: a decimal index below the list's size.
std::size_t listIndex(const YAML::Node& list, const std::string& path, const std::string& part) {
  const bool digits = part.size() <= 6 && part.find_first_not_of("0123456789") == std::string::npos;
  const std::size_t i = digits ? std::stoul(part) : 0;
  if (!digits || i >= list.size()) {
    fail(path, "'" + part + "' is not an index of this list of " + std::to_string(list.size()) +
                   " (0.." + std::to_string(list.size() == 0 ? 0 : list.size() - 1) + ")");
  }
  return i;
}

void applyOverride(YAML::Node& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) fail(assignment.substr(0, 80), "--set expects key=value");
  const std::string key = assignment.substr(0, eq);
  const std::vector<std::string> parts = keySegments(key);
  if (assignment.size() - eq - 1 > kMaxValueLength) {
    fail(key, "--set value longer than " + std::to_string(kMaxValueLength) + " bytes");
  }
  YAML::Node value = loadYaml(assignment.substr(eq + 1));
  YAML::Node cur = root;
  std::string path;
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
    path += (k ? "." : "") + parts[k];
    YAML::Node child = cur.IsSequence() ? cur[listIndex(cur, path, parts[k])] : cur[parts[k]];
    if (!child || child.IsNull()) {
      cur[parts[k]] = YAML::Node(YAML::NodeType::Map);
      child = cur[parts[k]];
    } else if (!child.IsMap() && !child.IsSequence()) {
      fail(path, "is a value, not a section: --set " + key + " cannot go inside it");
    }
    cur.reset(child);
  }
  if (cur.IsSequence()) {
    cur[listIndex(cur, key, parts.back())] = value;
  } else {
    cur[parts.back()] = value;
  }
}

}  // namespace

const char* algorithmName(Algorithm a) {
  switch (a) {
    case Algorithm::kTd3:
      return "td3";
    case Algorithm::kSac:
      return "sac";
    case Algorithm::kDdpg:
      return "ddpg";
  }
  return "?";
}

std::int64_t ExperimentConfig::totalEpisodes() const {
  std::int64_t n = 0;
  for (const auto& s : stages) n += s.episodes;
  return n;
}

std::string applyOverrides(const std::string& yaml_text,
                           const std::vector<std::string>& overrides) {
  YAML::Node root = loadYaml(yaml_text);
  if (overrides.empty()) return yaml_text;
  // Overrides change a config; they never stand in for one that is empty or not a mapping.
  if (!root.IsMap()) fail("(root)", root.IsNull() ? "the config is empty" : "expected a mapping");
  for (const auto& o : overrides) applyOverride(root, o);
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

ExperimentConfig parseExperimentConfig(const std::string& yaml_text,
                                       const std::vector<std::string>& overrides) {
  return parseRoot(loadYaml(applyOverrides(yaml_text, overrides)));
}

std::string totalEpisodesOverride(const std::string& yaml_text, std::int64_t total) {
  const ExperimentConfig c = parseExperimentConfig(yaml_text);
  if (!loadYaml(yaml_text)["stages"]) return "episodes=" + std::to_string(total);
  const std::int64_t before = c.totalEpisodes() - c.stages.back().episodes;
  if (total <= before) {
    fail("episodes", "the earlier stages already take " + std::to_string(before));
  }
  return "stages." + std::to_string(c.stages.size() - 1) +
         ".episodes=" + std::to_string(total - before);
}

std::string readTextFile(const std::string& path) {
  // A config is a few kilobytes; reading a device or a huge file by mistake is refused.
  constexpr std::uintmax_t kMaxConfigBytes = 1 << 20;
  std::error_code ec;
  if (const auto size = std::filesystem::file_size(path, ec); !ec && size > kMaxConfigBytes) {
    throw std::invalid_argument("config " + path + ": " + std::to_string(size) +
                                " bytes, more than a config's 1 MiB");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("config: cannot read " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

ExperimentConfig loadExperimentConfig(const std::string& path,
                                      const std::vector<std::string>& overrides) {
  const std::string text = readTextFile(path);
  try {
    return parseExperimentConfig(text, overrides);
  } catch (const std::invalid_argument&) {
    rethrowConfigErrorFrom(path);
  }
}

void rethrowConfigErrorFrom(const std::string& source) {
  try {
    throw;
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    const std::string prefix = "config: ";
    const bool ours = what.rfind(prefix, 0) == 0;
    throw std::invalid_argument("config " + source + ": " +
                                (ours ? what.substr(prefix.size()) : what));
  }
}

}  // namespace reach::agent
