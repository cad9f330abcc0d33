// ServerPool's re-resolution of dns:/// names during a recovery: new addresses become
// servers that sessions can move to, gone ones are no longer listed.
#include <algorithm>
#include <iterator>

#include "reach/agent/server_names.h"
#include "server_pool.h"

namespace reach::agent {
namespace {

// The items of a that are not in b (both sorted).
std::vector<std::string> missingFrom(const std::vector<std::string>& a,
                                     const std::vector<std::string>& b) {
  std::vector<std::string> out;
  std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

}  // namespace

// Resolves the dns:/// names again (during a recovery, at most every resolve_every): new
// addresses become servers that moved sessions can go to; a failed lookup keeps the
// addresses known so far.
void ServerPool::resolveAgain() {
  if (names_.empty() || Clock::now() - resolved_at_ < config_.reconnect.resolve_every) return;
  for (auto& n : names_) {
    try {
      updateName(n, resolveName(n.name, config_.resolve));
      n.last_error.clear();
    } catch (const std::runtime_error& e) {
      if (n.last_error != e.what()) {
        log(std::string(e.what()) + "; keeping its " + std::to_string(n.addresses.size()) +
            " known servers");
      }
      n.last_error = e.what();
    }
  }
  resolved_at_ = Clock::now();
}

void ServerPool::updateName(ResolvedName& n, std::vector<std::string> now) {
  if (now == n.addresses) return;
  const auto added = missingFrom(now, n.addresses);
  const auto gone = missingFrom(n.addresses, now);
  log(dnsEntry(n.name) + " now resolves to " + std::to_string(now.size()) +
      " servers: " + joinedAddresses(now) + " (new: " + joinedAddresses(added) +
      "; gone: " + joinedAddresses(gone) + ")");
  for (const auto& address : added) {
    const int s = findServer(address);
    if (s < 0) {
      addLink(address, n.name.host);
    } else if (!links_[s].dns_host.empty()) {
      // Back after it had gone from the name (a replacement on the same address): usable
      // again, on a fresh channel.
      links_[s].alive = true;
      links_[s].listed = true;
      connect(s);
    }
  }
  for (const auto& address : gone) {
    const int s = findServer(address);
    if (s >= 0 && !links_[s].dns_host.empty()) links_[s].listed = false;
  }
  n.addresses = std::move(now);
}

}  // namespace reach::agent
