#pragma once
// Channels to a reach-server with the settings both sides agree on (rpc_settings.h) and the
// client's TLS and token (rpc_security.h). The gRPC types are only declared here, so the
// header stays light; callers that make calls include <grpcpp/grpcpp.h> themselves.
#include <memory>
#include <string>

#include "reach/common/rpc_security.h"

namespace grpc {
class Channel;
class ChannelArguments;
class ChannelCredentials;
class ClientContext;
}  // namespace grpc

namespace reach::rpc {

// TLS credentials from the security's PEM files, or plaintext ones without --tls-ca. Reads
// the files now (throws std::runtime_error if one is unreadable, std::invalid_argument for
// an impossible combination); keep the result for reconnects.
std::shared_ptr<grpc::ChannelCredentials> channelCredentials(const ClientSecurity& security);

// Sets the message-size limits, keepalive and the TLS server-name override on args.
void applyChannelSettings(const ClientSecurity& security, grpc::ChannelArguments& args);

// A channel to address with both of the above (no extra arguments).
std::shared_ptr<grpc::Channel> makeChannel(const std::string& address,
                                           const ClientSecurity& security);

// Adds the token (if any) to a call; every call to a server with a token needs it.
void authorize(grpc::ClientContext& context, const ClientSecurity& security);

}  // namespace reach::rpc
