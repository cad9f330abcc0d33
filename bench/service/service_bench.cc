// gRPC overhead of reach-server: unary round trips over loopback (p50/p99) and episodes/s
// through BatchStep, against a real server process, next to the same batch called
// in-process (no gRPC) to isolate the transport's share.
#include <benchmark/benchmark.h>
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <vector>

#include "alloc_counter.h"
#include "reach/common/action_space.h"
#include "reach/common/rng.h"
#include "reach/service/sim_service.h"
#include "reach/sim/robot_model.h"
#include "reach/sim/scene_config.h"
#include "reach/sim/sim_world.h"
#include "reach/v1/reach.grpc.pb.h"
#include "server_process.h"

namespace {

using Stub = reach::v1::ReachSim::Stub;
constexpr int kBatchSessions = 16;

// One server per --threads value, started on first use and kept for the whole run.
reach::testing::ServerProcess& serverWithThreads(int threads) {
  static std::map<int, std::unique_ptr<reach::testing::ServerProcess>> servers;
  auto& s = servers[threads];
  if (!s) {
    s = std::make_unique<reach::testing::ServerProcess>(
        std::vector<std::string>{"--threads", std::to_string(threads), "--log-level", "warn"});
  }
  return *s;
}

std::unique_ptr<Stub> connect(const reach::testing::ServerProcess& server) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(16 << 20);
  return reach::v1::ReachSim::NewStub(
      grpc::CreateCustomChannel(server.address(), grpc::InsecureChannelCredentials(), args));
}

void check(benchmark::State& state, const grpc::Status& st) {
  if (!st.ok()) state.SkipWithError(st.error_message().c_str());
}

void reportPercentiles(benchmark::State& state, std::vector<double>& us) {
  if (us.empty()) return;
  std::sort(us.begin(), us.end());
  state.counters["p50_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
}

template <class Call>
void timedLoop(benchmark::State& state, Call&& call) {
  std::vector<double> us;
  us.reserve(1 << 16);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const grpc::Status st = call();
    us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    if (!st.ok()) {
      state.SkipWithError(st.error_message().c_str());
      break;
    }
  }
  reportPercentiles(state, us);
}

std::string newSession(benchmark::State& state, Stub& stub, std::uint64_t seed,
                       double timeout_s = 0.0) {
  reach::v1::CreateSessionRequest req;
  req.set_seed(seed);
  req.mutable_options()->set_timeout_s(timeout_s);
  reach::v1::CreateSessionResponse resp;
  grpc::ClientContext ctx;
  check(state, stub.CreateSession(&ctx, req, &resp));
  reach::v1::ResetRequest reset;
  reset.set_session_id(resp.session_id());
  reach::v1::ResetResponse reset_resp;
  grpc::ClientContext ctx2;
  check(state, stub.Reset(&ctx2, reset, &reset_resp));
  return resp.session_id();
}

void closeSession(Stub& stub, const std::string& id) {
  reach::v1::CloseSessionRequest req;
  req.set_session_id(id);
  reach::v1::CloseSessionResponse resp;
  grpc::ClientContext ctx;
  stub.CloseSession(&ctx, req, &resp);
}

void BM_GetSpecRoundTrip(benchmark::State& state) {
  auto stub = connect(serverWithThreads(1));
  reach::v1::Spec spec;
  timedLoop(state, [&] {
    grpc::ClientContext ctx;
    return stub->GetSpec(&ctx, {}, &spec);
  });
}
BENCHMARK(BM_GetSpecRoundTrip)->UseRealTime();

void BM_ObserveRoundTrip(benchmark::State& state) {
  auto stub = connect(serverWithThreads(1));
  const std::string id = newSession(state, *stub, 1);
  reach::v1::ObserveRequest req;
  req.set_session_id(id);
  reach::v1::ObserveResponse resp;
  timedLoop(state, [&] {
    grpc::ClientContext ctx;
    return stub->Observe(&ctx, req, &resp);
  });
  closeSession(*stub, id);
}
BENCHMARK(BM_ObserveRoundTrip)->UseRealTime();

// Execute to the pose the arm already holds: it settles after the stability window, so the
// time is the round trip plus the shortest possible simulation.
// range(0) == 1: a one-physics-step timeout, so nearly all of the time is the transport.
void BM_ExecuteRoundTrip(benchmark::State& state) {
  auto stub = connect(serverWithThreads(1));
  const std::string id = newSession(state, *stub, 1, state.range(0) ? 1.0 / 240.0 : 0.0);
  reach::v1::ExecuteRequest req;
  req.set_session_id(id);
  for (int j = 0; j < 6; ++j) req.add_joint_targets(0.0);
  reach::v1::ExecuteResponse resp;
  timedLoop(state, [&] {
    grpc::ClientContext ctx;
    return stub->Execute(&ctx, req, &resp);
  });
  closeSession(*stub, id);
}
BENCHMARK(BM_ExecuteRoundTrip)->Arg(0)->Arg(1)->UseRealTime();

// The same deterministic workload for both batch benchmarks: 16 sessions seeded 1..16,
// each item resets and executes one random A3 action.
void fillBatch(reach::Rng& rng, const std::vector<std::string>& ids,
               reach::v1::BatchStepRequest& req) {
  static const auto space = *reach::findActionSpace("A3");
  std::vector<double> a(static_cast<std::size_t>(space.activeDims()));
  std::vector<double> targets(reach::kArmJoints);
  req.clear_items();
  for (const auto& id : ids) {
    for (auto& v : a) v = rng.uniform(-1.0, 1.0);
    space.toJointTargets(a, targets);
    auto* item = req.add_items();
    item->set_session_id(id);
    item->set_reset(true);
    item->set_execute(true);
    for (double t : targets) item->mutable_execute_request()->add_joint_targets(t);
  }
}

void BM_BatchEpisodesGrpc(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  auto stub = connect(serverWithThreads(threads));
  std::vector<std::string> ids;
  for (int i = 0; i < kBatchSessions; ++i) ids.push_back(newSession(state, *stub, i + 1));
  reach::Rng rng(42);
  reach::v1::BatchStepRequest req;
  reach::v1::BatchStepResponse resp;
  for (auto _ : state) {
    state.PauseTiming();
    fillBatch(rng, ids, req);
    state.ResumeTiming();
    grpc::ClientContext ctx;
    const grpc::Status st = stub->BatchStep(&ctx, req, &resp);
    if (!st.ok()) {
      state.SkipWithError(st.error_message().c_str());
      break;
    }
  }
  state.counters["episodes_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * kBatchSessions), benchmark::Counter::kIsRate);
  for (const auto& id : ids) closeSession(*stub, id);
}
BENCHMARK(BM_BatchEpisodesGrpc)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// Camera frames through BatchStep, 16 sessions, 120x120 raw: arg 0 the fixed look, 1 preset
// mild, 2 strong (shadows, clutter, specular, textured table, perturbed camera, blur, noise
// and JPEG: every option on). A reset per frame redraws the appearance.
void BM_CameraFramesGrpc(benchmark::State& state) {
  auto stub = connect(serverWithThreads(2));
  std::vector<std::string> ids;
  for (int i = 0; i < kBatchSessions; ++i) {
    reach::v1::CreateSessionRequest create;
    create.set_seed(i + 1);
    auto* a = create.mutable_options()->mutable_appearance();
    a->set_preset(static_cast<reach::v1::AppearancePreset>(state.range(0)));
    a->set_redraw_per_reset(true);
    reach::v1::CreateSessionResponse created;
    grpc::ClientContext ctx;
    check(state, stub->CreateSession(&ctx, create, &created));
    ids.push_back(created.session_id());
  }
  reach::v1::BatchStepRequest req;
  for (const auto& id : ids) {
    auto* item = req.add_items();
    item->set_session_id(id);
    item->set_reset(true);
    item->mutable_camera();
  }
  reach::v1::BatchStepResponse resp;
  for (auto _ : state) {
    grpc::ClientContext ctx;
    const grpc::Status st = stub->BatchStep(&ctx, req, &resp);
    if (!st.ok()) {
      state.SkipWithError(st.error_message().c_str());
      break;
    }
  }
  state.counters["frames_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * kBatchSessions), benchmark::Counter::kIsRate);
  for (const auto& id : ids) closeSession(*stub, id);
}
BENCHMARK(BM_CameraFramesGrpc)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_BatchEpisodesInProcess(benchmark::State& state) {
  static auto scene = reach::sim::loadSceneConfig(reach::sim::defaultSceneFile());
  static auto model = reach::sim::loadRobotModel(scene->robot_urdf, scene->tool_frame);
  reach::service::ServiceConfig config;
  config.batch_threads = static_cast<int>(state.range(0));
  config.idle_timeout_s = 0.0;
  reach::service::SimService service(model, scene, config);
  std::vector<std::string> ids;
  for (int i = 0; i < kBatchSessions; ++i) {
    reach::v1::CreateSessionRequest req;
    req.set_seed(static_cast<std::uint64_t>(i + 1));
    reach::v1::CreateSessionResponse resp;
    check(state, service.CreateSession(nullptr, &req, &resp));
    ids.push_back(resp.session_id());
  }
  reach::Rng rng(42);
  reach::v1::BatchStepRequest req;
  // The response lives on an arena that is reset (its blocks kept) between batches, so the
  // count below is what the service and the simulation allocate, not protobuf's messages.
  google::protobuf::Arena arena;
  std::uint64_t allocations = 0;
  for (auto _ : state) {
    state.PauseTiming();
    fillBatch(rng, ids, req);
    arena.Reset();
    auto* resp = google::protobuf::Arena::CreateMessage<reach::v1::BatchStepResponse>(&arena);
    const std::uint64_t before = reach::bench::allocationCount();
    state.ResumeTiming();
    const grpc::Status st = service.BatchStep(nullptr, &req, resp);
    state.PauseTiming();
    allocations += reach::bench::allocationCount() - before;
    state.ResumeTiming();
    if (!st.ok()) {
      state.SkipWithError(st.error_message().c_str());
      break;
    }
  }
  const double items = static_cast<double>(state.iterations() * kBatchSessions);
  state.counters["episodes_per_s"] = benchmark::Counter(items, benchmark::Counter::kIsRate);
  state.counters["allocs_per_item"] = static_cast<double>(allocations) / std::max(1.0, items);
}
BENCHMARK(BM_BatchEpisodesInProcess)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// The simulation alone, same workload, for the share of allocations that is not the service's.
void BM_SimWorldEpisodes(benchmark::State& state) {
  static auto scene = reach::sim::loadSceneConfig(reach::sim::defaultSceneFile());
  static auto model = reach::sim::loadRobotModel(scene->robot_urdf, scene->tool_frame);
  reach::sim::SimWorld world(model, scene, {}, 1);
  static const auto space = *reach::findActionSpace("A3");
  reach::Rng rng(42);
  std::vector<double> a(static_cast<std::size_t>(space.activeDims()));
  std::vector<double> targets(reach::kArmJoints);
  std::uint64_t allocations = 0;
  for (auto _ : state) {
    for (auto& v : a) v = rng.uniform(-1.0, 1.0);
    space.toJointTargets(a, targets);
    const std::uint64_t before = reach::bench::allocationCount();
    benchmark::DoNotOptimize(world.reset({}));
    benchmark::DoNotOptimize(world.execute(targets, reach::sim::TargetKind::kAbsolute));
    allocations += reach::bench::allocationCount() - before;
  }
  state.counters["episodes_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["allocs_per_episode"] =
      static_cast<double>(allocations) / std::max<double>(1.0, state.iterations());
}
BENCHMARK(BM_SimWorldEpisodes)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
