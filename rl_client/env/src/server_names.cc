#include "reach/agent/server_names.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <sys/socket.h>

#include <algorithm>
#include <charconv>
#include <memory>
#include <stdexcept>

namespace reach::agent {
namespace {

bool validPort(std::string_view port) {
  int value = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  return ec == std::errc() && end == port.data() + port.size() && value >= 1 && value <= 65535;
}

// Appended piece by piece: GCC 12 warns (-Wrestrict, falsely) on "[" + std::string.
std::string withPort(std::string_view host, bool brackets, std::string_view port) {
  std::string out;
  out.reserve(host.size() + port.size() + 3);
  if (brackets) out += '[';
  out += host;
  if (brackets) out += ']';
  out += ':';
  out += port;
  return out;
}

}  // namespace

std::optional<DnsName> parseDnsName(const std::string& entry) {
  if (!entry.starts_with("dns:")) return std::nullopt;
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("--server " + entry + ": " + why + " (expected dns:///NAME:PORT)");
  };
  if (!entry.starts_with(kDnsScheme)) {
    throw bad(entry.starts_with("dns://") ? "a DNS server authority is not supported"
                                          : "not a dns:/// name");
  }
  const std::string_view rest = std::string_view(entry).substr(kDnsScheme.size());
  const auto colon = rest.rfind(':');
  if (colon == std::string_view::npos) throw bad("no port");
  std::string_view host = rest.substr(0, colon);
  const std::string_view port = rest.substr(colon + 1);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  } else if (host.find(':') != std::string_view::npos) {
    throw bad("an IPv6 address needs brackets");
  }
  if (host.empty()) throw bad("no host");
  if (!validPort(port)) throw bad("port must be 1-65535");
  return DnsName{std::string(host), std::string(port)};
}

std::vector<std::string> resolveSystem(const std::string& host, const std::string& port) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const int rc = getaddrinfo(host.c_str(), port.c_str(), &hints, &found);
  if (rc != 0) throw std::runtime_error(gai_strerror(rc));
  const std::unique_ptr<addrinfo, decltype(&freeaddrinfo)> owner(found, &freeaddrinfo);
  std::vector<std::string> v4, v6;
  char text[INET6_ADDRSTRLEN];
  for (const addrinfo* a = found; a != nullptr; a = a->ai_next) {
    if (a->ai_family == AF_INET) {
      const auto* in = reinterpret_cast<const sockaddr_in*>(a->ai_addr);
      if (inet_ntop(AF_INET, &in->sin_addr, text, sizeof(text))) {
        v4.push_back(withPort(text, false, port));
      }
    } else if (a->ai_family == AF_INET6) {
      const auto* in6 = reinterpret_cast<const sockaddr_in6*>(a->ai_addr);
      if (inet_ntop(AF_INET6, &in6->sin6_addr, text, sizeof(text))) {
        v6.push_back(withPort(text, true, port));
      }
    }
  }
  return v4.empty() ? v6 : v4;
}

std::vector<std::string> resolveName(const DnsName& name, const NameResolver& resolver) {
  std::vector<std::string> addresses;
  try {
    addresses = resolver ? resolver(name.host, name.port) : resolveSystem(name.host, name.port);
  } catch (const std::exception& e) {
    throw std::runtime_error("--server " + dnsEntry(name) + " does not resolve: " + e.what());
  }
  if (addresses.empty()) {
    throw std::runtime_error("--server " + dnsEntry(name) + " resolves to no address");
  }
  std::sort(addresses.begin(), addresses.end());
  addresses.erase(std::unique(addresses.begin(), addresses.end()), addresses.end());
  return addresses;
}

std::string dnsEntry(const DnsName& name) {
  return std::string(kDnsScheme) +
         withPort(name.host, name.host.find(':') != std::string::npos, name.port);
}

std::string joinedAddresses(const std::vector<std::string>& addresses) {
  std::string out;
  for (const auto& a : addresses) out += (out.empty() ? "" : " ") + a;
  return out.empty() ? "none" : out;
}

}  // namespace reach::agent
