// reach-vision: top-view frames from reach-server and the target extracted from them.
//   dataset  record labelled frames (and background frames) into a folder
//   extract  run an extractor over a data set and report its error and declined frames
//   train-cnn          train the CNN extractor (labels: the target's image)
//   train-autoencoder  train the feature-point autoencoder on frames alone (no labels)
//   reconstruct        a trained autoencoder's reconstructions and report on a data set
//   pictures           the extractors' stages and estimates drawn on frames
//   appearance-grid    the same episodes under each appearance preset, in one picture
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "appearance_grid.h"
#include "frame_recorder.h"
#include "reach/common/atomic_file.h"
#include "reach/common/child_process.h"
#include "reach/common/png.h"
#include "reach/common/rpc_security.h"
#include "reach/vision/autoencoder_training.h"
#include "reach/vision/classical_extractor.h"
#include "reach/vision/cnn_extractor.h"
#include "reach/vision/cnn_training.h"
#include "reach/vision/dataset.h"
#include "reach/vision/extraction_report.h"
#include "reach/vision/pictures.h"

namespace {

using namespace reach::vision;

struct Common {
  std::string server;
  reach::rpc::ClientSecurity security;
  std::string token_file;
};

// The frames without the target that a data set carries: the classical background.
BackgroundModel backgroundOf(const Dataset& data) {
  BackgroundModel bg;
  for (const auto& file : data.backgroundFiles()) bg.add(data.loadFrame(file));
  // Appearance data sets carry each episode's own empty frame instead (the extractor is
  // given it per frame); the first one only sets the size.
  if (bg.frames() == 0 && data.size() > 0) {
    if (const std::optional<Frame> empty = data.emptyFrame(0)) bg.add(*empty);
  }
  if (bg.frames() == 0) {
    throw std::runtime_error(data.dir() +
                             " has no background frames (record with --background N > 0)");
  }
  return bg;
}

// --server, or a local headless one that lives as long as `local`.
std::string serverOf(const Common& c, std::optional<reach::LocalReachServer>& local) {
  if (!c.server.empty()) return c.server;
  reach::ChildProcess::Options options;
  options.kill_with_parent = true;
  local = reach::startLocalReachServer("", {"--max-sessions", "512", "--log-level", "warn"},
                                       std::chrono::seconds(30), options);
  return local->address;
}

reach::rpc::ClientSecurity securityOf(const Common& c) {
  reach::rpc::ClientSecurity security = c.security;
  security.token = reach::rpc::loadToken(c.token_file);
  return security;
}

int runAppearanceGrid(const Common& c, AppearanceGridOptions o, const std::string& out) {
  std::optional<reach::LocalReachServer> local;
  const std::string server = serverOf(c, local);
  const std::filesystem::path scratch = std::filesystem::temp_directory_path() /
                                        ("reach_appearance_grid_" + std::to_string(::getpid()));
  o.scratch_dir = scratch.string();
  const reach::png::RgbImage grid = appearanceGrid(server, securityOf(c), o);
  std::filesystem::remove_all(scratch);
  const std::filesystem::path parent = std::filesystem::path(out).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  reach::png::writeFile(out, grid);
  std::printf("appearance grid (none / mild / strong, %d episodes): %s\n", o.columns, out.c_str());
  return 0;
}

int runDataset(const Common& c, const RecordOptions& o) {
  std::optional<reach::LocalReachServer> local;
  const std::string server = serverOf(c, local);
  const reach::rpc::ClientSecurity security = securityOf(c);
  const RecordStats s = recordDataset(server, security, o, [&](int done) {
    if (done % 1000 == 0 || done == o.frames)
      std::fprintf(stderr, "\r%d / %d frames", done, o.frames);
  });
  std::fprintf(stderr, "\n");
  std::printf("recorded %d frames in %.2f s (%.0f frames/s) into %s\n", s.frames, s.seconds,
              s.framesPerSecond(), o.out.c_str());
  return 0;
}

struct ExtractArgs {
  std::string data, background_data, method = "classical", json, model, csv;
  std::size_t limit = 0;
  int show_worst = 0;
  CnnExtractorConfig cnn;
};

// classical: the data set's (or --background-data's) background; cnn: a trained model.
std::unique_ptr<TargetExtractor> makeExtractor(const std::string& method, const Dataset& data,
                                               const std::string& background_data,
                                               const std::string& model,
                                               const CnnExtractorConfig& cnn = {}) {
  if (method == "cnn") {
    if (model.empty()) throw std::invalid_argument("--method cnn needs --model FILE");
    return std::make_unique<CnnExtractor>(loadCnnModel(model), data.info().geometry, cnn);
  }
  const Dataset bg_data = background_data.empty() ? data : Dataset::open(background_data);
  return std::make_unique<ClassicalExtractor>(backgroundOf(bg_data), data.info().geometry);
}

int runExtract(const ExtractArgs& a) {
  const Dataset data = Dataset::open(a.data);
  auto extractor = makeExtractor(a.method, data, a.background_data, a.model, a.cnn);
  const ExtractionReport r = evaluateExtractor(*extractor, data, a.limit);
  std::printf(
      "| extractor | frames | declined | x mean / p95 / max (mm) | y mean / p95 / max (mm) | "
      "us/frame |\n");
  std::printf("|---|---|---|---|---|---|\n%s\n", r.markdownRow().c_str());
  for (int s = 1; s < kExtractionStatuses; ++s) {
    if (r.by_status[s])
      std::printf("  declined %s: %d\n", statusName(static_cast<ExtractionStatus>(s)),
                  r.by_status[s]);
  }
  if (!a.json.empty()) reach::writeFileAtomically(a.json, r.json());
  if (!a.csv.empty()) reach::writeFileAtomically(a.csv, r.csv(data));
  if (a.show_worst > 0) {
    std::vector<FrameResult> v = r.results;
    std::sort(v.begin(), v.end(), [](const FrameResult& x, const FrameResult& y) {
      return x.error.norm() > y.error.norm();
    });
    std::printf("largest errors:\n");
    for (int i = 0; i < a.show_worst && i < static_cast<int>(v.size()); ++i) {
      const FrameLabel& l = data.labels()[v[i].index];
      const Extraction& e = v[i].extraction;
      std::printf(
          "  frame %zu: target (%.4f, %.4f), error (%.2f, %.2f) mm, visible %.2f, "
          "uncertain %.1f mm, %d pixels%s\n",
          v[i].index, l.target.x(), l.target.y(), 1e3 * v[i].error.x(), 1e3 * v[i].error.y(),
          e.visible_fraction, 1e3 * e.uncertainty, e.pixels, e.lying ? ", lying" : "");
    }
  }
  return 0;
}

struct PicturesArgs {
  std::string data, background_data, out, method = "classical", model;
  std::vector<std::size_t> frames;
  int count = 12;
  bool worst = false;
};

// The frames to draw: the given ones, the first --count, or the --count worst.
std::vector<std::size_t> chooseFrames(const PicturesArgs& a, TargetExtractor& extractor,
                                      const Dataset& data) {
  if (!a.frames.empty()) return a.frames;
  const std::size_t n = std::min<std::size_t>(data.size(), a.count);
  std::vector<std::size_t> chosen;
  if (a.worst) {
    const ExtractionReport r = evaluateExtractor(extractor, data);
    std::vector<FrameResult> v = r.results;
    std::sort(v.begin(), v.end(), [](const FrameResult& x, const FrameResult& y) {
      return x.error.norm() > y.error.norm();
    });
    for (std::size_t i = 0; i < n; ++i) chosen.push_back(v[i].index);
  } else {
    for (std::size_t i = 0; i < n; ++i) chosen.push_back(i);
  }
  return chosen;
}

std::string captionOf(std::size_t i, const Extraction& e, const Eigen::Vector3d& truth) {
  char caption[96];
  if (e.found()) {
    std::snprintf(caption, sizeof caption, "#%zu err %.1f mm", i,
                  1e3 * (e.position.head<2>() - truth.head<2>()).norm());
  } else {
    std::snprintf(caption, sizeof caption, "#%zu %s", i, statusName(e.status));
  }
  return caption;
}

// classical: its stages for each frame and the frames with the fitted outline; cnn: the
// frames with the network's estimate. Both mark the true centre.
int runPictures(const PicturesArgs& a) {
  const Dataset data = Dataset::open(a.data);
  auto extractor = makeExtractor(a.method, data, a.background_data, a.model);
  auto* classical = dynamic_cast<ClassicalExtractor*>(extractor.get());
  std::vector<reach::png::RgbImage> grid, stages;
  for (std::size_t i : chooseFrames(a, *extractor, data)) {
    if (i >= data.size()) throw std::invalid_argument("--frames: no frame " + std::to_string(i));
    const Frame f = data.frame(i);
    if (const std::optional<Frame> empty = data.emptyFrame(i))
      extractor->setEpisodeBackground(*empty);
    const Eigen::Vector3d truth = data.labels()[i].target;
    ClassicalStages st;
    const Extraction e = classical ? classical->extractWithStages(f, &st) : extractor->extract(f);
    Marks m;
    m.extraction = &e;
    m.truth = truth;
    m.caption = captionOf(i, e, truth);
    if (classical) {
      m.outline = &st.outline;
      if (e.pixels > 0) m.centroid = st.centroid;
      stages.push_back(stagesPicture(f, st, e, truth));
    }
    grid.push_back(annotatedFrame(f, m));
  }
  std::filesystem::create_directories(a.out);
  const std::string grid_path = a.out + "/" + a.method + "_extraction.png";
  reach::png::writeFile(grid_path, tile(grid, 4));
  std::printf("pictures: %s\n", grid_path.c_str());
  if (classical) {
    const std::string stages_path = a.out + "/classical_stages.png";
    reach::png::writeFile(stages_path, tile(stages, 1));
    std::printf("          %s\n", stages_path.c_str());
  }
  return 0;
}

// Options left at these values keep defaultCascade()'s.
struct TrainArgs {
  std::vector<std::string> data;
  std::vector<std::size_t> limits;
  std::string out, locator;
  int epochs = 40, refiner_epochs = 0, batch = 32, threads = 2;
  double learning_rate = 3e-3;
  std::uint64_t seed = 1;
  bool refine = true;
  struct Network {
    std::vector<int> channels, strides;
    int head_kernel = 0, crop = 0;
    double occlusion = -1, underlay = -1;
  } net, ref;
};

void applyOverrides(const TrainArgs& a, const TrainArgs::Network& n, CnnTrainOptions& o) {
  if (!n.channels.empty()) o.network.channels = n.channels;
  if (!n.strides.empty()) o.network.strides = n.strides;
  if (o.network.channels.size() != o.network.strides.size()) {
    throw std::invalid_argument("--channels and --strides: one stride for each convolution");
  }
  if (n.head_kernel > 0) o.network.head_kernel = n.head_kernel;
  if (n.crop > 0) o.crop = n.crop;
  if (n.occlusion >= 0) o.occlusion = n.occlusion;
  if (n.underlay >= 0) o.underlay = n.underlay;
  o.batch = a.batch;
  o.threads = a.threads;
  o.learning_rate = a.learning_rate;
}

CnnLocator trainAndReport(const char* what, const TrainingSet& set, const CnnTrainOptions& o) {
  std::printf("%s: %zu frames (%dx%d), %d epochs, batch %d, %d threads\n", what, set.size(),
              o.crop ? o.crop : set.width, o.crop ? o.crop : set.height, o.epochs, o.batch,
              o.threads);
  CnnLocator net = trainCnn(set, o, [](const EpochLog& l) {
    std::printf("epoch %3d  loss %.4f  pixel error %.3f  %.1f s\n", l.epoch, l.loss, l.pixel_error,
                l.seconds);
    std::fflush(stdout);
  });
  std::printf("%s: %lld parameters, %.1f M multiply-adds per frame\n", what,
              static_cast<long long>(net.numParams()), 1e-6 * net.macsPerFrame());
  return net;
}

int runTrainCnn(const TrainArgs& a) {
  CnnCascadeOptions c = defaultCascade(a.epochs, a.seed);
  if (a.refiner_epochs > 0) c.refiner.epochs = a.refiner_epochs;
  applyOverrides(a, a.net, c.locator);
  applyOverrides(a, a.ref, c.refiner);
  TrainingSet set;
  for (std::size_t i = 0; i < a.data.size(); ++i) {
    const Dataset d = Dataset::open(a.data[i]);
    set.add(d, i < a.limits.size() ? a.limits[i] : 0);
    set.addBackgrounds(d);
  }
  const auto t0 = std::chrono::steady_clock::now();
  // The locator: trained here, or taken from a model file to give a new refiner.
  std::optional<CnnModel> model;
  if (a.locator.empty()) {
    model.emplace(trainAndReport("locator", set, c.locator));
  } else {
    model.emplace(loadCnnModel(a.locator).locator);
  }
  if (a.refine) model->refiner.emplace(trainAndReport("refiner", set, c.refiner));
  saveCnnModel(a.out, *model);
  std::printf("model: %s (trained in %.1f s)\n", a.out.c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}

struct AutoencoderArgs {
  std::vector<std::string> data;
  std::vector<std::size_t> limits;
  std::string out, test, pictures;
  AutoencoderTrainOptions options;
};

void printReconstruction(const char* what, const ReconstructionReport& r) {
  std::printf(
      "%s: %zu frames; foreground RMS %.4f (erased: %.4f), background RMS %.4f, cylinder kept in "
      "%.1f %%\n",
      what, r.frames, r.foreground_rms, r.erased_rms, r.background_rms, 100 * r.kept_share);
}

// The reconstruction report on a data set's frames (when given) and the reconstructions of
// the first frames of another beside their inputs (when a folder is given).
void reportAutoencoder(FeaturePointAutoencoder& model, const std::string& test,
                       const std::string& picture_data, const std::string& pictures,
                       double foreground_threshold) {
  if (!test.empty()) {
    FrameSet frames;
    frames.add(Dataset::open(test));
    printReconstruction("test", evaluateReconstruction(model, frames, foreground_threshold));
  }
  if (pictures.empty()) return;
  const Dataset d = Dataset::open(picture_data);
  std::vector<reach::png::RgbImage> rows;
  for (std::size_t i = 0; i < std::min<std::size_t>(8, d.size()); ++i) {
    rows.push_back(reconstructionPicture(d.frame(i), model));
  }
  std::filesystem::create_directories(pictures);
  const std::string path = pictures + "/autoencoder_reconstructions.png";
  reach::png::writeFile(path, tile(rows, 2));
  std::printf("pictures: %s\n", path.c_str());
}

int runReconstruct(const AutoencoderArgs& a) {
  FeaturePointAutoencoder model = loadAutoencoderModel(a.out, 1);
  reportAutoencoder(model, a.test, a.test, a.pictures, a.options.foreground_threshold);
  return 0;
}

int runTrainAutoencoder(const AutoencoderArgs& a) {
  FrameSet set;
  for (std::size_t i = 0; i < a.data.size(); ++i) {
    set.add(Dataset::open(a.data[i]), i < a.limits.size() ? a.limits[i] : 0);
  }
  std::printf("training on %zu frames (%dx%d, no labels), %d epochs, batch %d, %d threads\n",
              set.size(), set.width, set.height, a.options.epochs, a.options.batch,
              a.options.threads);
  FeaturePointAutoencoder model =
      trainAutoencoder(set, a.options, [](const AutoencoderEpochLog& l) {
        std::printf("epoch %3d  loss %.5f  foreground RMS %.4f (erased %.4f)  %.1f s\n", l.epoch,
                    l.loss, l.foreground_rms, l.erased_rms, l.seconds);
        std::fflush(stdout);
      });
  saveAutoencoderModel(a.out, model);
  std::printf("model: %s (%lld parameters, encoder %.1f M multiply-adds per frame)\n",
              a.out.c_str(), static_cast<long long>(model.numParams()),
              1e-6 * model.encoderMacsPerFrame());
  reportAutoencoder(model, a.test, a.test.empty() ? a.data.front() : a.test, a.pictures,
                    a.options.foreground_threshold);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reach-vision: labelled top-view frames and target extraction"};
  app.require_subcommand(1);
  Common common;
  RecordOptions rec;
  auto* dataset = app.add_subcommand("dataset", "record labelled frames from a reach-server");
  dataset->add_option("--server", common.server, "reach-server HOST:PORT (default: a local one)");
  dataset->add_option("--out", rec.out, "folder for the data set")->required();
  dataset->add_option("--frames", rec.frames, "frames to record")->check(CLI::Range(1, 10000000));
  dataset->add_option("--arm", rec.arm, "initial (q = 0, the paper's) or random (A3 poses)")
      ->check(CLI::IsMember({"initial", "random"}));
  dataset->add_option("--cylinder", rec.cylinder, "ghost or physical (the arm may topple it)")
      ->check(CLI::IsMember({"ghost", "physical"}));
  dataset->add_option("--on-side", rec.on_side, "share of cylinders laid on their side")
      ->check(CLI::Range(0.0, 1.0));
  dataset->add_option("--background", rec.background, "frames without the target")
      ->check(CLI::Range(0, 10000));
  dataset->add_option("--seed", rec.seed, "every target, pose and placement flows from it");
  dataset->add_option("--sessions", rec.sessions, "frames per batch")->check(CLI::Range(1, 256));
  dataset->add_flag("!--no-visibility", rec.visibility,
                    "skip the visible-fraction label (one render less per frame)");
  dataset
      ->add_option("--appearance", rec.appearance,
                   "none, mild or strong: each frame its own seeded draw (docs/appearance.md)")
      ->check(CLI::IsMember({"none", "mild", "strong"}));
  dataset->add_flag("--hide-camera-perturbation", rec.hide_camera,
                    "frames report the nominal camera, not the perturbed one");
  dataset->add_option("--tls-ca", common.security.tls_ca_file, "PEM CA of the server certificate");
  dataset->add_option("--token-file", common.token_file, "file with the server's token");

  ExtractArgs ex;
  auto* extract = app.add_subcommand("extract", "evaluate an extractor on a data set");
  extract->add_option("--data", ex.data, "data set folder")->required();
  extract->add_option("--background-data", ex.background_data,
                      "data set whose background frames to use (default: --data's)");
  extract->add_option("--method", ex.method, "classical or cnn")
      ->check(CLI::IsMember({"classical", "cnn"}));
  extract->add_option("--model", ex.model, "the CNN's model file (reach-vision train-cnn)");
  extract->add_option("--limit", ex.limit, "first N frames only");
  extract->add_option("--json", ex.json, "write the summary here");
  extract->add_option("--csv", ex.csv, "write every frame's result here");
  extract->add_option("--show-worst", ex.show_worst, "print the N frames with the largest errors");
  extract->add_option("--cnn-min-visible", ex.cnn.min_visible_fraction,
                      "the CNN declines frames it sees less of than this share of the cylinder");
  extract->add_option("--cnn-max-spread", ex.cnn.max_spread,
                      "the CNN declines frames its attention spreads over more pixels than this");
  extract->add_option("--cnn-max-contradicted", ex.cnn.max_contradicted_share,
                      "the CNN declines frames where more than this share of the blue pixels "
                      "lie outside the cylinder it places, or of its inside shows bare table");
  TrainArgs tr;
  auto* train = app.add_subcommand("train-cnn", "train the CNN extractor on data sets");
  train->add_option("--data", tr.data, "data set folders (their frames and backgrounds)")
      ->required();
  train->add_option("--limit", tr.limits, "first N frames of each --data (0: all)");
  train->add_option("--out", tr.out, "model file to write")->required();
  train->add_option("--epochs", tr.epochs, "the locator's epochs")->check(CLI::Range(1, 100000));
  train->add_option("--refiner-epochs", tr.refiner_epochs, "0: three times --epochs")
      ->check(CLI::Range(0, 100000));
  train->add_option("--batch", tr.batch)->check(CLI::Range(1, 4096));
  train->add_option("--lr", tr.learning_rate, "initial learning rate");
  train->add_option("--threads", tr.threads)->check(CLI::Range(1, 16));
  train->add_option("--seed", tr.seed);
  train->add_flag("--refine,!--no-refine", tr.refine,
                  "train the refiner too: a second locator on crops around the cylinder");
  train->add_option("--locator", tr.locator, "model file whose locator to keep (a new refiner)");
  for (auto [prefix, n] :
       {std::pair<std::string, TrainArgs::Network*>{"", &tr.net}, {"refiner-", &tr.ref}}) {
    const std::string who = prefix.empty() ? "the locator" : "the refiner";
    train->add_option("--" + prefix + "channels", n->channels,
                      who + "'s 3x3 convolutions: output channels of each");
    train->add_option("--" + prefix + "strides", n->strides, who + "'s strides (1 or 2)");
    train->add_option("--" + prefix + "head-kernel", n->head_kernel, who + "'s heads' kernel (odd)")
        ->check(CLI::Range(1, 15));
    train
        ->add_option("--" + prefix + "occlusion", n->occlusion,
                     who + ": share of whole cylinders with an arm drawn over part of them")
        ->check(CLI::Range(0.0, 1.0));
    train
        ->add_option("--" + prefix + "underlay", n->underlay,
                     who + ": share of whole cylinders with an arm drawn behind them")
        ->check(CLI::Range(0.0, 1.0));
  }
  train->add_option("--crop", tr.ref.crop, "the refiner's crop, pixels")
      ->check(CLI::Range(8, 4096));

  AutoencoderArgs ae;
  auto* autoencoder =
      app.add_subcommand("train-autoencoder", "train the feature-point autoencoder (no labels)");
  autoencoder->add_option("--data", ae.data, "data set folders (their frames only)")->required();
  autoencoder->add_option("--limit", ae.limits, "first N frames of each --data (0: all)");
  autoencoder->add_option("--out", ae.out, "model file to write")->required();
  autoencoder->add_option("--test", ae.test, "data set to report the reconstruction on");
  autoencoder->add_option("--pictures", ae.pictures, "folder for reconstructions beside inputs");
  autoencoder->add_option("--epochs", ae.options.epochs)->check(CLI::Range(1, 100000));
  autoencoder->add_option("--batch", ae.options.batch)->check(CLI::Range(1, 4096));
  autoencoder->add_option("--lr", ae.options.learning_rate, "initial learning rate");
  autoencoder->add_option("--threads", ae.options.threads)->check(CLI::Range(1, 16));
  autoencoder->add_option("--seed", ae.options.seed);
  autoencoder->add_option("--points", ae.options.network.points, "feature points (latent / 2)")
      ->check(CLI::Range(1, 64));
  autoencoder
      ->add_option("--foreground-weight", ae.options.foreground_weight,
                   "extra weight of pixels unlike the background (0: a plain loss)")
      ->check(CLI::Range(0.0, 1e4));

  AutoencoderArgs rc;
  auto* reconstruct = app.add_subcommand(
      "reconstruct", "an autoencoder's reconstructions and feature points on a data set");
  reconstruct->add_option("--model", rc.out, "autoencoder model (e.g. RUN/autoencoder.bin)")
      ->required();
  reconstruct->add_option("--data", rc.test, "data set folder")->required();
  reconstruct->add_option("--pictures", rc.pictures, "folder for the picture");

  PicturesArgs pic;
  auto* pictures = app.add_subcommand("pictures", "the classical stages drawn for some frames");
  pictures->add_option("--data", pic.data, "data set folder")->required();
  pictures->add_option("--background-data", pic.background_data, "data set with the background");
  pictures->add_option("--out", pic.out, "folder for the pictures")->required();
  pictures->add_option("--frames", pic.frames, "frame indices (default: the first --count)");
  pictures->add_option("--count", pic.count, "how many frames")->check(CLI::Range(1, 64));
  pictures->add_flag("--worst", pic.worst, "the frames with the largest errors");
  pictures->add_option("--method", pic.method, "classical or cnn")
      ->check(CLI::IsMember({"classical", "cnn"}));
  pictures->add_option("--model", pic.model, "the CNN's model file");
  Common grid_common;
  AppearanceGridOptions grid;
  std::string grid_out;
  auto* appearance_grid = app.add_subcommand(
      "appearance-grid", "frames of the same episodes under none, mild and strong, one row each");
  appearance_grid->add_option("--server", grid_common.server,
                              "reach-server HOST:PORT (default: a local one)");
  appearance_grid->add_option("--out", grid_out, "the PNG to write")->required();
  appearance_grid->add_option("--columns", grid.columns, "episodes per row")
      ->check(CLI::Range(1, 16));
  appearance_grid->add_option("--seed", grid.seed, "the episodes and their draws");
  appearance_grid->add_option("--tls-ca", grid_common.security.tls_ca_file,
                              "PEM CA of the server certificate");
  appearance_grid->add_option("--token-file", grid_common.token_file,
                              "file with the server's token");
  CLI11_PARSE(app, argc, argv);
  try {
    if (*dataset) return runDataset(common, rec);
    if (*extract) return runExtract(ex);
    if (*pictures) return runPictures(pic);
    if (*appearance_grid) return runAppearanceGrid(grid_common, grid, grid_out);
    if (*train) return runTrainCnn(tr);
    if (*autoencoder) return runTrainAutoencoder(ae);
    if (*reconstruct) return runReconstruct(rc);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "reach-vision: %s\n", e.what());
    return 1;
  }
  return 0;
}
