#pragma once
// The gRPC settings reach-server and its clients must agree on, defined once: message-size
// limits (a client must accept the largest reply the server may send, the server need accept
// no more than a client sends) and keepalive (the server must tolerate the client's pings,
// or it closes the connection with GOAWAY "too_many_pings"). Plain constants, no gRPC
// headers: each side applies them to its own builder or channel arguments.
#include <cstddef>

namespace reach::rpc {

// A camera reply carries RGB (3 B per pixel, or a PNG that may come out slightly larger)
// and optionally float depth (4 B per pixel).
inline constexpr std::size_t kCameraBytesPerPixel = 4 + 4;
// Everything in a reply besides the pixels (intrinsics, pose, field tags), with room to spare.
inline constexpr std::size_t kMessageMarginBytes = std::size_t{1} << 20;

constexpr std::size_t responseBytesForFrame(std::size_t width, std::size_t height) {
  return width * height * kCameraBytesPerPixel + kMessageMarginBytes;
}

// The largest camera frame a server may permit (scene camera.max_width x max_height): a
// server whose scene allows more refuses to start, so every client can read every reply.
inline constexpr std::size_t kMaxFrameSide = 4096;
// What clients accept and the most a server may send (129 MiB).
inline constexpr std::size_t kMaxResponseBytes =
    responseBytesForFrame(kMaxFrameSide, kMaxFrameSide);
// Requests are small (a BatchStep of 256 items is about 40 kB). The server accepts no more,
// which bounds what a peer can make it buffer before any authentication.
inline constexpr std::size_t kMaxRequestBytes = std::size_t{4} << 20;

// Client keepalive: an idle connection is pinged every kKeepaliveTimeMs, also between calls,
// so that a connection a NAT or firewall dropped silently, or a vanished server, is noticed
// before the next step has to wait for its deadline.
inline constexpr int kKeepaliveTimeMs = 30000;
inline constexpr int kKeepaliveTimeoutMs = 10000;
inline constexpr bool kKeepalivePermitWithoutCalls = true;
// 0: keep pinging an idle connection (gRPC's default stops after two pings without data).
inline constexpr int kMaxPingsWithoutData = 0;

// Server side: the shortest interval between pings without data it accepts. Half the
// client's interval, so timer jitter never makes a well-behaved client look abusive.
inline constexpr int kMinRecvPingIntervalWithoutDataMs = kKeepaliveTimeMs / 2;
static_assert(kMinRecvPingIntervalWithoutDataMs < kKeepaliveTimeMs,
              "the server must accept the client's keepalive pings");
static_assert(kMaxResponseBytes < (std::size_t{1} << 31), "gRPC takes message limits as int");

}  // namespace reach::rpc
