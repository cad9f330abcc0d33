#pragma once
// The servers behind GrpcVecEnv: one link (channel, stub) per address, dns:/// names expanded
// and resolved again during recoveries, one session per environment, reconnects with backoff,
// fail-over of sessions to other servers, and the BatchStep calls, one per server, in parallel.
// It knows servers and sessions, never episodes: what a session is reset to is its user's
// (SessionUser). Private to reach_agent_env.
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "reach/agent/grpc_env_config.h"
#include "reach/v1/reach.grpc.pb.h"

namespace reach::agent {

// What a recovery asks of the environments whose sessions it recreates after a server loss:
// it starts them again with their own resets.
class SessionUser {
 public:
  virtual ~SessionUser() = default;
  // env's session was recreated: whatever episode the old one held is gone.
  virtual void sessionRecreated(int env) = 0;
  // The reset item that starts env's new session (the pool sets the session id).
  virtual void fillReset(int env, v1::BatchItem& item) = 0;
  // That reset's result.
  virtual void acceptReset(int env, const v1::BatchItemResult& result) = 0;
};

class ServerPool {
 public:
  // What one call() lost: the servers whose BatchStep failed and the envs of their items.
  struct Failed {
    std::vector<int> servers;
    std::vector<int> envs;
  };
  using ResultFn = std::function<void(int env, const v1::BatchItemResult& result)>;

  // Links config.servers (each dns:/// name expanded) and places env i on server i % their
  // count; no call yet. Sessions get options and seeds derived from config.seed. Throws
  // what name resolution and the credentials throw.
  ServerPool(const GrpcEnvConfig& config, v1::SessionOptions options, GrpcEnvStats& stats);
  ~ServerPool();
  ServerPool(const ServerPool&) = delete;
  ServerPool& operator=(const ServerPool&) = delete;

  // The Spec of the first server that answers; throws std::runtime_error if none does.
  v1::Spec readSpec();
  // Creates every env's session; a server that fails meanwhile is recovered (user resets).
  void openSessions(SessionUser& user);
  // Best effort, with a short deadline; sessions also expire when idle. Not left to the
  // destructor: an env whose construction failed does not wait on servers that may be gone.
  void closeSessions();

  // One batch: begin(), add() per item, call(), then forEachResult() and recover().
  void begin();
  // The item for env's session, in the request to env's server.
  v1::BatchItem& add(int env);
  // One BatchStep per server with items, all in flight together.
  Failed call();
  // f(env, result) for each item of the servers that answered, server by server.
  void forEachResult(const ResultFn& f) const;
  // Reconnects the failed servers (or moves their sessions to other servers), recreates the
  // sessions of their envs and resets them through user. Returns those envs. Throws
  // std::runtime_error for a failure that retrying does not cure, or when no server answered
  // within give_up_after.
  std::vector<int> recover(const std::vector<int>& failed_servers, SessionUser& user);

  // item alone, on env's session, in one synchronous call; throws std::runtime_error naming
  // what and the server.
  v1::BatchItemResult callAlone(int env, v1::BatchItem item, const std::string& what);

  // The server (index into addresses()) each env's session lives on.
  std::span<const int> envServers() const { return env_servers_; }
  std::vector<std::string> addresses() const;

 private:
  using Clock = std::chrono::steady_clock;
  struct RpcError;

  struct Link {
    std::string address;
    // The dns:/// name's host it came from: TLS verifies the certificate against it (the
    // address is an IP), unless --tls-server-name says otherwise. Empty: given explicitly.
    std::string dns_host;
    std::shared_ptr<grpc::Channel> channel;
    std::unique_ptr<v1::ReachSim::Stub> stub;
    bool alive = true;  // false once its environments moved elsewhere
    // false once its name stopped resolving to it: no more sessions are moved there.
    bool listed = true;
    // The call of the current batch, reused between calls.
    v1::BatchStepRequest request;
    v1::BatchStepResponse response;
    std::vector<int> item_envs;
    std::unique_ptr<grpc::ClientContext> context;
    std::unique_ptr<grpc::ClientAsyncResponseReader<v1::BatchStepResponse>> rpc;
    grpc::Status status;
  };

  // A dns:/// entry of config.servers and what it resolved to last.
  struct ResolvedName {
    DnsName name;
    std::vector<std::string> addresses;  // sorted
    std::string last_error;              // of the latest failed re-resolution, logged once
  };

  struct Session {
    std::string id;
    int generation = 0;  // sessions created for this env so far
  };

  void log(const std::string& msg) const;
  void prepare(grpc::ClientContext& ctx, std::chrono::milliseconds deadline) const;
  std::string tlsHint() const;
  int sendAll();
  Failed failures() const;
  void checkAnswer(const Link& link) const;

  void addServers();
  int findServer(const std::string& address) const;
  void addLink(const std::string& address, const std::string& dns_host);
  void resolveAgain();
  void updateName(ResolvedName& n, std::vector<std::string> now);
  void connect(int s);
  void createSession(int env);

  std::vector<int> recoverServer(int failed, const RpcError& why, SessionUser& user);
  bool restartSessions(const std::vector<int>& envs, SessionUser& user, std::vector<int>& failing,
                       std::string& last);
  void resetSync(const std::vector<int>& envs, SessionUser& user);
  void failOverOrGiveUp(Clock::duration elapsed, const std::vector<int>& envs,
                        std::vector<int>& failing, const std::string& last);
  void moveEnvs(const std::vector<int>& from_servers, const std::vector<int>& envs);

  GrpcEnvConfig config_;
  v1::SessionOptions options_;
  GrpcEnvStats& stats_;
  std::shared_ptr<grpc::ChannelCredentials> credentials_;  // read once, reused on reconnects
  // A deque: links added by re-resolution leave the others (and their calls) in place.
  std::deque<Link> links_;
  std::vector<ResolvedName> names_;
  Clock::time_point resolved_at_;
  std::vector<Session> sessions_;  // per env
  std::vector<int> env_servers_;   // per env: index into links_
  grpc::CompletionQueue cq_;
};

}  // namespace reach::agent
