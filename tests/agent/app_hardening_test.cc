// What a user and an attacker found in reach-agent's files and configs (docs/hardening.md):
// checkpoint manifests with their own checksum and every value range-checked, overrides that
// never stand in for a config, errors that name the file and the place, status writes that
// cannot fail in an error handler, temporaries of killed writes cleaned up.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app_test_files.h"
#include "app_toy_provider.h"
#include "reach/agent/checkpoint.h"
#include "reach/agent/checkpoint_evaluation.h"
#include "reach/agent/experiment_config.h"
#include "reach/agent/run_status.h"
#include "reach/agent/trainer.h"
#include "reach/common/checksum.h"
#include "scratch_dir.h"

namespace reach::agent {
namespace {

namespace fs = std::filesystem;
using test::quiet;
using test::slurp;
using test::spit;

const char* kToyYaml = R"(
name: toy
algorithm: td3
reward: dense
action_space: A1
episodes: 16
num_envs: 4
seed: 3
hyperparameters: {hidden: [16, 16], batch_size: 8, buffer_size: 200, learning_starts: 8}
evaluation: {episodes: 4}
checkpoint_every: 16
)";

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A manifest edited with a valid checksum of its own: what a bug or a deliberate edit makes,
// which only the range checks can catch.
void resign(const fs::path& manifest, const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json m = nlohmann::json::parse(slurp(manifest));
  edit(m);
  m.erase("manifest_fnv1a64");
  m["manifest_fnv1a64"] = checksumHex(fnv1a64(m.dump()));
  spit(manifest, m.dump(2));
}

CheckpointFiles writeToyCheckpoint(CheckpointDir& dir, std::int64_t episodes) {
  return dir.write(
      episodes, 0, [](const std::string& p) { spit(p, "agent bytes"); }, "state bytes",
      "name: x\n");
}

TEST(CheckpointManifest, AFlippedBitIsBlamedOnTheManifest) {
  const fs::path d = test::scratchPath("flip");
  CheckpointDir dir(d.string());
  const CheckpointFiles f = writeToyCheckpoint(dir, 3008);
  const std::string good = slurp(f.manifest);
  // 3008 -> 2008 is one bit ('3' ^ '2'), and so is 11 -> 10 in a size.
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"3008", "2008"}, {"\"bytes\": 11", "\"bytes\": 10"}}) {
    std::string bad = good;
    ASSERT_NE(bad.find(from), std::string::npos) << good;
    bad.replace(bad.find(from), from.size(), to);
    spit(f.manifest, bad);
    const std::string e = errorOf([&] { dir.latest(); });
    EXPECT_TRUE(has(e, "MANIFEST.json") && has(e, "own checksum")) << e;
    EXPECT_FALSE(has(e, "agent-")) << "the intact agent file was blamed: " << e;
  }
  spit(f.manifest, good);
  EXPECT_EQ(dir.latest()->episodes, 3008);
}

TEST(CheckpointManifest, ValuesOutOfRangeAreRefusedNamingTheManifest) {
  const fs::path d = test::scratchPath("values");
  CheckpointDir dir(d.string());
  const CheckpointFiles f = writeToyCheckpoint(dir, 100);
  const std::string good = slurp(f.manifest);
  const std::vector<std::pair<std::string, std::function<void(nlohmann::json&)>>> edits = {
      {"stage", [](auto& m) { m["stage"] = -1; }},
      {"stage", [](auto& m) { m["stage"] = 1.5; }},
      {"stage", [](auto& m) { m["stage"] = "0"; }},
      {"episodes", [](auto& m) { m["episodes"] = -5; }},
      {"episodes", [](auto& m) { m["episodes"] = 18446744073709551615ULL; }},
      {"generation", [](auto& m) { m["generation"] = 0; }},
      {"generation", [](auto& m) { m["generation"] = 2; }},  // names generation 1's files
      {"files.agent.bytes", [](auto& m) { m["files"]["agent"]["bytes"] = -1; }},
      {"files.state.name", [](auto& m) { m["files"]["state"]["name"] = "../state-000001.bin"; }},
      {"files.config", [](auto& m) { m["files"].erase("config"); }},
      {"version", [](auto& m) { m["version"] = 4; }},
  };
  for (const auto& [what, edit] : edits) {
    resign(f.manifest, edit);
    const std::string e = errorOf([&] { dir.latest(); });
    EXPECT_TRUE(has(e, "MANIFEST.json")) << what << ": " << e;
    EXPECT_TRUE(has(e, what) || what == "generation") << what << ": " << e;
    EXPECT_EQ(errorOf([&] { dir.peek(); }), e) << "peek() checks the manifest as latest() does";
    spit(f.manifest, good);
  }
  // A manifest too large to be one is not read at all.
  spit(f.manifest, std::string(1 << 20, ' ') + good);
  EXPECT_TRUE(has(errorOf([&] { dir.latest(); }), "bytes")) << errorOf([&] { dir.latest(); });
}

TEST(CheckpointManifest, OlderVersionsLoadAndVersionThreeNeedsItsChecksum) {
  const fs::path d = test::scratchPath("versions");
  CheckpointDir dir(d.string());
  const CheckpointFiles f = writeToyCheckpoint(dir, 100);
  nlohmann::json m = nlohmann::json::parse(slurp(f.manifest));
  EXPECT_EQ(m["version"], 3);
  m.erase("manifest_fnv1a64");
  spit(f.manifest, m.dump(2));
  EXPECT_TRUE(has(errorOf([&] { dir.latest(); }), "without its own checksum"));
  m["version"] = 2;  // what earlier builds wrote
  spit(f.manifest, m.dump(2));
  ASSERT_TRUE(dir.latest());
  EXPECT_EQ(dir.latest()->episodes, 100);
}

TEST(CheckpointManifest, PeekSizesTheFilesButDoesNotReadThem) {
  const fs::path d = test::scratchPath("peek");
  CheckpointDir dir(d.string());
  const CheckpointFiles f = writeToyCheckpoint(dir, 100);
  std::string agent = slurp(f.agent);
  agent[0] ^= 1;
  spit(f.agent, agent);
  ASSERT_TRUE(dir.peek());
  EXPECT_EQ(dir.peek()->episodes, 100);
  EXPECT_TRUE(has(errorOf([&] { dir.latest(); }), "agent-000001.bin"));
  spit(f.agent, "cut");
  EXPECT_TRUE(has(errorOf([&] { dir.peek(); }), "wrong size"));
}

// The crash: "stage": 1 (one bit from 0) in a one-stage run's manifest indexed past the
// config's stages.
TEST(CheckpointManifest, AStageBeyondTheConfigIsAnErrorNotACrash) {
  const fs::path out = test::scratchPath("stage");
  testing::ToyProvider toys;
  const TrainOutcome r = train(parseExperimentConfig(kToyYaml), kToyYaml, toys, quiet(out));
  ASSERT_TRUE(r.completed);
  const fs::path manifest = fs::path(r.checkpoint_dir) / "MANIFEST.json";
  const std::string good = slurp(manifest);
  resign(manifest, [](auto& m) { m["stage"] = 1; });
  const std::string e = errorOf([&] { loadCheckpointAgent(r.checkpoint_dir, toys); });
  EXPECT_TRUE(has(e, "MANIFEST.json") && has(e, "stage 1") && has(e, "1 stage")) << e;
  EXPECT_TRUE(has(
      errorOf([&] { train(parseExperimentConfig(kToyYaml), kToyYaml, toys, quiet(out, true)); }),
      "stage 1"));
  // A manifest whose episodes disagree with the state file it names: not resumed.
  spit(manifest, good);
  resign(manifest, [](auto& m) { m["episodes"] = 8; });
  const std::string resumed =
      errorOf([&] { train(parseExperimentConfig(kToyYaml), kToyYaml, toys, quiet(out, true)); });
  EXPECT_TRUE(has(resumed, "do not belong together")) << resumed;
  spit(manifest, good);
  EXPECT_EQ(loadCheckpointAgent(r.checkpoint_dir, toys).episodes, 16);
}

TEST(Trainer, RemovesTheTemporariesOfAKilledWrite) {
  const fs::path out = test::scratchPath("leftovers");
  fs::create_directories(out / "checkpoint");
  const std::vector<fs::path> left = {out / "checkpoint" / ".agent-000002.bin.tmp.20354.17",
                                      out / "checkpoint" / ".MANIFEST.json.tmp.20354.18",
                                      out / ".status.json.tmp.1.0"};
  for (const auto& p : left) spit(p, "half");
  spit(out / ".keep.tmp", "not ours");
  testing::ToyProvider toys;
  ASSERT_TRUE(train(parseExperimentConfig(kToyYaml), kToyYaml, toys, quiet(out)).completed);
  for (const auto& p : left) EXPECT_FALSE(fs::exists(p)) << p;
  EXPECT_TRUE(fs::exists(out / ".keep.tmp"));
}

TEST(ExperimentConfigErrors, OverridesNeverStandInForAConfig) {
  for (const char* text : {"", "# only a comment\n", "[1, 2]\n", "3\n"}) {
    const std::string e = errorOf([&] {
      parseExperimentConfig(text, {"checkpoint_every=500", "seed=1"});
    });
    EXPECT_TRUE(has(e, "(root)")) << "'" << text << "': " << e;
  }
  EXPECT_EQ(parseExperimentConfig(kToyYaml, {"checkpoint_every=500"}).checkpoint_every, 500);
}

TEST(ExperimentConfigErrors, SetKeysAreCheckedAndBounded) {
  EXPECT_TRUE(has(errorOf([] { parseExperimentConfig(kToyYaml, {"hyperparameters.hidden.x=64"}); }),
                  "hyperparameters.hidden.x: 'x' is not an index of this list of 2 (0..1)"));
  EXPECT_TRUE(has(errorOf([] { parseExperimentConfig(kToyYaml, {"hyperparameters.hidden.7=64"}); }),
                  "not an index"));
  EXPECT_EQ(parseExperimentConfig(kToyYaml, {"hyperparameters.hidden.1=64"}).hp.hidden.at(1), 64);
  EXPECT_TRUE(has(errorOf([] { parseExperimentConfig(kToyYaml, {"seed.x=1"}); }),
                  "seed: is a value, not a section"));
  EXPECT_TRUE(has(errorOf([] { parseExperimentConfig(kToyYaml, {"her..k=1"}); }), "empty segment"));
  // The key that ended reach-web by stack overflow: refused at once, whatever its depth.
  std::string deep = "a";
  for (int i = 0; i < 200000; ++i) deep += ".a";
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(has(errorOf([&] { parseExperimentConfig(kToyYaml, {deep + "=1"}); }), "longer"));
  EXPECT_TRUE(has(errorOf([] { parseExperimentConfig(kToyYaml, {"a.a.a.a.a.a.a.a.a=1"}); }),
                  "deeper than 8"));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));
}

TEST(ExperimentConfigErrors, TextThatIsNotUtf8SaysWhereAndNamesTheFile) {
  const fs::path d = test::scratchDir("latin1");
  const fs::path file = d / "cafe.yaml";
  spit(file, std::string(kToyYaml).replace(1, 9, "name: caf\xe9"));
  const std::string e = errorOf([&] { loadExperimentConfig(file.string()); });
  EXPECT_TRUE(has(e, file.string()) && has(e, "line 2, column 10") && has(e, "0xE9") &&
              has(e, "UTF-8"))
      << e;
  // Well-formed UTF-8 is fine, in values and in names.
  std::string utf8 = kToyYaml;
  utf8.replace(1, 9, "name: caf\xc3\xa9");
  EXPECT_EQ(parseExperimentConfig(utf8).name, "caf\xc3\xa9");
  // Whole-file errors name the file too.
  spit(file, "[1, 2]\n");
  const std::string root = errorOf([&] { loadExperimentConfig(file.string()); });
  EXPECT_TRUE(has(root, file.string()) && has(root, "(root)")) << root;
  spit(file, "name: [unclosed\n");
  const std::string syntax = errorOf([&] { loadExperimentConfig(file.string()); });
  EXPECT_TRUE(has(syntax, file.string()) && has(syntax, "YAML")) << syntax;
}

TEST(RunStatus, WritesWhateverTheNamesHoldAndFinishNeverThrows) {
  const fs::path out = test::scratchDir("status");
  RunStatusFile status(out.string());
  status.setExperiment("caf\xe9", "SAC");  // Latin-1 from an old config
  status.finish("failed", "an error with \xff in it");
  const auto read = readRunStatus(runStatusPathOf(out.string()));
  ASSERT_TRUE(read);
  EXPECT_EQ(read->state, "failed");
  EXPECT_EQ(read->experiment, "caf\xef\xbf\xbd");  // U+FFFD
  // The folder gone and a file in its place: finish() reports on stderr and returns.
  fs::remove_all(out);
  spit(out, "a file, not a folder");
  EXPECT_NO_THROW(status.finish("failed", "disk gone"));
  fs::remove(out);
}

TEST(RunStatus, ValuesOutOfRangeAreRefused) {
  const fs::path out = test::scratchDir("status_ranges");
  const std::string path = runStatusPathOf(out.string());
  RunStatusFile(out.string()).finish("finished");
  const std::string good = slurp(path);
  ASSERT_TRUE(readRunStatus(path));
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"\"finished\"", "\"launched\""},
        {"\"episodes\": 0", "\"episodes\": -5"},
        {"\"stage\": 0", "\"stage\": -1"},
        {"\"pid\": ", "\"pid\": -"}}) {
    std::string bad = good;
    ASSERT_NE(bad.find(from), std::string::npos) << from << " in " << good;
    bad.replace(bad.find(from), from.size(), to);
    spit(path, bad);
    EXPECT_TRUE(has(errorOf([&] { readRunStatus(path); }), "out of range")) << to;
  }
}

#ifdef REACH_AGENT_BIN
struct Exit {
  int code = -1, signal = 0;
  std::string err;
};

// reach-agent ARGS with stderr captured (through a pipe, which no file size limit touches),
// under a file size limit if one is given.
Exit runAgent(const std::vector<std::string>& args, rlim_t fsize = 0) {
  int fds[2];
  if (::pipe(fds) != 0) return {};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fds[1], STDERR_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    std::signal(SIGXFSZ, SIG_DFL);  // as a shell starts it, whatever this process ignores
    if (fsize > 0) {
      const rlimit limit{fsize, fsize};
      ::setrlimit(RLIMIT_FSIZE, &limit);
    }
    std::vector<char*> argv{const_cast<char*>(REACH_AGENT_BIN)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(REACH_AGENT_BIN, argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  Exit e;
  char buf[4096];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) e.err.append(buf, n);
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status)) e.code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) e.signal = WTERMSIG(status);
  return e;
}

TEST(ReachAgentCli, AnEmptyConfigWithSetIsRefusedNamingTheFile) {
  const fs::path d = test::scratchDir("empty_config");
  spit(d / "empty.yaml", "");
  const Exit e = runAgent({"train", "--config", (d / "empty.yaml").string(), "--set",
                           "checkpoint_every=500", "--seed", "1", "--out", (d / "run").string()});
  EXPECT_EQ(e.code, 1) << e.err;
  EXPECT_TRUE(has(e.err, "empty.yaml") && has(e.err, "the config is empty")) << e.err;
  const auto status = readRunStatus(runStatusPathOf((d / "run").string()));
  ASSERT_TRUE(status);
  EXPECT_EQ(status->state, "failed");
}

TEST(ReachAgentCli, AFileSizeLimitIsReportedNotADeathBySignal) {
  const fs::path d = test::scratchDir("fsize");
  spit(d / "toy.yaml", kToyYaml);
  // status.json is the first file written, and larger than 64 bytes.
  const Exit e =
      runAgent({"train", "--config", (d / "toy.yaml").string(), "--out", (d / "run").string()}, 64);
  EXPECT_EQ(e.signal, 0) << "killed by signal " << e.signal;
  EXPECT_EQ(e.code, 1) << e.err;
  EXPECT_TRUE(has(e.err, "File too large")) << e.err;
}
#endif

}  // namespace
}  // namespace reach::agent
