#include "reach/agent/grpc_vec_env.h"

#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <thread>

#include "reach/agent/server_names.h"
#include "reach/common/observation_layout.h"
#include "reach/common/rng.h"
#include "reach/common/rpc_channel.h"
#include "reach/v1/reach.grpc.pb.h"
#include "reach/vision/rpc_frames.h"

namespace reach::agent {
namespace {

namespace v1 = reach::v1;
using Clock = std::chrono::steady_clock;
using Flat = std::array<double, kObservationSize>;

constexpr std::uint64_t kSessionSeedStream = 1;
constexpr std::uint64_t kEpisodeSeedStream = 3;

// A failed call, with the server it went to.
struct RpcError : std::runtime_error {
  RpcError(int server_index, const grpc::Status& s, const std::string& what)
      : std::runtime_error(what + ": " + s.error_message()),
        server(server_index),
        code(s.error_code()) {}
  int server;
  grpc::StatusCode code;
};

// The failures a restarted or overloaded server produces; anything else is a bug on one
// side and is not retried.
bool recoverable(grpc::StatusCode code) {
  return code == grpc::StatusCode::UNAVAILABLE || code == grpc::StatusCode::DEADLINE_EXCEEDED ||
         code == grpc::StatusCode::NOT_FOUND || code == grpc::StatusCode::ABORTED ||
         code == grpc::StatusCode::CANCELLED;
}

std::string codeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::UNAVAILABLE:
      return "UNAVAILABLE";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND:
      return "NOT_FOUND";
    case grpc::StatusCode::UNAUTHENTICATED:
      return "UNAUTHENTICATED";
    default:
      return "status " + std::to_string(static_cast<int>(code));
  }
}

std::optional<v1::TargetMode> parseTargetMode(const std::string& name) {
  if (name == "whole_table") return v1::TARGET_MODE_WHOLE_TABLE;
  if (name == "half_table") return v1::TARGET_MODE_HALF_TABLE;
  if (name == "fixed") return v1::TARGET_MODE_FIXED;
  return std::nullopt;
}

Flat flatOf(const v1::Observation& o) {
  if (o.flat_size() != kObservationSize) {
    throw std::runtime_error("GrpcVecEnv: observation with " + std::to_string(o.flat_size()) +
                             " values, expected 12");
  }
  Flat f;
  std::copy(o.flat().begin(), o.flat().end(), f.begin());
  return f;
}

void writeColumn(const Flat& f, int col, rl::GoalObservationBatch& out) {
  for (int r = 0; r < kObservationSize; ++r) out.observation(r, col) = static_cast<rl::Real>(f[r]);
  for (int r = 0; r < kGoalSize; ++r) {
    out.achieved_goal(r, col) = static_cast<rl::Real>(f[kAchievedGoalOffset + r]);
    out.desired_goal(r, col) = static_cast<rl::Real>(f[kDesiredGoalOffset + r]);
  }
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : " ") + item;
  return out.empty() ? "none" : out;
}

// The items of a that are not in b (both sorted).
std::vector<std::string> missingFrom(const std::vector<std::string>& a,
                                     const std::vector<std::string>& b) {
  std::vector<std::string> out;
  std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

struct ServerLink {
  std::string address;
  // The dns:/// name's host it came from: TLS verifies the certificate against it (the
  // address is an IP), unless --tls-server-name says otherwise. Empty: given explicitly.
  std::string dns_host;
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<v1::ReachSim::Stub> stub;
  bool alive = true;  // false once its environments moved elsewhere
  // false once its name stopped resolving to it: no more sessions are moved there.
  bool listed = true;
  // The call of the current reset/step, reused between calls.
  v1::BatchStepRequest request;
  v1::BatchStepResponse response;
  std::vector<int> item_envs;
  std::unique_ptr<grpc::ClientContext> context;
  std::unique_ptr<grpc::ClientAsyncResponseReader<v1::BatchStepResponse>> rpc;
  grpc::Status status;
};

struct EnvState {
  int server = 0;
  std::string session;
  int generation = 0;  // sessions created for this env so far
  int tries = 0;
  bool episode_active = false;
  bool lost = false;  // session recreated while its episode was in flight
  // The last step reset the session for the next episode (BatchItem.reset_after) and obs
  // is that episode's first observation: the caller's reset takes it without a call.
  bool prefetched = false;
  bool reset_after_sent = false;  // in the call in flight
  std::uint64_t episodes = 0;     // episodes started, for the derived episode seeds
  v1::ResetRequest reset;         // how the current episode was (or will be) reset
  Flat obs{};
  vision::Frame frame;       // the episode's first camera frame (config.frames)
  vision::Frame next_frame;  // with a prefetched reset: the next episode's
};

// A dns:/// entry of config.servers and what it resolved to last.
struct ResolvedName {
  DnsName name;
  std::vector<std::string> addresses;  // sorted
  std::string last_error;              // of the latest failed re-resolution, logged once
};

}  // namespace

struct GrpcVecEnv::Impl {
  GrpcEnvConfig config;
  ActionSpace action_space;
  rl::EnvSpec spec;
  v1::TargetMode mode = v1::TARGET_MODE_WHOLE_TABLE;
  // A deque: links added by re-resolution leave the others (and their calls) in place.
  std::deque<ServerLink> servers;
  std::vector<ResolvedName> names;
  Clock::time_point resolved_at;
  std::vector<EnvState> envs;
  std::vector<std::uint8_t> dropped;
  std::vector<Target> episode_targets;
  std::vector<int> env_servers;
  std::deque<Target> queued_targets;
  std::optional<BaseExclusion> base_exclusion;
  std::optional<vision::CylinderGeometry> cylinder;
  std::array<double, kArmJoints> joint_targets{};
  std::vector<double> normalised;
  std::vector<std::uint8_t> recreated;  // per env: session recreated in this call
  grpc::CompletionQueue cq;
  std::shared_ptr<grpc::ChannelCredentials> credentials;  // read once, reused on reconnects
  GrpcEnvStats stats;

  explicit Impl(GrpcEnvConfig c);
  void log(const std::string& msg) const {
    if (config.log) config.log(msg);
  }
  // A fresh context for one call: its deadline and the token.
  void prepare(grpc::ClientContext& ctx, std::chrono::milliseconds deadline) const {
    ctx.set_deadline(std::chrono::system_clock::now() + deadline);
    rpc::authorize(ctx, config.security);
  }
  // Appended to connection errors: what to check when TLS is on.
  std::string tlsHint() const {
    return config.security.tls() ? " (TLS: check that --tls-ca signed the server's certificate "
                                   "and that it names the host or --tls-server-name)"
                                 : "";
  }
  void addServers();
  int findServer(const std::string& address) const;
  void addLink(const std::string& address, const std::string& dns_host);
  void resolveAgain();
  void updateName(ResolvedName& n, std::vector<std::string> now);
  void connect(int s);
  void readSpec();
  void createSession(int i);
  std::uint64_t nextEpisodeSeed(int i);
  void prepareReset(int i, std::optional<std::uint64_t> seed);
  // Reset the session right after this step: the episode ends with it whatever happens, and
  // the next episode's settings are known (no explicit targets queued).
  bool foldable(const EnvState& e) const {
    return config.fold_resets && queued_targets.empty() && e.tries + 1 >= config.max_tries;
  }
  // The reset observation (and, with config.frames, the frame) of a reset item's result.
  void acceptReset(int i, const v1::BatchItemResult& r);
  void startEpisode(int i);
  void clearRequests();
  void addItem(int i, bool reset, bool execute, bool reset_after = false);
  std::vector<int> callServers();
  void resetSync(const std::vector<int>& env_ids);
  std::vector<int> recover(int failed, const RpcError& why);
  void moveEnvs(const std::vector<int>& from_servers, const std::vector<int>& env_ids);
  void handleFailures(const std::vector<int>& failed, std::vector<std::uint8_t>& affected);
  void finishStep(int i, const v1::BatchItemResult& r, rl::StepBatch& out);
  void reportDropped(int i, rl::StepBatch& out);
};

GrpcVecEnv::Impl::Impl(GrpcEnvConfig c) : config(std::move(c)) {
  if (config.servers.empty()) throw std::invalid_argument("GrpcVecEnv: no servers");
  if (config.num_envs < 1) throw std::invalid_argument("GrpcVecEnv: num_envs must be >= 1");
  if (config.max_tries < 1) throw std::invalid_argument("GrpcVecEnv: max_tries must be >= 1");
  const auto space = findActionSpace(config.action_space);
  if (!space)
    throw std::invalid_argument("GrpcVecEnv: unknown action space " + config.action_space);
  action_space = *space;
  const auto parsed = parseTargetMode(config.target_mode);
  if (!parsed) {
    throw std::invalid_argument("GrpcVecEnv: unknown target mode " + config.target_mode);
  }
  mode = *parsed;
  spec = {kObservationSize, kGoalSize, action_space.activeDims(), config.max_tries};
  normalised.resize(spec.action_dim);
  if (config.deadlines.call.count() <= 0 || config.deadlines.create.count() <= 0) {
    throw std::invalid_argument("GrpcVecEnv: call deadlines must be positive");
  }
  credentials = rpc::channelCredentials(config.security);

  addServers();
  envs.resize(config.num_envs);
  dropped.assign(config.num_envs, 0);
  recreated.assign(config.num_envs, 0);
  episode_targets.assign(config.num_envs, Target{});
  env_servers.assign(config.num_envs, 0);
  for (int i = 0; i < config.num_envs; ++i) {
    envs[i].server = i % static_cast<int>(servers.size());
    env_servers[i] = envs[i].server;
  }
  readSpec();
  for (int i = 0; i < config.num_envs; ++i) {
    if (!envs[i].session.empty()) continue;  // a recovery below created it
    try {
      createSession(i);
    } catch (const RpcError& e) {
      if (!recoverable(e.code)) throw;
      recover(e.server, e);
    }
  }
}

// One link per explicit address, one per address of each dns:/// name (in the order of
// config.servers; an address already linked is not linked twice).
void GrpcVecEnv::Impl::addServers() {
  for (const std::string& entry : config.servers) {
    const auto dns = parseDnsName(entry);
    if (!dns) {
      addLink(entry, "");
      continue;
    }
    ResolvedName n{*dns, resolveName(*dns, config.resolve), ""};
    log(dnsEntry(n.name) + " resolves to " + std::to_string(n.addresses.size()) +
        " servers: " + joined(n.addresses));
    for (const auto& address : n.addresses) {
      if (findServer(address) < 0) addLink(address, dns->host);
    }
    names.push_back(std::move(n));
  }
  resolved_at = Clock::now();
}

int GrpcVecEnv::Impl::findServer(const std::string& address) const {
  for (std::size_t s = 0; s < servers.size(); ++s) {
    if (servers[s].address == address) return static_cast<int>(s);
  }
  return -1;
}

void GrpcVecEnv::Impl::addLink(const std::string& address, const std::string& dns_host) {
  ServerLink& link = servers.emplace_back();
  link.address = address;
  link.dns_host = dns_host;
  connect(static_cast<int>(servers.size()) - 1);
}

// Resolves the dns:/// names again (during a recovery, at most every resolve_every): new
// addresses become servers that moved sessions can go to; a failed lookup keeps the
// addresses known so far.
void GrpcVecEnv::Impl::resolveAgain() {
  if (names.empty() || Clock::now() - resolved_at < config.reconnect.resolve_every) return;
  for (auto& n : names) {
    try {
      updateName(n, resolveName(n.name, config.resolve));
      n.last_error.clear();
    } catch (const std::runtime_error& e) {
      if (n.last_error != e.what()) {
        log(std::string(e.what()) + "; keeping its " + std::to_string(n.addresses.size()) +
            " known servers");
      }
      n.last_error = e.what();
    }
  }
  resolved_at = Clock::now();
}

void GrpcVecEnv::Impl::updateName(ResolvedName& n, std::vector<std::string> now) {
  if (now == n.addresses) return;
  const auto added = missingFrom(now, n.addresses);
  const auto gone = missingFrom(n.addresses, now);
  log(dnsEntry(n.name) + " now resolves to " + std::to_string(now.size()) +
      " servers: " + joined(now) + " (new: " + joined(added) + "; gone: " + joined(gone) + ")");
  for (const auto& address : added) {
    const int s = findServer(address);
    if (s < 0) {
      addLink(address, n.name.host);
    } else if (!servers[s].dns_host.empty()) {
      // Back after it had gone from the name (a replacement on the same address): usable
      // again, on a fresh channel.
      servers[s].alive = true;
      servers[s].listed = true;
      connect(s);
    }
  }
  for (const auto& address : gone) {
    const int s = findServer(address);
    if (s >= 0 && !servers[s].dns_host.empty()) servers[s].listed = false;
  }
  n.addresses = std::move(now);
}

void GrpcVecEnv::Impl::connect(int s) {
  grpc::ChannelArguments args;
  // A private subchannel pool: a fresh channel must not inherit a broken connection.
  args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  // gRPC's own reconnect backoff grows to minutes; ours decides instead.
  const int initial = static_cast<int>(config.reconnect.initial_backoff.count());
  const int max = static_cast<int>(config.reconnect.max_backoff.count());
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, std::max(initial, 1));
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, std::max(max, 1));
  // gRPC 1.51 takes this as the time one connection attempt (TCP, TLS handshake, HTTP/2
  // settings) may take. A backoff-sized value (50 ms) cut TLS handshakes short on a loaded
  // machine, every attempt; the call deadlines bound the wait anyway.
  const auto connect_timeout = std::min<std::chrono::milliseconds::rep>(
      config.deadlines.create.count(), std::numeric_limits<int>::max());
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, static_cast<int>(connect_timeout));
  rpc::applyChannelSettings(config.security, args);
  auto& link = servers[s];
  if (config.security.tls() && config.security.tls_server_name.empty() && !link.dns_host.empty()) {
    args.SetSslTargetNameOverride(link.dns_host);
  }
  link.channel = grpc::CreateCustomChannel(link.address, credentials, args);
  link.stub = v1::ReachSim::NewStub(link.channel);
}

// From the first server that answers; only the table refines the client-side target draws.
void GrpcVecEnv::Impl::readSpec() {
  v1::Spec s;
  grpc::Status st;
  for (auto& link : servers) {
    grpc::ClientContext ctx;
    prepare(ctx, config.deadlines.call);
    st = link.stub->GetSpec(&ctx, v1::GetSpecRequest(), &s);
    if (st.ok()) break;
  }
  if (!st.ok()) {
    throw std::runtime_error(
        "GrpcVecEnv: GetSpec failed on every server: " + codeName(st.error_code()) + ": " +
        st.error_message() + (st.error_code() == grpc::StatusCode::UNAVAILABLE ? tlsHint() : ""));
  }
  if (s.observation_layout_size() != 0 && s.observation_layout_size() != kObservationSize) {
    throw std::runtime_error("GrpcVecEnv: server observation has " +
                             std::to_string(s.observation_layout_size()) + " values");
  }
  if (s.has_table() && s.table().cylinder_radius() > 0.0) {
    cylinder = vision::CylinderGeometry{s.table().cylinder_radius(), s.table().cylinder_length(),
                                        s.table().surface_z()};
  }
  if (s.has_table() && s.table().base_exclusion_radius() > 0.0) {
    const auto& t = s.table();
    base_exclusion = BaseExclusion{t.base_exclusion_centre().x(), t.base_exclusion_centre().y(),
                                   t.base_exclusion_radius()};
  }
}

void GrpcVecEnv::Impl::createSession(int i) {
  EnvState& e = envs[i];
  v1::CreateSessionRequest req;
  // Generation 0 is the seed of a fresh run; later ones (after a server loss) differ so a
  // recreated session does not replay the episodes already seen.
  Rng seeds = Rng::derived(config.seed, kSessionSeedStream);
  std::uint64_t seed = 0;
  for (int k = 0; k <= i; ++k) seed = seeds.next();
  req.set_seed(seed + static_cast<std::uint64_t>(e.generation) * 0x9E3779B97F4A7C15ULL);
  auto* o = req.mutable_options();
  o->set_physics_rate_hz(config.physics_rate_hz);
  o->set_timeout_s(config.sim_timeout_s);
  o->set_physical_cylinder(config.physical_cylinder);
  o->set_default_target_mode(mode);
  grpc::ClientContext ctx;
  prepare(ctx, config.deadlines.create);
  v1::CreateSessionResponse resp;
  auto& link = servers[e.server];
  const grpc::Status st = link.stub->CreateSession(&ctx, req, &resp);
  if (!st.ok()) throw RpcError(e.server, st, "CreateSession on " + link.address);
  e.session = resp.session_id();
  ++e.generation;
  ++stats.sessions_created;
  e.prefetched = false;
  if (e.episode_active) e.lost = true;
  e.episode_active = false;
}

// The seed of env i's next episode when the caller gives none: from the config seed, the
// env index and the episode count only, so a run replays from the config seed whatever
// the servers, sessions and reconnects were.
std::uint64_t GrpcVecEnv::Impl::nextEpisodeSeed(int i) {
  Rng env_seeds = Rng::derived(config.seed, kEpisodeSeedStream);
  std::uint64_t env_seed = 0;
  for (int k = 0; k <= i; ++k) env_seed = env_seeds.next();
  return Rng::derived(env_seed, envs[i].episodes).next();
}

void GrpcVecEnv::Impl::prepareReset(int i, std::optional<std::uint64_t> seed) {
  EnvState& e = envs[i];
  v1::ResetRequest& r = e.reset;
  r.Clear();
  const std::uint64_t derived = nextEpisodeSeed(i);
  ++e.episodes;
  if (!queued_targets.empty()) {
    const Target target = queued_targets.front();
    queued_targets.pop_front();
    r.set_target_mode(v1::TARGET_MODE_EXPLICIT);
    r.mutable_target()->set_x(target[0]);
    r.mutable_target()->set_y(target[1]);  // z: the server stands it on the table
    return;
  }
  r.set_target_mode(mode);
  r.set_seed(seed.value_or(derived));
}

void GrpcVecEnv::Impl::acceptReset(int i, const v1::BatchItemResult& r) {
  envs[i].obs = flatOf(r.reset_observation());
  if (config.frames) vision::frameOf(r.camera(), envs[i].frame);
  envs[i].prefetched = false;
  startEpisode(i);
}

void GrpcVecEnv::Impl::startEpisode(int i) {
  EnvState& e = envs[i];
  e.tries = 0;
  e.episode_active = true;
  for (int k = 0; k < kGoalSize; ++k) episode_targets[i][k] = e.obs[kDesiredGoalOffset + k];
}

void GrpcVecEnv::Impl::clearRequests() {
  for (auto& s : servers) {
    s.request.clear_items();
    s.item_envs.clear();
  }
}

void GrpcVecEnv::Impl::addItem(int i, bool reset, bool execute, bool reset_after) {
  EnvState& e = envs[i];
  auto& link = servers[e.server];
  v1::BatchItem* item = link.request.add_items();
  item->set_session_id(e.session);
  item->set_reset(reset);
  if (reset) *item->mutable_reset_request() = e.reset;
  item->set_reset_after(reset_after);
  if (reset_after) *item->mutable_reset_after_request() = e.reset;
  e.reset_after_sent = reset_after;
  if (config.frames && (reset || reset_after)) {
    item->mutable_camera()->set_encoding(v1::IMAGE_ENCODING_RAW_RGB8);
  }
  item->set_execute(execute);
  if (execute) {
    auto* ex = item->mutable_execute_request();
    ex->clear_joint_targets();
    for (double q : joint_targets) ex->add_joint_targets(q);
    ex->set_kind(v1::TARGET_KIND_ABSOLUTE);
  }
  link.item_envs.push_back(i);
}

// One BatchStep per server with items, all in flight together. Returns the servers whose
// call failed.
std::vector<int> GrpcVecEnv::Impl::callServers() {
  int pending = 0;
  for (std::size_t s = 0; s < servers.size(); ++s) {
    ServerLink& link = servers[s];
    if (link.item_envs.empty()) continue;
    link.context = std::make_unique<grpc::ClientContext>();
    prepare(*link.context, config.deadlines.call);
    link.rpc = link.stub->AsyncBatchStep(link.context.get(), link.request, &cq);
    link.rpc->Finish(&link.response, &link.status, reinterpret_cast<void*>(s));
    ++pending;
    ++stats.round_trips;
  }
  for (; pending > 0; --pending) {
    void* tag = nullptr;
    bool ok = false;
    if (!cq.Next(&tag, &ok)) throw std::logic_error("GrpcVecEnv: completion queue shut down");
  }
  std::vector<int> failed;
  for (std::size_t s = 0; s < servers.size(); ++s) {
    ServerLink& link = servers[s];
    if (link.item_envs.empty()) continue;
    if (!link.status.ok()) {
      failed.push_back(static_cast<int>(s));
    } else if (link.response.results_size() != static_cast<int>(link.item_envs.size())) {
      throw std::runtime_error("GrpcVecEnv: " + link.address + " answered " +
                               std::to_string(link.response.results_size()) + " of " +
                               std::to_string(link.item_envs.size()) + " items");
    }
  }
  return failed;
}

// Resets the given environments with their prepared settings, one synchronous BatchStep
// per server; throws RpcError.
void GrpcVecEnv::Impl::resetSync(const std::vector<int>& env_ids) {
  clearRequests();
  for (int i : env_ids) addItem(i, true, false);
  for (std::size_t s = 0; s < servers.size(); ++s) {
    ServerLink& link = servers[s];
    if (link.item_envs.empty()) continue;
    grpc::ClientContext ctx;
    prepare(ctx, config.deadlines.call);
    link.response.Clear();
    ++stats.round_trips;
    const grpc::Status st = link.stub->BatchStep(&ctx, link.request, &link.response);
    if (!st.ok()) throw RpcError(static_cast<int>(s), st, "BatchStep reset on " + link.address);
    for (std::size_t k = 0; k < link.item_envs.size(); ++k) {
      acceptReset(link.item_envs[k], link.response.results(static_cast<int>(k)));
    }
  }
}

void GrpcVecEnv::Impl::moveEnvs(const std::vector<int>& from_servers,
                                const std::vector<int>& env_ids) {
  // Servers their names still list first; ones a name dropped only when nothing else is left.
  std::vector<int> targets;
  for (bool listed_only : {true, false}) {
    for (std::size_t s = 0; s < servers.size(); ++s) {
      const bool failing = std::find(from_servers.begin(), from_servers.end(),
                                     static_cast<int>(s)) != from_servers.end();
      if (servers[s].alive && !failing && (servers[s].listed || !listed_only)) {
        targets.push_back(static_cast<int>(s));
      }
    }
    if (!targets.empty()) break;
  }
  if (targets.empty()) return;  // nowhere to go: keep retrying the same servers
  for (int s : from_servers) {
    servers[s].alive = false;
    ++stats.failovers;
    log("giving up on " + servers[s].address + ": its sessions move to the other servers");
  }
  std::size_t next = 0;
  for (int i : env_ids) {
    if (servers[envs[i].server].alive) continue;
    envs[i].server = targets[next++ % targets.size()];
    env_servers[i] = envs[i].server;
  }
}

// Reconnects and recreates the sessions of the failed server's environments (and resets
// them) with exponential backoff; moves them to other servers once it stays away past
// failover_after. Returns the environments whose sessions were recreated.
std::vector<int> GrpcVecEnv::Impl::recover(int failed, const RpcError& why) {
  ++stats.reconnects;
  log("lost " + servers[failed].address + " (" + codeName(why.code) + ": " + why.what() +
      "); reconnecting");
  std::vector<int> affected;
  for (int i = 0; i < config.num_envs; ++i) {
    if (envs[i].server == failed) affected.push_back(i);
  }
  const auto start = Clock::now();
  auto backoff = config.reconnect.initial_backoff;
  std::vector<int> failing{failed};
  std::string last = why.what();
  for (;;) {
    std::this_thread::sleep_for(backoff);
    backoff = std::min(backoff * 2, config.reconnect.max_backoff);
    resolveAgain();
    for (int s : failing) connect(s);
    try {
      for (int i : affected) {
        createSession(i);
        if (envs[i].reset.target_mode() == v1::TARGET_MODE_UNSPECIFIED) {
          envs[i].reset.set_target_mode(mode);
        }
      }
      resetSync(affected);
      log("recovered " + std::to_string(affected.size()) + " sessions after " +
          std::to_string(
              std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - start).count()) +
          " ms");
      return affected;
    } catch (const RpcError& e) {
      if (!recoverable(e.code)) throw;
      last = e.what();
      if (std::find(failing.begin(), failing.end(), e.server) == failing.end()) {
        failing.push_back(e.server);
      }
    }
    const auto elapsed = Clock::now() - start;
    if (elapsed >= config.reconnect.give_up_after) {
      throw std::runtime_error("GrpcVecEnv: no server answered for " +
                               std::to_string(config.reconnect.give_up_after.count()) +
                               " ms; last error: " + last + tlsHint());
    }
    if (elapsed >= config.reconnect.failover_after) {
      moveEnvs(failing, affected);
      std::erase_if(failing, [&](int s) { return !servers[s].alive; });
      if (failing.empty()) failing.push_back(envs[affected.front()].server);
    }
  }
}

void GrpcVecEnv::Impl::handleFailures(const std::vector<int>& failed,
                                      std::vector<std::uint8_t>& affected) {
  for (int s : failed) {
    const RpcError err(s, servers[s].status, "BatchStep on " + servers[s].address);
    if (!recoverable(err.code)) throw std::runtime_error(std::string("GrpcVecEnv: ") + err.what());
    for (int i : recover(s, err)) affected[i] = 1;
  }
}

void GrpcVecEnv::Impl::finishStep(int i, const v1::BatchItemResult& r, rl::StepBatch& out) {
  EnvState& e = envs[i];
  e.obs = flatOf(r.step().observation());
  const double d = r.step().distance();
  const rl::RewardFunction& reward = config.reward;
  const bool success = d < reward.threshold;
  ++e.tries;
  const bool terminated = success || config.max_tries == 1;
  const bool truncated = !terminated && e.tries >= config.max_tries;
  e.episode_active = !(terminated || truncated);
  writeColumn(e.obs, i, out.obs);
  out.reward(i) = static_cast<rl::Real>(reward(d));
  out.distance(i) = static_cast<rl::Real>(d);
  out.terminated[i] = terminated;
  out.truncated[i] = truncated;
  out.success[i] = success;
  out.dropped[i] = 0;
  if (e.reset_after_sent) {
    // The server already started the next episode: keep its first observation for reset().
    e.obs = flatOf(r.reset_observation());
    if (config.frames) vision::frameOf(r.camera(), e.next_frame);
    e.prefetched = true;
    e.tries = 0;
    e.episode_active = true;
  }
}

void GrpcVecEnv::Impl::reportDropped(int i, rl::StepBatch& out) {
  EnvState& e = envs[i];
  ++stats.dropped_episodes;
  dropped[i] = 1;
  e.lost = false;
  e.episode_active = false;
  writeColumn(e.obs, i, out.obs);
  out.reward(i) = 0;
  out.distance(i) = 0;
  out.terminated[i] = 0;
  out.truncated[i] = 1;
  out.success[i] = 0;
  out.dropped[i] = 1;
}

GrpcVecEnv::GrpcVecEnv(GrpcEnvConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}

GrpcVecEnv::~GrpcVecEnv() {
  for (const auto& e : impl_->envs) {
    auto& link = impl_->servers[e.server];
    if (!link.alive || e.session.empty()) continue;
    grpc::ClientContext ctx;
    // Short: a closing trainer must not wait on a server that is gone.
    impl_->prepare(ctx, std::min(impl_->config.deadlines.call, std::chrono::milliseconds(500)));
    v1::CloseSessionRequest req;
    req.set_session_id(e.session);
    v1::CloseSessionResponse resp;
    link.stub->CloseSession(&ctx, req, &resp);  // best effort: sessions also expire when idle
  }
  impl_->cq.Shutdown();
  void* tag = nullptr;
  bool ok = false;
  while (impl_->cq.Next(&tag, &ok)) {
  }
}

rl::EnvSpec GrpcVecEnv::spec() const { return impl_->spec; }
int GrpcVecEnv::numEnvs() const { return impl_->config.num_envs; }

void GrpcVecEnv::reset(std::span<const std::uint8_t> mask,
                       std::span<const std::optional<std::uint64_t>> seeds,
                       rl::GoalObservationBatch& out) {
  Impl& m = *impl_;
  m.clearRequests();
  bool any_sent = false;
  for (int i = 0; i < m.config.num_envs; ++i) {
    if (!mask[i]) continue;
    ++m.stats.resets;
    EnvState& e = m.envs[i];
    if (e.prefetched && m.queued_targets.empty()) {
      e.prefetched = false;
      e.lost = false;
      if (m.config.frames) std::swap(e.frame, e.next_frame);
      m.startEpisode(i);
      ++m.stats.folded_resets;
      continue;
    }
    m.prepareReset(i, i < static_cast<int>(seeds.size()) ? seeds[i] : std::nullopt);
    e.episode_active = false;  // the caller abandons it: a server loss now drops nothing
    e.lost = false;
    e.prefetched = false;
    m.addItem(i, true, false);
    any_sent = true;
  }
  if (any_sent) {
    const auto failed = m.callServers();
    for (auto& link : m.servers) {
      if (link.item_envs.empty() || !link.status.ok()) continue;
      for (std::size_t k = 0; k < link.item_envs.size(); ++k) {
        m.acceptReset(link.item_envs[k], link.response.results(static_cast<int>(k)));
      }
    }
    std::fill(m.recreated.begin(), m.recreated.end(), 0);
    m.handleFailures(failed, m.recreated);
  }
  for (int i = 0; i < m.config.num_envs; ++i) {
    if (mask[i]) writeColumn(m.envs[i].obs, i, out);
  }
}

void GrpcVecEnv::step(const rl::ConstMatRef<rl::Real>& actions, rl::StepBatch& out) {
  Impl& m = *impl_;
  if (actions.rows() != m.spec.action_dim || actions.cols() != m.config.num_envs) {
    throw std::invalid_argument("GrpcVecEnv::step: actions must be action_dim x num_envs");
  }
  std::fill(m.dropped.begin(), m.dropped.end(), 0);
  m.clearRequests();
  for (int i = 0; i < m.config.num_envs; ++i) {
    EnvState& e = m.envs[i];
    if (e.lost) continue;
    for (int a = 0; a < m.spec.action_dim; ++a) {
      m.normalised[a] = std::clamp(static_cast<double>(actions(a, i)), -1.0, 1.0);
    }
    m.action_space.toJointTargets(m.normalised, m.joint_targets);
    e.prefetched = false;  // stepped without a reset: the prefetched episode is under way
    const bool reset_after = m.foldable(e);
    if (reset_after) m.prepareReset(i, std::nullopt);
    m.addItem(i, false, true, reset_after);
  }
  ++m.stats.steps;
  const auto failed = m.callServers();
  for (auto& link : m.servers) {
    if (link.item_envs.empty() || !link.status.ok()) continue;
    for (std::size_t k = 0; k < link.item_envs.size(); ++k) {
      m.finishStep(link.item_envs[k], link.response.results(static_cast<int>(k)), out);
    }
  }
  std::fill(m.recreated.begin(), m.recreated.end(), 0);
  for (int s : failed) {
    for (int i : m.servers[s].item_envs) m.recreated[i] = 1;  // in flight: dropped even if moved
  }
  m.handleFailures(failed, m.recreated);
  for (int i = 0; i < m.config.num_envs; ++i) {
    if (m.recreated[i] || m.envs[i].lost) m.reportDropped(i, out);
  }
}

void GrpcVecEnv::setRewardFunction(const rl::RewardFunction& reward) {
  impl_->config.reward = reward;
}
const rl::RewardFunction& GrpcVecEnv::rewardFunction() const { return impl_->config.reward; }
std::span<const std::uint8_t> GrpcVecEnv::dropped() const { return impl_->dropped; }
void GrpcVecEnv::setTargets(std::vector<Target> targets) {
  impl_->queued_targets.assign(targets.begin(), targets.end());
}
std::size_t GrpcVecEnv::pendingTargets() const { return impl_->queued_targets.size(); }
std::optional<BaseExclusion> GrpcVecEnv::baseExclusion() const { return impl_->base_exclusion; }
std::span<const Target> GrpcVecEnv::episodeTargets() const { return impl_->episode_targets; }
std::span<const int> GrpcVecEnv::envServers() const { return impl_->env_servers; }
std::vector<std::string> GrpcVecEnv::serverAddresses() const {
  std::vector<std::string> out;
  for (const auto& link : impl_->servers) out.push_back(link.address);
  return out;
}
const ActionSpace& GrpcVecEnv::actionSpace() const { return impl_->action_space; }
const GrpcEnvStats& GrpcVecEnv::stats() const { return impl_->stats; }

const vision::Frame& GrpcVecEnv::frame(int i) const {
  if (!impl_->config.frames) throw std::logic_error("GrpcVecEnv: frames are off (config.frames)");
  return impl_->envs.at(static_cast<std::size_t>(i)).frame;
}

std::optional<vision::CylinderGeometry> GrpcVecEnv::cylinderGeometry() const {
  return impl_->cylinder;
}

vision::Frame GrpcVecEnv::backgroundFrame() {
  Impl& m = *impl_;
  const EnvState& e = m.envs.front();
  auto& link = m.servers[e.server];
  v1::BatchStepRequest req;
  v1::BatchItem* item = req.add_items();
  item->set_session_id(e.session);
  item->set_reset(true);  // the arm at its initial pose; the target is hidden anyway
  item->mutable_reset_request()->set_target_mode(v1::TARGET_MODE_FIXED);
  item->mutable_camera()->set_hide_target(true);
  grpc::ClientContext ctx;
  m.prepare(ctx, m.config.deadlines.call);
  v1::BatchStepResponse resp;
  const grpc::Status st = link.stub->BatchStep(&ctx, req, &resp);
  if (!st.ok()) {
    throw std::runtime_error("GrpcVecEnv: background frame from " + link.address + ": " +
                             st.error_message());
  }
  vision::Frame f;
  vision::frameOf(resp.results(0).camera(), f);
  return f;
}

}  // namespace reach::agent
