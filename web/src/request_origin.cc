// Cross-site request forgery: without a token, reach-web on loopback takes any request that
// reaches it, and a web page the user visits can send one (an HTML form, or a fetch with
// mode "no-cors" and a text/plain body: neither needs a CORS preflight). A request that
// changes state is therefore taken only from reach-web's own page or from a client that is
// not a browser: browsers send Origin (and Sec-Fetch-Site) with every POST, and cannot send a
// cross-site application/json body without a preflight that reach-web never answers.
//
// DNS rebinding: a page whose own name is made to resolve to 127.0.0.1 is same-origin with a
// loopback reach-web, and may read it as well as post to it; but its requests name that page's
// host in Host. On loopback, every request must therefore name a loopback host.
#include <algorithm>
#include <cctype>

#include "reach/common/rpc_security.h"
#include "web_app.h"

namespace reach::web {
namespace {

bool changesState(const std::string& method) {
  return method == "POST" || method == "PUT" || method == "DELETE" || method == "PATCH";
}

std::string lowered(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trimmed(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

// A header's value as a message may repeat it: cut short (headers can be 8 KiB).
std::string shownHeader(const std::string& value) {
  constexpr std::size_t kShown = 80;
  return "'" + (value.size() <= kShown ? value : value.substr(0, kShown) + "...") + "'";
}

// "http://127.0.0.1:8080" -> "127.0.0.1:8080"; empty for "null" or what is not
// scheme://host[:port].
std::string originAuthority(const std::string& origin) {
  const auto sep = origin.find("://");
  if (sep == std::string::npos || sep == 0) return {};
  const std::string authority = origin.substr(sep + 3);
  if (authority.find_first_of("/?#@ \t") != std::string::npos) return {};
  return lowered(authority);
}

bool isJsonType(const std::string& content_type) {
  return lowered(trimmed(content_type.substr(0, content_type.find(';')))) == "application/json";
}

std::optional<Refusal> foreignOrigin(const httplib::Request& req) {
  if (lowered(trimmed(req.get_header_value("Sec-Fetch-Site"))) == "cross-site") {
    return Refusal{403, "a " + req.method +
                            " from another site's page is refused (Sec-Fetch-Site: "
                            "cross-site): use reach-web's own page, or a client that is not a "
                            "browser (curl, a script)"};
  }
  if (!req.has_header("Origin")) return std::nullopt;  // not sent by a browser's page
  const std::string origin = req.get_header_value("Origin");
  const std::string host = lowered(trimmed(req.get_header_value("Host")));
  if (req.get_header_value_count("Origin") == 1 && !host.empty() &&
      originAuthority(trimmed(origin)) == host)
    return std::nullopt;
  return Refusal{403, "Origin " + shownHeader(origin) + " is not this server's own (Host " +
                          shownHeader(host) + "): a " + req.method +
                          " is taken only from reach-web's own page, or from a client that "
                          "sends no Origin header (curl, a script)"};
}

// "localhost:8080" -> "localhost", "[::1]:8080" -> "[::1]": the Host without its port.
std::string withoutPort(const std::string& host) {
  const auto colon = host.rfind(':');
  if (colon == std::string::npos) return host;
  const auto port = host.begin() + static_cast<std::ptrdiff_t>(colon) + 1;
  if (!std::all_of(port, host.end(), [](unsigned char c) { return std::isdigit(c); })) return host;
  return host.substr(0, colon);
}

// 127.0.0.0/8 literals, [::1], localhost and its subdomains (which browsers resolve to loopback
// themselves).
bool isLoopbackName(const std::string& name) {
  if (rpc::isLoopbackHost(name)) return true;
  return name.size() > 10 && name.ends_with(".localhost") &&
         name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789.-") == std::string::npos;
}

}  // namespace

std::optional<Refusal> foreignHostRefusal(const httplib::Request& req) {
  const std::string host = lowered(trimmed(req.get_header_value("Host")));
  if (req.get_header_value_count("Host") == 1 && isLoopbackName(withoutPort(host)))
    return std::nullopt;
  return Refusal{
      403, "Host " + shownHeader(host) +
               " is not a loopback name (127.0.0.1, [::1], localhost): reach-web listens on "
               "loopback and then answers only to loopback names, so that a page whose name "
               "resolves to 127.0.0.1 (DNS rebinding) cannot use it. Open it as "
               "http://127.0.0.1:PORT/, or to reach it by another name or from another machine "
               "start it with --listen on that address, --allow-remote and --token-file (with "
               "--tls-cert/--tls-key, or --insecure)"};
}

std::optional<Refusal> crossSiteRefusal(const httplib::Request& req) {
  if (!changesState(req.method)) return std::nullopt;
  if (auto foreign = foreignOrigin(req)) return foreign;
  // A body, or a declared type even of an empty one (an empty HTML form declares one), must
  // be JSON: a page cannot send that to another site without a preflight.
  const std::size_t types = req.get_header_value_count("Content-Type");
  if (!carriesBody(req) && types == 0) return std::nullopt;
  const std::string type = req.get_header_value("Content-Type");
  if (types == 1 && isJsonType(type)) return std::nullopt;
  return Refusal{415, "the request body must be JSON: send Content-Type: application/json (" +
                          (types == 0   ? std::string("none was given")
                           : types == 1 ? "not " + shownHeader(type)
                                        : std::string("once, not several")) +
                          ")"};
}

}  // namespace reach::web
