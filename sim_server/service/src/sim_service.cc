#include "reach/service/sim_service.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "appearance_convert.h"
#include "camera_renderer.h"
#include "proto_convert.h"
#include "reach/common/rpc_settings.h"
#include "reach/sim/sim_error.h"
#include "request_validation.h"
#include "session_manager.h"
#include "thread_pool.h"

namespace reach::service {
namespace {

grpc::Status fromSimError(const sim::SimError& e) {
  switch (e.code()) {
    case sim::SimError::Code::kInvalidArgument:
      return {grpc::StatusCode::INVALID_ARGUMENT, e.what()};
    case sim::SimError::Code::kFailedPrecondition:
      return {grpc::StatusCode::FAILED_PRECONDITION, e.what()};
    case sim::SimError::Code::kOutOfRange:
      return {grpc::StatusCode::OUT_OF_RANGE, e.what()};
    case sim::SimError::Code::kInternal:
      break;
  }
  return {grpc::StatusCode::INTERNAL, e.what()};
}

// The RPC boundary: nothing a request triggers may take the server down.
template <class F>
grpc::Status guarded(const char* rpc, F&& body) {
  try {
    return body();
  } catch (const sim::SimError& e) {
    return fromSimError(e);
  } catch (const std::exception& e) {
    spdlog::error("{}: internal error: {}", rpc, e.what());
    return {grpc::StatusCode::INTERNAL,
            std::string(rpc) + " failed inside the server: " + e.what()};
  } catch (...) {
    spdlog::error("{}: unknown internal error", rpc);
    return {grpc::StatusCode::INTERNAL, std::string(rpc) + " failed inside the server"};
  }
}

grpc::Status notReset(const std::string& where) {
  return {grpc::StatusCode::FAILED_PRECONDITION,
          where +
              "session has not been reset yet; call Reset (or set reset in the batch item) "
              "before Execute"};
}

std::string itemField(int i) { return "items[" + std::to_string(i) + "]"; }

// What one batch item does, decided during validation.
// The trajectory rate against the session's physics rate and timeout (they differ per session).
grpc::Status checkTrajectory(const sim::SimWorld& world, const v1::ExecuteRequest& req,
                             const std::string& field, sim::ExecuteOptions* out) {
  try {
    world.trajectoryInterval(req.trajectory_rate_hz());
  } catch (const sim::SimError& e) {
    const std::string name = field.empty() ? "" : field + ".";
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, name + e.what());
  }
  out->trajectory_rate_hz = req.trajectory_rate_hz();
  return grpc::Status::OK;
}

struct BatchWork {
  std::shared_ptr<Session> session;
  sim::ResetSpec reset;
  sim::ResetSpec reset_after;
  sim::TargetKind kind = sim::TargetKind::kAbsolute;
  sim::ExecuteOptions execute;
  CameraParams camera;
  grpc::Status status;
};

}  // namespace

struct SimService::Impl {
  Impl(std::shared_ptr<const sim::RobotModel> m, std::shared_ptr<const sim::SceneConfig> s,
       const ServiceConfig& c)
      : model(std::move(m)),
        scene(std::move(s)),
        config(c),
        sessions(c.max_sessions, std::chrono::milliseconds(static_cast<long long>(
                                     std::max(0.0, c.idle_timeout_s) * 1000.0))),
        pool(c.batch_threads),
        camera(c.renderer) {
    fillSpec(*model, *scene, {c.max_sessions, c.idle_timeout_s, c.max_batch_items}, &spec);
  }

  grpc::Status lookup(const std::string& id, const std::string& field,
                      std::shared_ptr<Session>* out) {
    if (auto st = validateSessionId(id, field); !st.ok()) return st;
    auto found = sessions.find(id);
    if (found.lookup == SessionManager::Lookup::kExpired) {
      return {grpc::StatusCode::NOT_FOUND, "session " + id + " expired after " +
                                               std::to_string(config.idle_timeout_s) +
                                               " s without a call; create a new session"};
    }
    if (!found.session) {
      return {grpc::StatusCode::NOT_FOUND,
              "session " + id +
                  " is unknown (closed, never created, or from another server run); "
                  "create one with CreateSession"};
    }
    *out = std::move(found.session);
    return grpc::Status::OK;
  }

  grpc::Status validateItem(const v1::BatchItem& item, int i, std::string& field, BatchWork& w);
  grpc::Status validateBatch(const v1::BatchStepRequest& req, std::vector<BatchWork>& work);
  void runItem(const v1::BatchItem& item, BatchWork& w, v1::BatchItemResult* result);
  // The caller holds session.mu.
  grpc::Status render(Session& session, const CameraParams& params, const v1::CameraRequest& req,
                      v1::CameraResponse* resp) {
    session.shapes.clear();
    sim::SimWorld& world = *session.world;
    world.visualShapes(session.shapes, !req.hide_target());
    const sim::AppearanceOptions& options = world.options().appearance;
    FrameSpec frame;
    frame.taken = frame.reported = params;
    if (!options.enabled()) return camera.render(session.shapes, frame, req, resp);
    const sim::Appearance& a = world.appearance();
    // The camera on its mount is the one that moves; a custom pose is a virtual camera.
    if (!req.custom_pose()) frame.taken = sim::perturbCamera(params, a.camera);
    if (!options.hide_camera_perturbation) frame.reported = frame.taken;
    frame.lighting = a.lighting;
    frame.noise_seed = world.nextFrameSeed();
    if (!req.ideal()) frame.sensor = a.sensor;
    if (auto st = camera.render(session.shapes, frame, req, resp); !st.ok()) return st;
    toProto(a, options.hide_camera_perturbation, frame.noise_seed, resp->mutable_appearance());
    return grpc::Status::OK;
  }

  std::shared_ptr<const sim::RobotModel> model;
  std::shared_ptr<const sim::SceneConfig> scene;
  ServiceConfig config;
  v1::Spec spec;
  SessionManager sessions;
  ThreadPool pool;
  CameraRenderer camera;
};

SimService::SimService(std::shared_ptr<const sim::RobotModel> model,
                       std::shared_ptr<const sim::SceneConfig> scene, const ServiceConfig& config)
    : impl_(std::make_unique<Impl>(std::move(model), std::move(scene), config)) {}

SimService::~SimService() = default;

std::size_t SimService::maxResponseBytes() const {
  return rpc::responseBytesForFrame(static_cast<std::size_t>(impl_->scene->max_camera_width),
                                    static_cast<std::size_t>(impl_->scene->max_camera_height));
}

grpc::Status SimService::GetSpec(grpc::ServerContext*, const v1::GetSpecRequest*, v1::Spec* resp) {
  return guarded("GetSpec", [&] {
    *resp = impl_->spec;
    return grpc::Status::OK;
  });
}

grpc::Status SimService::CreateSession(grpc::ServerContext*, const v1::CreateSessionRequest* req,
                                       v1::CreateSessionResponse* resp) {
  return guarded("CreateSession", [&]() -> grpc::Status {
    sim::SessionOptions options;
    if (auto st = validateSessionOptions(req->options(), *impl_->scene, &options); !st.ok()) {
      return st;
    }
    const auto exhausted = [&] {
      return grpc::Status{grpc::StatusCode::RESOURCE_EXHAUSTED,
                          "the server already holds its limit of " +
                              std::to_string(impl_->sessions.maxSessions()) +
                              " sessions; close one (CloseSession) or wait for idle ones to "
                              "expire"};
    };
    // Checked before building a world, and again when adding it (another call may race).
    if (impl_->sessions.size() >= impl_->sessions.maxSessions()) return exhausted();
    auto world = std::make_unique<sim::SimWorld>(impl_->model, impl_->scene, options, req->seed());
    const sim::SessionOptions resolved = world->options();
    auto session = impl_->sessions.add(std::move(world));
    if (!session) return exhausted();
    resp->set_session_id(session->id);
    toProto(resolved, resp->mutable_options());
    spdlog::debug("session {} created (seed {})", session->id, req->seed());
    return grpc::Status::OK;
  });
}

grpc::Status SimService::CloseSession(grpc::ServerContext*, const v1::CloseSessionRequest* req,
                                      v1::CloseSessionResponse*) {
  return guarded("CloseSession", [&]() -> grpc::Status {
    std::shared_ptr<Session> session;
    if (auto st = impl_->lookup(req->session_id(), "", &session); !st.ok()) return st;
    // Wait for a call in flight on this session, so Close means "no more effects".
    std::lock_guard lock(session->mu);
    impl_->sessions.close(session->id);
    return grpc::Status::OK;
  });
}

grpc::Status SimService::Reset(grpc::ServerContext*, const v1::ResetRequest* req,
                               v1::ResetResponse* resp) {
  return guarded("Reset", [&]() -> grpc::Status {
    sim::ResetSpec spec;
    if (auto st = validateReset(*req, *impl_->scene, "", &spec); !st.ok()) return st;
    std::shared_ptr<Session> session;
    if (auto st = impl_->lookup(req->session_id(), "", &session); !st.ok()) return st;
    std::lock_guard lock(session->mu);
    toProto(session->world->reset(spec), resp->mutable_observation());
    session->touch();
    return grpc::Status::OK;
  });
}

grpc::Status SimService::Execute(grpc::ServerContext*, const v1::ExecuteRequest* req,
                                 v1::ExecuteResponse* resp) {
  return guarded("Execute", [&]() -> grpc::Status {
    sim::TargetKind kind{};
    if (auto st = validateExecute(*req, *impl_->model, "", &kind); !st.ok()) return st;
    std::shared_ptr<Session> session;
    if (auto st = impl_->lookup(req->session_id(), "", &session); !st.ok()) return st;
    std::lock_guard lock(session->mu);
    if (!session->world->hasReset()) return notReset("");
    sim::ExecuteOptions options;
    if (auto st = checkTrajectory(*session->world, *req, "", &options); !st.ok()) return st;
    const auto& t = req->joint_targets();
    toProto(session->world->execute(std::span<const double>(t.data(), t.size()), kind, options),
            resp->mutable_result());
    session->touch();
    return grpc::Status::OK;
  });
}

grpc::Status SimService::Observe(grpc::ServerContext*, const v1::ObserveRequest* req,
                                 v1::ObserveResponse* resp) {
  return guarded("Observe", [&]() -> grpc::Status {
    std::shared_ptr<Session> session;
    if (auto st = impl_->lookup(req->session_id(), "", &session); !st.ok()) return st;
    std::lock_guard lock(session->mu);
    toProto(session->world->observe(), resp->mutable_observation());
    return grpc::Status::OK;
  });
}

grpc::Status SimService::Camera(grpc::ServerContext*, const v1::CameraRequest* req,
                                v1::CameraResponse* resp) {
  return guarded("Camera", [&]() -> grpc::Status {
    CameraParams params;
    if (auto st = validateCamera(*req, *impl_->scene, "", &params); !st.ok()) return st;
    std::shared_ptr<Session> session;
    if (auto st = impl_->lookup(req->session_id(), "", &session); !st.ok()) return st;
    std::lock_guard lock(session->mu);
    return impl_->render(*session, params, *req, resp);
  });
}

grpc::Status SimService::Impl::validateItem(const v1::BatchItem& item, int i, std::string& field,
                                            BatchWork& w) {
  const auto prefix = [&](const char* sub) -> std::string_view {
    field.assign("items[").append(std::to_string(i)).append("]");
    if (*sub) field.append(".").append(sub);
    return field;
  };
  if (item.reset_after() && !item.execute()) {
    return invalidArgument(itemField(i) +
                           ".reset_after needs execute; to only reset, set reset instead");
  }
  if (!item.reset() && !item.execute() && !item.has_camera()) {
    return invalidArgument(itemField(i) + " does nothing; set reset, execute and/or camera");
  }
  if (item.reset_after() && item.reset()) {
    return invalidArgument(itemField(i) +
                           " sets both reset and reset_after; reset_observation can hold only "
                           "one of them");
  }
  if (item.reset()) {
    if (auto st = validateReset(item.reset_request(), *scene, prefix("reset_request"), &w.reset);
        !st.ok()) {
      return st;
    }
  }
  if (item.reset_after()) {
    if (auto st = validateReset(item.reset_after_request(), *scene, prefix("reset_after_request"),
                                &w.reset_after);
        !st.ok()) {
      return st;
    }
  }
  if (item.has_camera()) {
    if (auto st = validateCamera(item.camera(), *scene, prefix("camera"), &w.camera); !st.ok()) {
      return st;
    }
  }
  if (item.execute()) {
    return validateExecute(item.execute_request(), *model, prefix("execute_request"), &w.kind);
  }
  return grpc::Status::OK;
}

grpc::Status SimService::Impl::validateBatch(const v1::BatchStepRequest& req,
                                             std::vector<BatchWork>& work) {
  const int n = req.items_size();
  if (n == 0) return invalidArgument("items is empty; a batch needs at least one item");
  if (static_cast<std::size_t>(n) > config.max_batch_items) {
    return invalidArgument("items has " + std::to_string(n) + " entries; the limit is " +
                           std::to_string(config.max_batch_items) + " (Spec.max_batch_items)");
  }
  work.resize(static_cast<std::size_t>(n));
  // One buffer for the field prefixes ("items[7].reset_request"), so that validating a
  // good batch does not allocate per item.
  std::string field;
  field.reserve(64);
  for (int i = 0; i < n; ++i) {
    const auto& item = req.items(i);
    if (auto st = validateItem(item, i, field, work[i]); !st.ok()) return st;
    for (int j = 0; j < i; ++j) {
      if (item.session_id() == req.items(j).session_id()) {
        return invalidArgument(itemField(i) + ".session_id repeats " + itemField(j) +
                               "; a batch may name each session once");
      }
    }
  }
  std::size_t frame_bytes = 0;
  for (int i = 0; i < n; ++i) {
    if (req.items(i).has_camera()) {
      frame_bytes += rpc::responseBytesForFrame(static_cast<std::size_t>(work[i].camera.width),
                                                static_cast<std::size_t>(work[i].camera.height));
    }
  }
  if (frame_bytes > 0) {
    if (auto st = camera.available(); !st.ok()) return st;
  }
  if (frame_bytes > rpc::kMaxResponseBytes) {
    return invalidArgument("the batch's camera frames need up to " + std::to_string(frame_bytes) +
                           " bytes, more than one reply may carry (" +
                           std::to_string(rpc::kMaxResponseBytes) +
                           "); ask for smaller frames or split the batch");
  }
  for (int i = 0; i < n; ++i) {
    if (auto st = lookup(req.items(i).session_id(), itemField(i), &work[i].session); !st.ok()) {
      return st;
    }
    if (!req.items(i).execute()) continue;
    if (auto st = checkTrajectory(*work[i].session->world, req.items(i).execute_request(),
                                  itemField(i) + ".execute_request", &work[i].execute);
        !st.ok()) {
      return st;
    }
  }
  return grpc::Status::OK;
}

void SimService::Impl::runItem(const v1::BatchItem& item, BatchWork& w,
                               v1::BatchItemResult* result) {
  w.status = guarded("BatchStep", [&] {
    sim::SimWorld& world = *w.session->world;
    if (item.reset()) toProto(world.reset(w.reset), result->mutable_reset_observation());
    if (item.execute()) {
      const auto& t = item.execute_request().joint_targets();
      toProto(world.execute(std::span<const double>(t.data(), t.size()), w.kind, w.execute),
              result->mutable_step());
    }
    if (item.reset_after()) {
      toProto(world.reset(w.reset_after), result->mutable_reset_observation());
    }
    w.session->touch();
    if (item.has_camera())
      return render(*w.session, w.camera, item.camera(), result->mutable_camera());
    return grpc::Status::OK;
  });
}

grpc::Status SimService::BatchStep(grpc::ServerContext*, const v1::BatchStepRequest* req,
                                   v1::BatchStepResponse* resp) {
  return guarded("BatchStep", [&]() -> grpc::Status {
    std::vector<BatchWork> work;
    if (auto st = impl_->validateBatch(*req, work); !st.ok()) return st;
    // Lock every session of the batch in one global (id) order, so concurrent batches that
    // share sessions cannot deadlock; hold them until all items ran.
    std::vector<std::size_t> order(work.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return work[a].session->id < work[b].session->id;
    });
    std::vector<std::unique_lock<std::mutex>> locks;
    locks.reserve(work.size());
    for (std::size_t i : order) locks.emplace_back(work[i].session->mu);
    for (int i = 0; i < req->items_size(); ++i) {
      const auto& item = req->items(i);
      if (item.execute() && !item.reset() && !work[i].session->world->hasReset()) {
        return notReset(itemField(i) + ": ");
      }
    }
    for (int i = 0; i < req->items_size(); ++i)
      resp->add_results()->set_session_id(req->items(i).session_id());
    impl_->pool.parallelFor(work.size(), [&](std::size_t i) {
      impl_->runItem(req->items(static_cast<int>(i)), work[i],
                     resp->mutable_results(static_cast<int>(i)));
    });
    for (const auto& w : work) {
      if (!w.status.ok()) return w.status;
    }
    return grpc::Status::OK;
  });
}

}  // namespace reach::service
