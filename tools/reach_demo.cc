// reach-demo: a scripted tour of a running reach-server. Prints the spec, runs a few random
// one-step episodes in the A3 action space and saves a top-view camera image as PNG.
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "reach/common/action_space.h"
#include "reach/common/atomic_file.h"
#include "reach/common/rng.h"
#include "reach/common/rpc_channel.h"
#include "reach/v1/reach.grpc.pb.h"

namespace {

using reach::v1::ReachSim;

struct Options {
  std::string server = "127.0.0.1:50051";
  int episodes = 5;
  std::uint64_t seed = 1;
  std::string image = "reach-demo.png";
  reach::rpc::ClientSecurity security;
  std::string token_file;
};

// Set once in run(): every call carries the token.
reach::rpc::ClientSecurity g_security;

class CallError : public std::runtime_error {
 public:
  CallError(const std::string& rpc, const grpc::Status& st)
      : std::runtime_error(rpc + " failed (" + std::to_string(st.error_code()) +
                           "): " + st.error_message()) {}
};

void check(const std::string& rpc, const grpc::Status& st) {
  if (!st.ok()) throw CallError(rpc, st);
}

std::unique_ptr<grpc::ClientContext> context() {
  auto ctx = std::make_unique<grpc::ClientContext>();
  ctx->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  reach::rpc::authorize(*ctx, g_security);
  return ctx;
}

void printSpec(const reach::v1::Spec& spec) {
  std::printf("server %s, robot %s, %d joints, up to %u sessions\n", spec.server_version().c_str(),
              spec.robot_name().c_str(), spec.joints_size(), spec.max_sessions());
  for (const auto& j : spec.joints()) {
    std::printf("  %-8s [%+.3f, %+.3f] rad  %.0f N m  %.1f rad/s\n", j.name().c_str(), j.lower(),
                j.upper(), j.max_effort(), j.max_velocity());
  }
  for (const auto& a : spec.action_spaces()) {
    std::printf("  action space %s: %s\n", a.name().c_str(), a.description().c_str());
  }
  std::printf("  camera %ux%u, physics %.0f Hz, timeout %.1f s\n", spec.camera().width(),
              spec.camera().height(), spec.physics().rate_hz(), spec.physics().timeout_s());
}

void runEpisodes(ReachSim::Stub& stub, const std::string& session, const Options& o) {
  const auto space = reach::findActionSpace("A3");
  if (!space) throw std::runtime_error("the common library has no action space A3");
  reach::Rng rng(o.seed);
  std::vector<double> normalised(static_cast<std::size_t>(space->activeDims()));
  std::vector<double> targets(reach::kArmJoints);
  for (int e = 0; e < o.episodes; ++e) {
    reach::v1::ResetRequest reset;
    reset.set_session_id(session);
    reach::v1::ResetResponse reset_resp;
    check("Reset", stub.Reset(context().get(), reset, &reset_resp));
    for (auto& a : normalised) a = rng.uniform(-1.0, 1.0);
    space->toJointTargets(normalised, targets);
    reach::v1::ExecuteRequest exec;
    exec.set_session_id(session);
    for (double t : targets) exec.add_joint_targets(t);
    reach::v1::ExecuteResponse exec_resp;
    check("Execute", stub.Execute(context().get(), exec, &exec_resp));
    const auto& target = reset_resp.observation().target();
    std::printf("episode %d: target (%.3f, %.3f, %.3f), distance %.4f m, %s after %.2f s\n", e,
                target.x(), target.y(), target.z(), exec_resp.result().distance(),
                exec_resp.result().settled() ? "settled" : "timed out",
                exec_resp.result().sim_time_s());
  }
}

void saveImage(ReachSim::Stub& stub, const std::string& session, const std::string& path) {
  reach::v1::CameraRequest req;
  req.set_session_id(session);
  req.set_encoding(reach::v1::IMAGE_ENCODING_PNG);
  reach::v1::CameraResponse resp;
  const grpc::Status st = stub.Camera(context().get(), req, &resp);
  if (st.error_code() == grpc::StatusCode::FAILED_PRECONDITION) {
    // A server without offscreen OpenGL still simulates; the demo says so and goes on.
    std::printf("no camera image: %s\n", st.error_message().c_str());
    return;
  }
  check("Camera", st);
  reach::writeFileAtomically(path, resp.rgb());
  std::printf("camera %ux%u image saved to %s\n", resp.width(), resp.height(), path.c_str());
}

int run(Options o) {
  o.security.token = reach::rpc::loadToken(o.token_file);
  g_security = o.security;
  // The shared receive limit covers the largest camera reply any server may send.
  auto stub = ReachSim::NewStub(reach::rpc::makeChannel(o.server, o.security));
  reach::v1::Spec spec;
  check("GetSpec", stub->GetSpec(context().get(), {}, &spec));
  printSpec(spec);

  reach::v1::CreateSessionRequest create;
  create.set_seed(o.seed);
  reach::v1::CreateSessionResponse created;
  check("CreateSession", stub->CreateSession(context().get(), create, &created));
  runEpisodes(*stub, created.session_id(), o);
  if (!o.image.empty()) saveImage(*stub, created.session_id(), o.image);
  reach::v1::CloseSessionRequest close;
  close.set_session_id(created.session_id());
  reach::v1::CloseSessionResponse closed;
  check("CloseSession", stub->CloseSession(context().get(), close, &closed));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reach-demo: a short scripted session against a reach-server"};
  Options o;
  app.add_option("--server", o.server, "HOST:PORT of the server")->capture_default_str();
  app.add_option("--episodes", o.episodes, "random one-step episodes in A3")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  app.add_option("--seed", o.seed, "seed of the session and of the random actions")
      ->capture_default_str();
  app.add_option("--image", o.image, "PNG file for the camera image (empty: none)")
      ->capture_default_str();
  app.add_option("--tls-ca", o.security.tls_ca_file, "PEM CA of the server certificate: TLS")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-cert", o.security.tls_cert_file, "PEM client certificate")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-key", o.security.tls_key_file, "PEM key of --tls-cert")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-server-name", o.security.tls_server_name,
                 "name the server certificate must carry (default: the --server host)");
  app.add_option("--token-file", o.token_file,
                 "file with the server's token (default: $REACH_TOKEN)")
      ->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "reach-demo: %s\n", e.what());
    return 1;
  }
}
