#include "reach/web/web_server.h"

#include <thread>

#include "reach/common/rpc_security.h"
#include "reach/nn/binary_io.h"
#include "reach/web/request_checks.h"
#include "reach/web/web_routes.h"
#include "web_app.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace reach::web {
namespace {

// As reach-server: plaintext and no token only on loopback.
void checkSecurity(const WebOptions& o, const std::string& token, bool loopback) {
  const bool tls = !o.tls_cert_file.empty();
  if (tls != !o.tls_key_file.empty())
    throw std::runtime_error("--tls-cert and --tls-key go together (certificate and its key)");
  if (o.insecure && tls) throw std::runtime_error("--insecure contradicts --tls-cert: choose one");
  if (loopback) return;
  if (!o.allow_remote) {
    throw std::runtime_error("--listen " + o.listen +
                             " is not a loopback address; pass --allow-remote (with a token "
                             "and TLS) to open the page to the network deliberately");
  }
  if (token.empty())
    throw std::runtime_error(
        "--allow-remote needs --token-file (or REACH_TOKEN): anyone could "
        "start processes on this machine otherwise");
  if (!tls && !o.insecure)
    throw std::runtime_error(
        "--allow-remote without TLS would send the token in plaintext: "
        "give --tls-cert and --tls-key, or --insecure on a trusted network");
}

std::string cookieToken(const httplib::Request& req) {
  const std::string cookies = req.get_header_value("Cookie");
  const std::string key = "reach_token=";
  for (std::size_t at = cookies.find(key); at != std::string::npos;
       at = cookies.find(key, at + 1)) {
    if (at == 0 || cookies[at - 1] == ' ' || cookies[at - 1] == ';') {
      const std::size_t start = at + key.size();
      return cookies.substr(start, cookies.find(';', start) - start);
    }
  }
  return {};
}

bool hasToken(const httplib::Request& req, const std::string& token) {
  const std::string auth = req.get_header_value("Authorization");
  if (auth.starts_with("Bearer ") && rpc::constantTimeEqual(auth.substr(7), token)) return true;
  return rpc::constantTimeEqual(cookieToken(req), token);
}

// httplib reads the body of a PUT, PATCH, DELETE or PRI request into memory, whatever its size,
// before it finds that no route takes one: such requests are answered before that, unread.
bool servedMethod(const std::string& method) {
  return method == "GET" || method == "HEAD" || method == "POST" || method == "OPTIONS";
}

// An answer before routing: the body, if any, is left unread, so the connection closes.
void refuse(const httplib::Request& req, httplib::Response& res, int status,
            const std::string& message) {
  if (carriesBody(req)) return sendErrorAndClose(res, status, message);
  sendError(res, status, message);
}

// Answers the refusal, if there is one; true when it did.
bool refused(const std::optional<Refusal>& refusal, const httplib::Request& req,
             httplib::Response& res) {
  if (refusal) refuse(req, res, refusal->status, refusal->message);
  return refusal.has_value();
}

// On loopback, a request must name a loopback Host (DNS rebinding). With a token, a request
// carries it as a bearer header or cookie (/?token= sets the cookie); cross-site requests that
// would change state, unserved methods and long paths are refused.
httplib::Server::HandlerResponse preRouting(const std::string& token, bool loopback,
                                            const httplib::Request& req, httplib::Response& res) {
  using R = httplib::Server::HandlerResponse;
  if (loopback && refused(foreignHostRefusal(req), req, res)) return R::Handled;
  if (!token.empty() && !hasToken(req, token)) {
    if (req.path == "/" && req.has_param("token") &&
        rpc::constantTimeEqual(req.get_param_value("token"), token)) {
      res.set_header("Set-Cookie", "reach_token=" + token + "; HttpOnly; SameSite=Strict; Path=/");
      res.set_redirect("/");
      return R::Handled;
    }
    refuse(req, res, 401,
           "a token is required: open /?token=<token> or send Authorization: Bearer");
    return R::Handled;
  }
  if (refused(crossSiteRefusal(req), req, res)) return R::Handled;
  if (!servedMethod(req.method)) {
    refuse(req, res, 404, "no such page: " + req.path);
    return R::Handled;
  }
  if (req.path.size() > kMaxPathBytes) {
    refuse(req, res, 414,
           "the path is longer than " + std::to_string(kMaxPathBytes) + " bytes (after decoding)");
    return R::Handled;
  }
  return R::Unhandled;
}

void mountFiles(httplib::Server& s, const fs::path& root) {
  const auto mount = [&](const std::string& at, const fs::path& dir) {
    if (!s.set_mount_point(at, dir.string()))
      throw std::runtime_error("reach-web: " + dir.string() + " is missing (--source-root?)");
  };
  mount("/static", root / "web" / "static");
  mount("/robots", root / "robots");
  // Only the page's libraries, not every package the tests installed.
  for (const char* pkg : {"three", "urdf-loader", "uplot"}) {
    const fs::path dir = root / "web" / "node_modules" / pkg;
    if (!fs::is_directory(dir)) {
      throw std::runtime_error("reach-web: " + dir.string() +
                               " is missing; run `npm ci` in web/ (scripts/setup-web.sh)");
    }
    mount(std::string("/vendor/") + pkg, dir);
  }
  s.Get("/", guarded([root](const httplib::Request&, httplib::Response& res) {
          res.set_content(nn::loadBytes((root / "web" / "static" / "index.html").string()),
                          "text/html; charset=utf-8");
        }));
}

std::unique_ptr<httplib::Server> makeServer(const WebOptions& o) {
  if (o.tls_cert_file.empty()) return std::make_unique<httplib::Server>();
  auto s = std::make_unique<httplib::SSLServer>(o.tls_cert_file.c_str(), o.tls_key_file.c_str());
  if (!s->is_valid())
    throw std::runtime_error("--tls-cert/--tls-key: cannot load " + o.tls_cert_file +
                             " and its key");
  return s;
}

// Routes are matched in the order they were added: this one, last, takes every other POST
// before httplib would read its body into memory (and reads it as the routes do).
void addUnknownPost(httplib::Server& s) {
  s.Post(".*", withBody([](const httplib::Request& req, const std::string&, httplib::Response&) {
           throw NotFound("no such page: " + req.path);
         }));
}

void addErrorAnswers(httplib::Server& s) {
  s.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty() || res.has_header("Content-Type")) return;  // a route's own answer
    if (res.status == 404) return sendError(res, 404, "no such page: " + req.path);
    if (res.status == 413) return sendError(res, 413, kBodyTooLarge);
    sendError(res, res.status, "HTTP " + std::to_string(res.status) + " for " + req.path);
  });
}

}  // namespace

WebApp::WebApp(const WebOptions& o)
    : options(o),
      source_root(fs::absolute(o.source_root)),
      runs(o.runs_dir),
      sim(o.server, o.server_security),
      processes(o.reach_agent, o.server),
      trials(runs, sim, o.server, o.server_security) {}

WebRoutes::WebRoutes(const WebOptions& options) : app_(std::make_unique<WebApp>(options)) {}

WebRoutes::~WebRoutes() = default;

void WebRoutes::install(httplib::Server& s, const std::string& token) {
  s.set_payload_max_length(kMaxBodyBytes);  // a Content-Length over it is not even read
  const bool loopback = rpc::isLoopbackHost(rpc::splitListen(app_->options.listen).host);
  s.set_pre_routing_handler([token, loopback](const httplib::Request& req, httplib::Response& res) {
    return preRouting(token, loopback, req, res);
  });
  mountFiles(s, app_->source_root);
  addApiRoutes(s, *app_);
  addControlRoutes(s, *app_);
  addLiveUpdates(s, *app_);
  addUnknownPost(s);
  addErrorAnswers(s);
}

struct WebServer::Impl {
  std::unique_ptr<WebRoutes> routes;
  std::unique_ptr<httplib::Server> http;
  std::thread thread;
  std::string host;
  int port = 0;
  bool tls = false;
};

WebServer::WebServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

std::unique_ptr<WebServer> WebServer::start(const WebOptions& o) {
  const rpc::HostPort hp = rpc::splitListen(o.listen);
  const std::string token = rpc::loadToken(o.token_file);
  checkSecurity(o, token, rpc::isLoopbackHost(hp.host));
  fs::create_directories(o.runs_dir);
  auto impl = std::make_unique<Impl>();
  impl->routes = std::make_unique<WebRoutes>(o);
  impl->http = makeServer(o);
  impl->tls = !o.tls_cert_file.empty();
  httplib::Server& s = *impl->http;
  const int threads = std::max(4, o.threads);
  s.new_task_queue = [threads] {
    return new httplib::ThreadPool(static_cast<std::size_t>(threads));
  };
  impl->routes->install(s, token);
  // The socket wants "::1", not "[::1]".
  const bool bracketed = hp.host.size() > 2 && hp.host.front() == '[' && hp.host.back() == ']';
  impl->host = bracketed ? hp.host.substr(1, hp.host.size() - 2) : hp.host;
  impl->port = hp.port == 0 ? s.bind_to_any_port(impl->host)
                            : (s.bind_to_port(impl->host, hp.port) ? hp.port : -1);
  if (impl->port < 0)
    throw std::runtime_error("reach-web: cannot listen on " + o.listen + " (in use?)");
  impl->thread = std::thread([&s] { s.listen_after_bind(); });
  return std::unique_ptr<WebServer>(new WebServer(std::move(impl)));
}

WebServer::~WebServer() { stop(); }

void WebServer::stop() {
  if (!impl_->thread.joinable()) return;
  impl_->http->stop();
  impl_->thread.join();
}

int WebServer::port() const { return impl_->port; }

std::string WebServer::url() const {
  const bool v6 = impl_->host.find(':') != std::string::npos;
  return std::string(impl_->tls ? "https://" : "http://") +
         (v6 ? "[" + impl_->host + "]" : impl_->host) + ":" + std::to_string(impl_->port) + "/";
}

// ---------------------------------------------------------------- helpers of the routes

std::string jsonText(const json& value) {
  return value.dump(-1, ' ', false, json::error_handler_t::replace);
}

void sendJson(httplib::Response& res, const json& body, int status) {
  res.status = status;
  res.set_content(jsonText(body), "application/json");
}

void sendError(httplib::Response& res, int status, const std::string& message) {
  sendJson(res, {{"error", message}}, status);
}

httplib::Server::Handler guarded(
    std::function<void(const httplib::Request&, httplib::Response&)> f) {
  return [f = std::move(f)](const httplib::Request& req, httplib::Response& res) {
    try {
      f(req, res);
    } catch (const HttpError& e) {
      sendError(res, e.status, e.what());
    } catch (const std::exception& e) {
      sendError(res, 500, std::string("reach-web: ") + e.what());
    }
  };
}

}  // namespace reach::web
