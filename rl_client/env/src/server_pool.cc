#include "server_pool.h"

#include <algorithm>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <thread>

#include "reach/agent/server_names.h"
#include "reach/common/rng.h"
#include "reach/common/rpc_channel.h"

namespace reach::agent {
namespace {

constexpr std::uint64_t kSessionSeedStream = 1;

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

}  // namespace

// A failed call, with the server it went to.
struct ServerPool::RpcError : std::runtime_error {
  RpcError(int server_index, const grpc::Status& s, const std::string& what)
      : std::runtime_error(what + ": " + s.error_message()),
        server(server_index),
        code(s.error_code()) {}
  int server;
  grpc::StatusCode code;
};

ServerPool::ServerPool(const GrpcEnvConfig& config, v1::SessionOptions options, GrpcEnvStats& stats)
    : config_(config), options_(std::move(options)), stats_(stats) {
  credentials_ = rpc::channelCredentials(config_.security);
  addServers();
  sessions_.resize(config_.num_envs);
  env_servers_.resize(config_.num_envs);
  for (int i = 0; i < config_.num_envs; ++i) {
    env_servers_[i] = i % static_cast<int>(links_.size());
  }
}

ServerPool::~ServerPool() {
  cq_.Shutdown();
  void* tag = nullptr;
  bool ok = false;
  while (cq_.Next(&tag, &ok)) {
  }
}

void ServerPool::log(const std::string& msg) const {
  if (config_.log) config_.log(msg);
}

// A fresh context for one call: its deadline and the token.
void ServerPool::prepare(grpc::ClientContext& ctx, std::chrono::milliseconds deadline) const {
  ctx.set_deadline(std::chrono::system_clock::now() + deadline);
  rpc::authorize(ctx, config_.security);
}

// Appended to connection errors: what to check when TLS is on.
std::string ServerPool::tlsHint() const {
  return config_.security.tls() ? " (TLS: check that --tls-ca signed the server's certificate "
                                  "and that it names the host or --tls-server-name)"
                                : "";
}

// One link per explicit address, one per address of each dns:/// name (in the order of
// config.servers; an address already linked is not linked twice).
void ServerPool::addServers() {
  for (const std::string& entry : config_.servers) {
    const auto dns = parseDnsName(entry);
    if (!dns) {
      addLink(entry, "");
      continue;
    }
    ResolvedName n{*dns, resolveName(*dns, config_.resolve), ""};
    log(dnsEntry(n.name) + " resolves to " + std::to_string(n.addresses.size()) +
        " servers: " + joinedAddresses(n.addresses));
    for (const auto& address : n.addresses) {
      if (findServer(address) < 0) addLink(address, dns->host);
    }
    names_.push_back(std::move(n));
  }
  resolved_at_ = Clock::now();
}

int ServerPool::findServer(const std::string& address) const {
  for (std::size_t s = 0; s < links_.size(); ++s) {
    if (links_[s].address == address) return static_cast<int>(s);
  }
  return -1;
}

void ServerPool::addLink(const std::string& address, const std::string& dns_host) {
  Link& link = links_.emplace_back();
  link.address = address;
  link.dns_host = dns_host;
  connect(static_cast<int>(links_.size()) - 1);
}

void ServerPool::connect(int s) {
  grpc::ChannelArguments args;
  // A private subchannel pool: a fresh channel must not inherit a broken connection.
  args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  // gRPC's own reconnect backoff grows to minutes; ours decides instead.
  const int initial = static_cast<int>(config_.reconnect.initial_backoff.count());
  const int max = static_cast<int>(config_.reconnect.max_backoff.count());
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, std::max(initial, 1));
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, std::max(max, 1));
  // gRPC 1.51 takes this as the time one connection attempt (TCP, TLS handshake, HTTP/2
  // settings) may take. A backoff-sized value (50 ms) cut TLS handshakes short on a loaded
  // machine, every attempt; the call deadlines bound the wait anyway.
  const auto connect_timeout = std::min<std::chrono::milliseconds::rep>(
      config_.deadlines.create.count(), std::numeric_limits<int>::max());
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, static_cast<int>(connect_timeout));
  rpc::applyChannelSettings(config_.security, args);
  Link& link = links_[s];
  if (config_.security.tls() && config_.security.tls_server_name.empty() &&
      !link.dns_host.empty()) {
    args.SetSslTargetNameOverride(link.dns_host);
  }
  link.channel = grpc::CreateCustomChannel(link.address, credentials_, args);
  link.stub = v1::ReachSim::NewStub(link.channel);
}

v1::Spec ServerPool::readSpec() {
  v1::Spec spec;
  grpc::Status st;
  for (auto& link : links_) {
    grpc::ClientContext ctx;
    prepare(ctx, config_.deadlines.call);
    st = link.stub->GetSpec(&ctx, v1::GetSpecRequest(), &spec);
    if (st.ok()) return spec;
  }
  throw std::runtime_error(
      "GrpcVecEnv: GetSpec failed on every server: " + codeName(st.error_code()) + ": " +
      st.error_message() + (st.error_code() == grpc::StatusCode::UNAVAILABLE ? tlsHint() : ""));
}

void ServerPool::openSessions(SessionUser& user) {
  for (int i = 0; i < config_.num_envs; ++i) {
    if (!sessions_[i].id.empty()) continue;  // a recovery below created it
    try {
      createSession(i);
    } catch (const RpcError& e) {
      if (!recoverable(e.code)) throw;
      recoverServer(e.server, e, user);
    }
  }
}

void ServerPool::createSession(int env) {
  Session& session = sessions_[env];
  v1::CreateSessionRequest req;
  // Generation 0 is the seed of a fresh run; later ones (after a server loss) differ so a
  // recreated session does not replay the episodes already seen.
  Rng seeds = Rng::derived(config_.seed, kSessionSeedStream);
  std::uint64_t seed = 0;
  for (int k = 0; k <= env; ++k) seed = seeds.next();
  req.set_seed(seed + static_cast<std::uint64_t>(session.generation) * 0x9E3779B97F4A7C15ULL);
  *req.mutable_options() = options_;
  grpc::ClientContext ctx;
  prepare(ctx, config_.deadlines.create);
  v1::CreateSessionResponse resp;
  const int s = env_servers_[env];
  Link& link = links_[s];
  const grpc::Status st = link.stub->CreateSession(&ctx, req, &resp);
  if (!st.ok()) throw RpcError(s, st, "CreateSession on " + link.address);
  session.id = resp.session_id();
  ++session.generation;
  ++stats_.sessions_created;
}

void ServerPool::closeSessions() {
  for (std::size_t i = 0; i < sessions_.size(); ++i) {
    Link& link = links_[env_servers_[i]];
    if (!link.alive || sessions_[i].id.empty()) continue;
    grpc::ClientContext ctx;
    // Short: a closing trainer must not wait on a server that is gone.
    prepare(ctx, std::min(config_.deadlines.call, std::chrono::milliseconds(500)));
    v1::CloseSessionRequest req;
    req.set_session_id(sessions_[i].id);
    v1::CloseSessionResponse resp;
    link.stub->CloseSession(&ctx, req, &resp);  // best effort: sessions also expire when idle
  }
}

void ServerPool::begin() {
  for (auto& link : links_) {
    link.request.clear_items();
    link.item_envs.clear();
  }
}

v1::BatchItem& ServerPool::add(int env) {
  Link& link = links_[env_servers_[env]];
  v1::BatchItem* item = link.request.add_items();
  item->set_session_id(sessions_[env].id);
  link.item_envs.push_back(env);
  return *item;
}

ServerPool::Failed ServerPool::call() {
  for (int pending = sendAll(); pending > 0; --pending) {
    void* tag = nullptr;
    bool ok = false;
    if (!cq_.Next(&tag, &ok)) throw std::logic_error("GrpcVecEnv: completion queue shut down");
  }
  return failures();
}

// Starts the BatchStep of every server with items; returns how many are in flight.
int ServerPool::sendAll() {
  int pending = 0;
  for (std::size_t s = 0; s < links_.size(); ++s) {
    Link& link = links_[s];
    if (link.item_envs.empty()) continue;
    link.context = std::make_unique<grpc::ClientContext>();
    prepare(*link.context, config_.deadlines.call);
    link.rpc = link.stub->AsyncBatchStep(link.context.get(), link.request, &cq_);
    link.rpc->Finish(&link.response, &link.status, reinterpret_cast<void*>(s));
    ++pending;
    ++stats_.round_trips;
  }
  return pending;
}

// Of the calls just finished: the failed ones; throws for an answer that lacks items.
ServerPool::Failed ServerPool::failures() const {
  Failed failed;
  for (std::size_t s = 0; s < links_.size(); ++s) {
    const Link& link = links_[s];
    if (link.item_envs.empty()) continue;
    if (!link.status.ok()) {
      failed.servers.push_back(static_cast<int>(s));
      failed.envs.insert(failed.envs.end(), link.item_envs.begin(), link.item_envs.end());
    } else {
      checkAnswer(link);
    }
  }
  return failed;
}

void ServerPool::checkAnswer(const Link& link) const {
  if (link.response.results_size() != static_cast<int>(link.item_envs.size())) {
    throw std::runtime_error("GrpcVecEnv: " + link.address + " answered " +
                             std::to_string(link.response.results_size()) + " of " +
                             std::to_string(link.item_envs.size()) + " items");
  }
}

void ServerPool::forEachResult(const ResultFn& f) const {
  for (const auto& link : links_) {
    if (link.item_envs.empty() || !link.status.ok()) continue;
    for (std::size_t k = 0; k < link.item_envs.size(); ++k) {
      f(link.item_envs[k], link.response.results(static_cast<int>(k)));
    }
  }
}

std::vector<int> ServerPool::recover(const std::vector<int>& failed_servers, SessionUser& user) {
  std::vector<int> recreated;
  for (int s : failed_servers) {
    const RpcError err(s, links_[s].status, "BatchStep on " + links_[s].address);
    if (!recoverable(err.code)) throw std::runtime_error(std::string("GrpcVecEnv: ") + err.what());
    const std::vector<int> envs = recoverServer(s, err, user);
    recreated.insert(recreated.end(), envs.begin(), envs.end());
  }
  return recreated;
}

// Reconnects and recreates the sessions of the failed server's environments (and resets
// them) with exponential backoff; moves them to other servers once it stays away past
// failover_after. Returns the environments whose sessions were recreated.
std::vector<int> ServerPool::recoverServer(int failed, const RpcError& why, SessionUser& user) {
  ++stats_.reconnects;
  log("lost " + links_[failed].address + " (" + codeName(why.code) + ": " + why.what() +
      "); reconnecting");
  std::vector<int> affected;
  for (int i = 0; i < config_.num_envs; ++i) {
    if (env_servers_[i] == failed) affected.push_back(i);
  }
  const auto start = Clock::now();
  auto backoff = config_.reconnect.initial_backoff;
  std::vector<int> failing{failed};
  std::string last = why.what();
  for (;;) {
    std::this_thread::sleep_for(backoff);
    backoff = std::min(backoff * 2, config_.reconnect.max_backoff);
    resolveAgain();
    for (int s : failing) connect(s);
    if (restartSessions(affected, user, failing, last)) {
      log("recovered " + std::to_string(affected.size()) + " sessions after " +
          std::to_string(
              std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - start).count()) +
          " ms");
      return affected;
    }
    failOverOrGiveUp(Clock::now() - start, affected, failing, last);
  }
}

// One try: false, with the error in last and its server in failing, when a server fails.
bool ServerPool::restartSessions(const std::vector<int>& envs, SessionUser& user,
                                 std::vector<int>& failing, std::string& last) {
  try {
    for (int i : envs) {
      createSession(i);
      user.sessionRecreated(i);
    }
    resetSync(envs, user);
    return true;
  } catch (const RpcError& e) {
    if (!recoverable(e.code)) throw;
    last = e.what();
    if (std::find(failing.begin(), failing.end(), e.server) == failing.end()) {
      failing.push_back(e.server);
    }
    return false;
  }
}

// Resets the given environments with their user's resets, one synchronous BatchStep per
// server; throws RpcError.
void ServerPool::resetSync(const std::vector<int>& envs, SessionUser& user) {
  begin();
  for (int i : envs) user.fillReset(i, add(i));
  for (std::size_t s = 0; s < links_.size(); ++s) {
    Link& link = links_[s];
    if (link.item_envs.empty()) continue;
    grpc::ClientContext ctx;
    prepare(ctx, config_.deadlines.call);
    link.response.Clear();
    ++stats_.round_trips;
    const grpc::Status st = link.stub->BatchStep(&ctx, link.request, &link.response);
    if (!st.ok()) throw RpcError(static_cast<int>(s), st, "BatchStep reset on " + link.address);
    checkAnswer(link);
    for (std::size_t k = 0; k < link.item_envs.size(); ++k) {
      user.acceptReset(link.item_envs[k], link.response.results(static_cast<int>(k)));
    }
  }
}

void ServerPool::failOverOrGiveUp(Clock::duration elapsed, const std::vector<int>& envs,
                                  std::vector<int>& failing, const std::string& last) {
  if (elapsed >= config_.reconnect.give_up_after) {
    throw std::runtime_error("GrpcVecEnv: no server answered for " +
                             std::to_string(config_.reconnect.give_up_after.count()) +
                             " ms; last error: " + last + tlsHint());
  }
  if (elapsed >= config_.reconnect.failover_after) {
    moveEnvs(failing, envs);
    std::erase_if(failing, [&](int s) { return !links_[s].alive; });
    if (failing.empty()) failing.push_back(env_servers_[envs.front()]);
  }
}

void ServerPool::moveEnvs(const std::vector<int>& from_servers, const std::vector<int>& envs) {
  // Servers their names still list first; ones a name dropped only when nothing else is left.
  std::vector<int> targets;
  for (bool listed_only : {true, false}) {
    for (std::size_t s = 0; s < links_.size(); ++s) {
      const bool failing = std::find(from_servers.begin(), from_servers.end(),
                                     static_cast<int>(s)) != from_servers.end();
      if (links_[s].alive && !failing && (links_[s].listed || !listed_only)) {
        targets.push_back(static_cast<int>(s));
      }
    }
    if (!targets.empty()) break;
  }
  if (targets.empty()) return;  // nowhere to go: keep retrying the same servers
  for (int s : from_servers) {
    links_[s].alive = false;
    ++stats_.failovers;
    log("giving up on " + links_[s].address + ": its sessions move to the other servers");
  }
  std::size_t next = 0;
  for (int i : envs) {
    if (links_[env_servers_[i]].alive) continue;
    env_servers_[i] = targets[next++ % targets.size()];
  }
}

v1::BatchItemResult ServerPool::callAlone(int env, v1::BatchItem item, const std::string& what) {
  const Link& link = links_[env_servers_[env]];
  item.set_session_id(sessions_[env].id);
  v1::BatchStepRequest req;
  *req.add_items() = std::move(item);
  grpc::ClientContext ctx;
  prepare(ctx, config_.deadlines.call);
  v1::BatchStepResponse resp;
  const grpc::Status st = link.stub->BatchStep(&ctx, req, &resp);
  if (!st.ok()) {
    throw std::runtime_error("GrpcVecEnv: " + what + " from " + link.address + ": " +
                             st.error_message());
  }
  if (resp.results_size() != 1) {
    throw std::runtime_error("GrpcVecEnv: " + what + " from " + link.address + ": answered " +
                             std::to_string(resp.results_size()) + " of 1 items");
  }
  return std::move(*resp.mutable_results(0));
}

std::vector<std::string> ServerPool::addresses() const {
  std::vector<std::string> out;
  for (const auto& link : links_) out.push_back(link.address);
  return out;
}

}  // namespace reach::agent
