// The service's request handling, in process (no transport): the input is a short sequence of
// requests, each one byte that picks the RPC (and whether to aim it at the live session), two of
// length, then the request's protobuf bytes, mutated by libFuzzer like any bytes. Requests that
// do not parse are skipped; the others go to the handler as gRPC would hand them over. Every
// RPC must answer with a status, never crash, and leave the server serving: each input ends
// with a Reset and an Observe of the live session that must succeed.
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>

#include "fuzz_target.h"
#include "reach/service/sim_service.h"

namespace {

using namespace reach;

struct Fixture {
  std::unique_ptr<service::SimService> service;
  std::string session;

  Fixture() {
    auto scene = sim::loadSceneConfig(sim::defaultSceneFile());
    auto model = sim::loadRobotModel(scene->robot_urdf, scene->tool_frame);
    service::ServiceConfig config;
    config.max_sessions = 8;
    config.idle_timeout_s = 0.0;
    config.renderer = render::Renderer::Backend::kCpu;
    service = std::make_unique<service::SimService>(model, scene, config);
    v1::CreateSessionRequest req;
    req.set_seed(1);
    v1::CreateSessionResponse resp;
    if (!service->CreateSession(nullptr, &req, &resp).ok()) std::abort();
    session = resp.session_id();
  }
};

template <typename Req, typename Resp, typename Call>
void call(const std::string& bytes, bool aim, const std::string& session, Call rpc) {
  Req req;
  if (!req.ParseFromString(bytes)) return;
  if constexpr (requires { req.set_session_id(session); }) {
    if (aim) req.set_session_id(session);
  }
  Resp resp;
  rpc(&req, &resp);
}

// One input record: the RPC's pick byte, the length, the request's bytes.
void record(std::string& out, std::uint8_t pick, const google::protobuf::Message& req) {
  const std::string bytes = req.SerializeAsString();
  out.push_back(static_cast<char>(pick));
  out.push_back(static_cast<char>(bytes.size() & 0xff));
  out.push_back(static_cast<char>(bytes.size() >> 8));
  out += bytes;
}

// REACH_FUZZ_SEED_OUT=FOLDER: the corpus' seeds, each a plausible session's requests.
void writeSeeds(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  const auto write = [&](const char* name, const std::string& bytes) {
    std::ofstream(dir / name, std::ios::binary) << bytes;
  };
  std::string s;
  v1::ResetRequest reset;
  reset.set_seed(7);
  record(s, 0x81, reset);
  v1::ExecuteRequest exec;
  for (int j = 0; j < 6; ++j) exec.add_joint_targets(0.1 * j);
  record(s, 0x82, exec);
  record(s, 0x83, v1::ObserveRequest{});
  write("reset_execute_observe", s);
  s.clear();
  v1::CameraRequest cam;
  cam.set_width(32);
  cam.set_height(32);
  record(s, 0x81, reset);
  record(s, 0x84, cam);
  write("camera", s);
  s.clear();
  v1::BatchStepRequest batch;
  auto* item = batch.add_items();
  item->set_reset(true);
  item->set_execute(true);
  *item->mutable_execute_request() = exec;
  record(s, 0x85, batch);
  record(s, 0x06, v1::CreateSessionRequest{});
  record(s, 0x00, v1::GetSpecRequest{});
  write("batch_create_spec", s);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (const char* out = std::getenv("REACH_FUZZ_SEED_OUT")) {
    writeSeeds(out);
    std::exit(0);
  }
  static Fixture f;
  service::SimService& s = *f.service;
  std::size_t at = 0;
  for (int n = 0; n < 8 && at + 3 <= size; ++n) {
    const std::uint8_t pick = data[at];
    const std::size_t len =
        std::min<std::size_t>(data[at + 1] | (data[at + 2] << 8), size - at - 3);
    const std::string bytes(reinterpret_cast<const char*>(data + at + 3), len);
    at += 3 + len;
    const bool aim = (pick & 0x80) != 0;
    switch (pick & 0x07) {
      case 0:
        call<v1::GetSpecRequest, v1::Spec>(
            bytes, aim, f.session, [&](auto* q, auto* r) { return s.GetSpec(nullptr, q, r); });
        break;
      case 1:
        call<v1::ResetRequest, v1::ResetResponse>(
            bytes, aim, f.session, [&](auto* q, auto* r) { return s.Reset(nullptr, q, r); });
        break;
      case 2:
        call<v1::ExecuteRequest, v1::ExecuteResponse>(
            bytes, aim, f.session, [&](auto* q, auto* r) { return s.Execute(nullptr, q, r); });
        break;
      case 3:
        call<v1::ObserveRequest, v1::ObserveResponse>(
            bytes, aim, f.session, [&](auto* q, auto* r) { return s.Observe(nullptr, q, r); });
        break;
      case 4:
        call<v1::CameraRequest, v1::CameraResponse>(
            bytes, aim, f.session, [&](auto* q, auto* r) { return s.Camera(nullptr, q, r); });
        break;
      case 5: {
        // Items aimed at the live session when asked, so batches reach the simulation.
        v1::BatchStepRequest req;
        if (!req.ParseFromString(bytes) || req.items_size() > 16) break;
        if (aim) {
          for (auto& item : *req.mutable_items()) item.set_session_id(f.session);
        }
        v1::BatchStepResponse resp;
        s.BatchStep(nullptr, &req, &resp);
        break;
      }
      case 6: {
        // New sessions, closed again at once, so the live one is never displaced.
        v1::CreateSessionRequest req;
        if (!req.ParseFromString(bytes)) break;
        v1::CreateSessionResponse resp;
        if (s.CreateSession(nullptr, &req, &resp).ok()) {
          v1::CloseSessionRequest close;
          close.set_session_id(resp.session_id());
          v1::CloseSessionResponse closed;
          s.CloseSession(nullptr, &close, &closed);
        }
        break;
      }
      default:
        break;
    }
  }
  // Still serving, the live session intact.
  v1::ResetRequest reset;
  reset.set_session_id(f.session);
  v1::ResetResponse reset_resp;
  v1::ObserveRequest observe;
  observe.set_session_id(f.session);
  v1::ObserveResponse observe_resp;
  if (!s.Reset(nullptr, &reset, &reset_resp).ok() ||
      !s.Observe(nullptr, &observe, &observe_resp).ok()) {
    std::abort();
  }
  return 0;
}
