#include "frame_recorder.h"

#include <google/protobuf/util/json_util.h>
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <thread>
#include <vector>

#include "reach/common/action_space.h"
#include "reach/common/png.h"
#include "reach/common/rng.h"
#include "reach/common/rpc_channel.h"
#include "reach/v1/reach.grpc.pb.h"
#include "reach/vision/cylinder_silhouette.h"
#include "reach/vision/dataset.h"
#include "reach/vision/rpc_frames.h"

namespace reach::vision {
namespace {

namespace v1 = reach::v1;

// The cylinder counts as lying once its axis tilts more than this (the server's toppled test).
const double kLyingCos = std::cos(30.0 * std::numbers::pi / 180.0);
constexpr std::uint64_t kSessionStream = 11;

Eigen::Vector3d vec(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }

// Pixel centres inside the outline, also those beyond the image's edges.
int pixelsInside(const ConvexPolygon& outline) {
  int n = 0;
  const int c0 = static_cast<int>(std::floor(outline.lower().x())) - 1;
  const int r0 = static_cast<int>(std::floor(outline.lower().y())) - 1;
  const int c1 = static_cast<int>(std::ceil(outline.upper().x())) + 1;
  const int r1 = static_cast<int>(std::ceil(outline.upper().y())) + 1;
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c) n += outline.signedDistance({c + 0.5, r + 0.5}) < 0;
  return n;
}

int differingPixels(const std::vector<std::uint8_t>& a, const std::string& b) {
  int n = 0;
  for (std::size_t p = 0; p + 2 < a.size() && p + 2 < b.size(); p += 3)
    n += std::memcmp(a.data() + p, b.data() + p, 3) != 0;
  return n;
}

// Where the ray o + t d (t > 0) first meets the closed cylinder; +inf if it misses.
double rayHitsCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const CylinderPose& c,
                       const CylinderGeometry& g) {
  const double h = 0.5 * g.length, r2 = g.radius * g.radius;
  const Eigen::Vector3d p = o - c.centre;
  const double pa = p.dot(c.axis), da = d.dot(c.axis);
  const Eigen::Vector3d pp = p - pa * c.axis, dp = d - da * c.axis;
  double best = std::numeric_limits<double>::infinity();
  const double qa = dp.squaredNorm(), qb = 2 * pp.dot(dp), qc = pp.squaredNorm() - r2;
  const double disc = qb * qb - 4 * qa * qc;
  if (qa > 0 && disc >= 0) {
    for (double t : {(-qb - std::sqrt(disc)) / (2 * qa), (-qb + std::sqrt(disc)) / (2 * qa)}) {
      if (t > 0 && std::abs(pa + t * da) <= h) best = std::min(best, t);
    }
  }
  if (da != 0) {
    for (double end : {-h, h}) {
      const double t = (end - pa) / da;
      if (t > 0 && (pp + t * dp).squaredNorm() <= r2) best = std::min(best, t);
    }
  }
  return best;
}

// The target's share that the frame shows: of the pixels (inside or beyond the image) whose
// ray meets the cylinder, those whose rendered depth is the cylinder's. One render gives it,
// where comparing with a frame without the target would also count the target's shadow.
double visibleByDepth(const v1::CameraResponse& frame, const CameraView& view,
                      const CylinderGeometry& g, const CylinderPose& pose,
                      const ConvexPolygon& outline) {
  // m: the mesh's facets, seen at a grazing angle on the side, lie a few mm off along the ray
  constexpr double kDepthTolerance = 1e-2;
  // Rays that only graze the rim may pass the mesh's inscribed facets: they do not count.
  constexpr double kRimMargin = 5e-4;  // m
  CylinderGeometry inner = g;
  inner.radius -= kRimMargin;
  const Intrinsics& k = view.intrinsics;
  const Eigen::Matrix3d rot = view.world_from_camera.linear();
  const Eigen::Vector3d eye = view.world_from_camera.translation();
  const std::string& depth = frame.depth();
  int hits = 0, seen = 0;
  const int c0 = static_cast<int>(std::floor(outline.lower().x())) - 1;
  const int r0 = static_cast<int>(std::floor(outline.lower().y())) - 1;
  const int c1 = static_cast<int>(std::ceil(outline.upper().x())) + 1;
  const int r1 = static_cast<int>(std::ceil(outline.upper().y())) + 1;
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      const Eigen::Vector3d ray((c + 0.5 - k.cx) / k.fx, (r + 0.5 - k.cy) / k.fy, 1.0);
      const Eigen::Vector3d dir = rot * ray;
      if (!std::isfinite(rayHitsCylinder(eye, dir, pose, inner))) continue;
      const double t = rayHitsCylinder(eye, dir, pose, g);  // = depth: the ray's z is 1
      ++hits;
      if (c < 0 || r < 0 || c >= view.width || r >= view.height) continue;
      const std::size_t at = 4 * (static_cast<std::size_t>(r) * view.width + c);
      if (at + 4 > depth.size()) continue;
      float z = 0;
      std::memcpy(&z, depth.data() + at, 4);
      seen += std::abs(z - t) < kDepthTolerance;
    }
  }
  return hits > 0 ? static_cast<double>(seen) / hits : 0.0;
}

class Recorder {
 public:
  Recorder(const std::string& server, const rpc::ClientSecurity& security, RecordOptions o)
      : security_(security), o_(std::move(o)) {
    stub_ = v1::ReachSim::NewStub(rpc::makeChannel(server, security));
    v1::GetSpecRequest req;
    call("GetSpec", [&](grpc::ClientContext* c) { return stub_->GetSpec(c, req, &spec_); });
    geometry_ = {spec_.table().cylinder_radius(), spec_.table().cylinder_length(),
                 spec_.table().surface_z()};
    for (const auto& a : spec_.action_spaces()) {
      if (a.name() != "A3" || a.low_size() != kArmJoints || a.high_size() != kArmJoints) continue;
      for (int j = 0; j < kArmJoints; ++j) {
        low_[j] = a.low(j);
        high_[j] = a.high(j);
      }
      have_a3_ = true;
    }
    if (o_.arm == "random" && !have_a3_) throw std::runtime_error("the server has no A3 space");
  }

  RecordStats run(const std::function<void(int)>& progress) {
    const auto t0 = std::chrono::steady_clock::now();
    const int threads = o_.sessions >= 2 ? 2 : 1;
    const int per_thread = std::max(1, o_.sessions / threads);
    std::vector<std::vector<std::string>> ids(threads);
    for (int t = 0; t < threads; ++t)
      for (int k = 0; k < per_thread; ++k) ids[t].push_back(createSession(t * per_thread + k));
    recordBackground(ids[0].front());
    std::atomic<int> done{0};
    std::atomic<bool> failed{false};
    std::exception_ptr failure;
    std::mutex failure_mu;
    const int waves = (o_.frames + per_thread - 1) / per_thread;
    // Waves are dealt to the threads in turn, not taken as they come: each session then sees
    // the same episodes in the same order in every recording (a physical cylinder's episode
    // is only reproducible given the session's history).
    const auto work = [&](int t) {
      try {
        for (int w = t; w < waves && !failed; w += threads) {
          const int first = w * per_thread;
          const int count = std::min(per_thread, o_.frames - first);
          recordWave(ids[t], first, count);
          const int d = done += count;
          if (progress) progress(d);
        }
      } catch (...) {
        std::lock_guard lock(failure_mu);
        if (!failure) failure = std::current_exception();
        failed = true;
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
    work(0);
    for (auto& th : pool) th.join();
    for (const auto& group : ids)
      for (const auto& id : group) closeSession(id);
    if (failure) std::rethrow_exception(failure);
    writer_->finish();
    RecordStats stats;
    stats.frames = o_.frames;
    stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return stats;
  }

 private:
  template <class F>
  void call(const char* rpc, F&& f) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    rpc::authorize(ctx, security_);
    const grpc::Status st = f(&ctx);
    if (!st.ok()) {
      throw std::runtime_error(std::string(rpc) + " failed: " + st.error_message() + " (code " +
                               std::to_string(st.error_code()) + ")");
    }
  }

  std::string createSession(int k) {
    v1::CreateSessionRequest req;
    req.set_seed(Rng::derived(o_.seed, kSessionStream + k).next());
    req.mutable_options()->set_physical_cylinder(o_.cylinder == "physical");
    if (randomised()) {
      v1::AppearanceOptions* a = req.mutable_options()->mutable_appearance();
      a->set_preset(o_.appearance == "mild" ? v1::APPEARANCE_PRESET_MILD
                                            : v1::APPEARANCE_PRESET_STRONG);
      a->set_redraw_per_reset(true);
      // Hidden here, not on the server: the frames are the same either way, and the labels
      // (the visible share, the draw) need the camera that really took each frame.
    }
    v1::CreateSessionResponse resp;
    call("CreateSession",
         [&](grpc::ClientContext* c) { return stub_->CreateSession(c, req, &resp); });
    return resp.session_id();
  }
  void closeSession(const std::string& id) {
    v1::CloseSessionRequest req;
    req.set_session_id(id);
    v1::CloseSessionResponse resp;
    grpc::ClientContext ctx;
    rpc::authorize(ctx, security_);
    stub_->CloseSession(&ctx, req, &resp);  // best effort
  }

  // Frames without the target at the initial pose; the first one also gives the camera.
  void recordBackground(const std::string& id) {
    const int n = std::max(1, o_.background);
    for (int i = 0; i < n; ++i) {
      v1::BatchStepRequest req;
      v1::BatchItem* item = req.add_items();
      item->set_session_id(id);
      item->set_reset(true);
      item->mutable_reset_request()->set_seed(Rng::derived(o_.seed, 1u << 30).next() + i);
      item->mutable_camera()->set_hide_target(true);
      item->mutable_camera()->set_encoding(v1::IMAGE_ENCODING_PNG);
      v1::BatchStepResponse resp;
      call("BatchStep", [&](grpc::ClientContext* c) { return stub_->BatchStep(c, req, &resp); });
      const v1::CameraResponse& cam = resp.results(0).camera();
      if (i == 0) {
        DatasetInfo info;
        // Under an appearance every frame has its own camera; the data set's is the nominal one.
        info.view = randomised() ? nominalView() : viewOf(cam);
        info.geometry = geometry_;
        info.arm = o_.arm;
        info.cylinder = o_.cylinder;
        info.on_side_fraction = o_.on_side;
        info.seed = o_.seed;
        info.server_version = spec_.server_version();
        info.appearance = o_.appearance;
        info.camera_hidden = o_.hide_camera;
        view_ = info.view;
        writer_ = std::make_unique<DatasetWriter>(o_.out, info);
      }
      if (o_.background > 0) writer_->addBackground(static_cast<std::size_t>(i), cam.rgb());
    }
  }

  // One frame per session: reset (seeded by the frame's index), arm moved if asked, frame.
  void recordWave(const std::vector<std::string>& ids, int first, int count) {
    v1::BatchStepRequest req;
    for (int k = 0; k < count; ++k) {
      Rng rng = Rng::derived(o_.seed, static_cast<std::uint64_t>(first + k));
      v1::BatchItem* item = req.add_items();
      item->set_session_id(ids[k]);
      item->set_reset(true);
      item->mutable_reset_request()->set_seed(rng.next());
      if (rng.uniform() < o_.on_side)
        item->mutable_reset_request()->set_placement(v1::CYLINDER_PLACEMENT_ON_SIDE);
      if (o_.arm == "random") {
        item->set_execute(true);
        for (int j = 0; j < kArmJoints; ++j)
          item->mutable_execute_request()->add_joint_targets(rng.uniform(low_[j], high_[j]));
      }
      item->mutable_camera()->set_encoding(v1::IMAGE_ENCODING_PNG);
      item->mutable_camera()->set_depth(randomised() && o_.visibility);
    }
    v1::BatchStepResponse resp;
    call("BatchStep", [&](grpc::ClientContext* c) { return stub_->BatchStep(c, req, &resp); });
    // With an appearance: the episode's frame without the target, as the camera saw it; the
    // visible fraction comes from the frame's depth.
    v1::BatchStepResponse empty, hidden;
    if (randomised()) empty = renderAll(ids, count, /*hide=*/true, true);
    if (o_.visibility && !randomised()) hidden = renderAll(ids, count, true, false);
    SilhouetteProjector projector;
    ConvexPolygon outline;
    for (int k = 0; k < count; ++k) {
      const v1::BatchItemResult& r = resp.results(k);
      const v1::Observation& obs = r.has_step() ? r.step().observation() : r.reset_observation();
      FrameLabel label;
      CameraView true_view;
      label.seed = req.items(k).reset_request().seed();
      label.target = vec(obs.cylinder());
      label.axis = vec(obs.cylinder_axis());
      label.lying = std::abs(label.axis.z()) < kLyingCos;
      label.arm_moved = o_.arm == "random";
      for (int j = 0; j < kArmJoints && j < obs.joint_positions_size(); ++j)
        label.q[j] = obs.joint_positions(j);
      if (randomised()) {
        label.view = viewOf(r.camera());
        true_view = *label.view;
        if (o_.hide_camera) label.view = view_;
        google::protobuf::util::JsonPrintOptions compact;
        compact.preserve_proto_field_names = true;
        if (!google::protobuf::util::MessageToJsonString(r.camera().appearance(), &label.appearance,
                                                         compact)
                 .ok())
          throw std::runtime_error("the frame's appearance does not convert to JSON");
      }
      if (o_.visibility && randomised()) {
        const CylinderPose pose{label.target, label.axis};
        projector.project(true_view, geometry_, pose, &outline);
        label.visible_fraction = visibleByDepth(r.camera(), true_view, geometry_, pose, outline);
      } else if (o_.visibility) {
        const png::RgbImage shown = png::decode(r.camera().rgb());
        const std::string& without = hidden.results(k).camera().rgb();
        projector.project(view_, geometry_, {label.target, label.axis}, &outline);
        const int full = pixelsInside(outline);
        const int differing = differingPixels(shown.rgb, without);
        label.visible_fraction = full > 0 ? std::min(1.0, double(differing) / full) : 0.0;
      } else {
        label.visible_fraction = -1.0;  // not measured
      }
      const std::string no_empty;
      writer_->addFrame(static_cast<std::size_t>(first + k), std::move(label), r.camera().rgb(),
                        randomised() ? empty.results(k).camera().rgb() : no_empty);
    }
  }

  bool randomised() const { return o_.appearance != "none"; }

  // The camera of the server's defaults, before any perturbation.
  CameraView nominalView() const {
    const v1::CameraDefaults& c = spec_.camera();
    CameraParams p;
    p.width = static_cast<int>(c.width());
    p.height = static_cast<int>(c.height());
    p.fov_y = c.fov_y_rad();
    p.eye = vec(c.eye());
    p.look_at = vec(c.look_at());
    p.up = vec(c.up());
    return viewOf(p);
  }

  // One frame from each of the first count sessions.
  v1::BatchStepResponse renderAll(const std::vector<std::string>& ids, int count, bool hide,
                                  bool png) {
    v1::BatchStepRequest req;
    for (int k = 0; k < count; ++k) {
      v1::BatchItem* item = req.add_items();
      item->set_session_id(ids[k]);
      item->mutable_camera()->set_hide_target(hide);
      if (png) item->mutable_camera()->set_encoding(v1::IMAGE_ENCODING_PNG);
    }
    v1::BatchStepResponse resp;
    call("BatchStep", [&](grpc::ClientContext* c) { return stub_->BatchStep(c, req, &resp); });
    return resp;
  }

  std::unique_ptr<v1::ReachSim::Stub> stub_;
  rpc::ClientSecurity security_;
  RecordOptions o_;
  v1::Spec spec_;
  CylinderGeometry geometry_;
  CameraView view_;
  std::array<double, kArmJoints> low_{}, high_{};
  bool have_a3_ = false;
  std::unique_ptr<DatasetWriter> writer_;
};

void check(const RecordOptions& o) {
  const auto bad = [](const std::string& what) { throw std::invalid_argument(what); };
  if (o.out.empty()) bad("--out: give the folder for the data set");
  if (o.frames < 1 || o.frames > 10'000'000) bad("--frames must be in [1, 10000000]");
  if (o.arm != "initial" && o.arm != "random") bad("--arm must be initial or random");
  if (o.cylinder != "ghost" && o.cylinder != "physical")
    bad("--cylinder must be ghost or physical");
  if (!(o.on_side >= 0.0 && o.on_side <= 1.0)) bad("--on-side must be a share in [0, 1]");
  if (o.background < 0 || o.background > 10000) bad("--background must be in [0, 10000]");
  if (o.sessions < 1 || o.sessions > 256) bad("--sessions must be in [1, 256]");
  if (o.appearance != "none" && o.appearance != "mild" && o.appearance != "strong")
    bad("--appearance must be none, mild or strong");
  if (o.hide_camera && o.appearance == "none")
    bad("--hide-camera-perturbation needs --appearance mild or strong (none does not move it)");
}

}  // namespace

RecordStats recordDataset(const std::string& server, const rpc::ClientSecurity& security,
                          const RecordOptions& options, const std::function<void(int)>& progress) {
  check(options);
  Recorder recorder(server, security, options);
  return recorder.run(progress);
}

}  // namespace reach::vision
