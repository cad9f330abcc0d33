#pragma once
// What a request may carry, checked before anything recursive or costly sees it: the body's
// size and nesting, and every field of the JSON bodies (web/API.md). Each check throws
// BadRequest with what to fix. The bounds keep the worst request of 1 MiB far below 50 ms
// of CPU: the trainer's config parser builds and re-emits a YAML tree per override, and an
// override key nested 200000 deep overflowed its stack (quadratic below that).
#include <cstddef>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "reach/web/http_errors.h"

namespace reach::web {

inline constexpr std::size_t kMaxBodyBytes = 1 << 20;  // any body, however it is encoded
// The API's JSON bodies are flat objects of a few hundred bytes; parsing 1 MiB of JSON took
// 15-25 ms on its own.
inline constexpr std::size_t kMaxJsonBytes = 64 << 10;
inline constexpr int kMaxJsonDepth = 16;
inline constexpr std::size_t kMaxJsonEvents = 4096;  // keys, values, starts and ends
// Each override costs the config parser a YAML load and a re-emitted tree: 64 of 1 KiB took
// 50 ms.
inline constexpr std::size_t kMaxOverrides = 32;
inline constexpr std::size_t kMaxOverrideKeyBytes = 128;
inline constexpr int kMaxOverrideKeySegments = 8;  // "a.b.c": 3 segments
inline constexpr std::size_t kMaxOverrideValueBytes = 512;
inline constexpr int kMaxOverrideValueNesting = 8;  // [ and { inside a value
// A request's path: the routes' regular expressions cost up to 7 ms on the 8 KiB that httplib
// lets through.
inline constexpr std::size_t kMaxPathBytes = 1024;
inline constexpr std::size_t kMaxFilePathBytes = 256;
inline constexpr int kMaxFilePathComponents = 8;

// The body as a JSON object of at most kMaxJsonBytes (413 beyond), nested at most
// kMaxJsonDepth deep, of at most kMaxJsonEvents parser events.
nlohmann::json parseJsonObject(std::string_view body);

// One override "key=value" (reach-agent --set): the key dotted segments of [A-Za-z0-9_],
// the value one line of YAML without anchors or aliases, each within the bounds above.
// `index` names it in the message.
void checkOverride(std::string_view assignment, std::size_t index);

// POST /api/runs.
struct StartRequest {
  std::string config;
  std::string name;  // empty: reach-web chooses one
  std::vector<std::string> overrides;
  std::optional<std::int64_t> episodes;
};
StartRequest parseStartRequest(const nlohmann::json& body);

// POST /api/runs/<name>/eval: its optional "episodes".
std::optional<std::int64_t> parseEvalEpisodes(const nlohmann::json& body);

// POST /api/try (the table's bounds are checked once reach-server gave them).
struct TryRequest {
  std::string run;
  double x = 0, y = 0;
  bool refine = true;
};
TryRequest parseTryRequest(const nlohmann::json& body);

// A file path inside a run (GET /api/runs/<name>/files/<file>): relative, no "..", short.
void checkRunFilePath(std::string_view relative);

}  // namespace reach::web
