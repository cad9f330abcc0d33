#pragma once
// `--server` entries of the form dns:///NAME:PORT: one name for many replicas (a Kubernetes
// headless Service, a compose service), expanded into one address per replica so that
// sessions spread over all of them. gRPC's own resolution of such a name would give one
// channel whose pick_first policy puts every session on one replica. Plain HOST:PORT
// entries are not expanded. No gRPC here.
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace reach::agent {

inline constexpr std::string_view kDnsScheme = "dns:///";

struct DnsName {
  std::string host;  // without brackets for IPv6 literals
  std::string port;  // decimal, 1-65535
};

// nullopt for entries without the dns:/// prefix (used as given). Throws
// std::invalid_argument for a dns: entry that is not dns:///HOST:PORT (an authority, as in
// dns://8.8.8.8/name:port, is not supported; the system resolver answers).
std::optional<DnsName> parseDnsName(const std::string& entry);

// The addresses of a name as "IPV4:PORT" or "[IPV6]:PORT", in any order. Throws
// std::runtime_error saying why when the name does not resolve.
using NameResolver =
    std::function<std::vector<std::string>(const std::string& host, const std::string& port)>;

// The system resolver (getaddrinfo): the IPv4 addresses when the name has any, else the
// IPv6 ones, so a dual-stack replica counts once (and "localhost" means 127.0.0.1, where
// reach-server listens by default).
std::vector<std::string> resolveSystem(const std::string& host, const std::string& port);

// resolver's answer for name, sorted and without duplicates (the same replica set always
// gives the same session placement). Throws std::runtime_error naming the entry when the
// name does not resolve or resolves to nothing.
std::vector<std::string> resolveName(const DnsName& name, const NameResolver& resolver);

// "dns:///HOST:PORT" (brackets around an IPv6 literal), for messages.
std::string dnsEntry(const DnsName& name);
// Addresses for a message: space-separated, "none" for none.
std::string joinedAddresses(const std::vector<std::string>& addresses);

}  // namespace reach::agent
