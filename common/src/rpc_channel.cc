#include "reach/common/rpc_channel.h"

#include <grpcpp/grpcpp.h>

#include "reach/common/rpc_settings.h"

namespace reach::rpc {

std::shared_ptr<grpc::ChannelCredentials> channelCredentials(const ClientSecurity& security) {
  security.validate();
  if (!security.tls()) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = readSecretFile(security.tls_ca_file, "--tls-ca");
  if (!security.tls_cert_file.empty()) {
    ssl.pem_cert_chain = readSecretFile(security.tls_cert_file, "--tls-cert");
    ssl.pem_private_key = readSecretFile(security.tls_key_file, "--tls-key");
  }
  return grpc::SslCredentials(ssl);
}

void applyChannelSettings(const ClientSecurity& security, grpc::ChannelArguments& args) {
  args.SetMaxReceiveMessageSize(static_cast<int>(kMaxResponseBytes));
  args.SetMaxSendMessageSize(static_cast<int>(kMaxRequestBytes));
  args.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, kKeepaliveTimeMs);
  args.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, kKeepaliveTimeoutMs);
  args.SetInt(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, kKeepalivePermitWithoutCalls ? 1 : 0);
  args.SetInt(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, kMaxPingsWithoutData);
  if (security.tls() && !security.tls_server_name.empty()) {
    args.SetSslTargetNameOverride(security.tls_server_name);
  }
}

std::shared_ptr<grpc::Channel> makeChannel(const std::string& address,
                                           const ClientSecurity& security) {
  grpc::ChannelArguments args;
  applyChannelSettings(security, args);
  return grpc::CreateCustomChannel(address, channelCredentials(security), args);
}

void authorize(grpc::ClientContext& context, const ClientSecurity& security) {
  if (security.token.empty()) return;
  std::string value(kBearerPrefix);
  value += security.token;
  context.AddMetadata(std::string(kAuthorizationKey), value);
}

}  // namespace reach::rpc
