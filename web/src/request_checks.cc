#include "reach/web/request_checks.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "reach/web/run_folder.h"

using nlohmann::json;

namespace reach::web {
namespace {

std::string quoted(const char* key) { return std::string("'") + key + "'"; }

std::vector<std::string> stringList(const json& body, const char* key, std::size_t max_items) {
  std::vector<std::string> out;
  const auto it = body.find(key);
  if (it == body.end() || it->is_null()) return out;
  if (!it->is_array()) throw BadRequest(quoted(key) + " must be a list of strings");
  if (it->size() > max_items) {
    throw BadRequest(quoted(key) + " has " + std::to_string(it->size()) + " entries; at most " +
                     std::to_string(max_items) + " are allowed");
  }
  for (const auto& v : *it) {
    if (!v.is_string()) throw BadRequest(quoted(key) + " must be a list of strings");
    out.push_back(v.get<std::string>());
  }
  return out;
}

std::optional<std::int64_t> positive(const json& body, const char* key) {
  const auto it = body.find(key);
  if (it == body.end() || it->is_null()) return std::nullopt;
  if (!it->is_number_integer() || it->get<std::int64_t>() <= 0)
    throw BadRequest(quoted(key) + " must be a positive integer");
  return it->get<std::int64_t>();
}

double coordinate(const json& body, const char* key) {
  const auto it = body.find(key);
  if (it == body.end() || !it->is_number())
    throw BadRequest(quoted(key) + " must be a number (metres on the table)");
  const double v = it->get<double>();
  if (!std::isfinite(v)) throw BadRequest(quoted(key) + " must be finite");
  return v;
}

// Names shown in a message are cut short: the message must stay small whatever was sent.
std::string shown(std::string_view s) {
  constexpr std::size_t kShown = 40;
  return s.size() <= kShown ? std::string(s) : std::string(s.substr(0, kShown)) + "...";
}

bool isKeyChar(unsigned char c) { return std::isalnum(c) || c == '_'; }

void checkOverrideKey(std::string_view key, const std::string& which) {
  const auto segments = 1 + std::count(key.begin(), key.end(), '.');
  if (segments > kMaxOverrideKeySegments) {
    throw BadRequest(which + ": the key has " + std::to_string(segments) +
                     " dotted segments; a config nests at most " +
                     std::to_string(kMaxOverrideKeySegments) + " deep");
  }
  if (key.size() > kMaxOverrideKeyBytes) {
    throw BadRequest(which + ": the key is " + std::to_string(key.size()) +
                     " bytes long; at most " + std::to_string(kMaxOverrideKeyBytes) +
                     " are allowed");
  }
  const bool empty_segment = key.empty() || key.front() == '.' || key.back() == '.' ||
                             key.find("..") != std::string_view::npos;
  if (empty_segment || !std::all_of(key.begin(), key.end(),
                                    [](unsigned char c) { return isKeyChar(c) || c == '.'; })) {
    throw BadRequest(which + ": the key '" + shown(key) +
                     "' must be dotted names of letters, digits and '_' (e.g. "
                     "hyperparameters.lr)");
  }
}

// The deepest [ / { nesting of a flow value (brackets inside quotes count too: a bound, not a
// parser).
int flowNesting(std::string_view value) {
  int depth = 0, deepest = 0;
  for (const char c : value) {
    if (c == '[' || c == '{') deepest = std::max(deepest, ++depth);
    if ((c == ']' || c == '}') && depth > 0) --depth;
  }
  return deepest;
}

void checkOverrideValue(std::string_view value, const std::string& which) {
  if (value.size() > kMaxOverrideValueBytes) {
    throw BadRequest(which + ": the value is " + std::to_string(value.size()) +
                     " bytes long; at most " + std::to_string(kMaxOverrideValueBytes) +
                     " are allowed");
  }
  // One line: YAML's block nesting comes with new lines.
  if (std::any_of(value.begin(), value.end(),
                  [](unsigned char c) { return c < 0x20 || c == 0x7f; })) {
    throw BadRequest(which + ": the value must be one line without control characters");
  }
  // An alias may name the node it is in: a cycle the config's emitter would follow forever.
  if (value.find_first_of("&*") != std::string_view::npos)
    throw BadRequest(which + ": YAML anchors and aliases ('&', '*') are not allowed in a value");
  if (flowNesting(value) > kMaxOverrideValueNesting) {
    throw BadRequest(which + ": the value nests lists or maps more than " +
                     std::to_string(kMaxOverrideValueNesting) + " deep");
  }
}

}  // namespace

json parseJsonObject(std::string_view body) {
  if (body.size() > kMaxJsonBytes) {
    throw HttpError(413, "the JSON body is " + std::to_string(body.size()) +
                             " bytes long; the API takes at most " +
                             std::to_string(kMaxJsonBytes / 1024) + " KiB");
  }
  // The API's bodies are small flat objects: a deep or a wide one is refused while it is
  // parsed, before building it costs much (a map of 100000 keys, say).
  std::size_t events = 0;
  const json::parser_callback_t bound = [&events](int depth, json::parse_event_t, json&) {
    if (depth > kMaxJsonDepth) {
      throw BadRequest("the body nests deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    }
    if (++events > kMaxJsonEvents) {
      throw BadRequest("the body has more than " + std::to_string(kMaxJsonEvents) +
                       " keys and values");
    }
    return true;
  };
  json parsed = json::parse(body, bound, false);
  if (parsed.is_discarded()) throw BadRequest("the body is not valid JSON");
  if (!parsed.is_object()) throw BadRequest("the body must be a JSON object");
  return parsed;
}

void checkOverride(std::string_view assignment, std::size_t index) {
  const std::string which = "override " + std::to_string(index + 1);
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw BadRequest(which + " must be key=value (e.g. seed=2)");
  checkOverrideKey(assignment.substr(0, eq), which);
  checkOverrideValue(assignment.substr(eq + 1), which);
}

StartRequest parseStartRequest(const json& body) {
  StartRequest r;
  const auto config = body.find("config");
  if (config == body.end() || !config->is_string())
    throw BadRequest("'config' must name an experiment config (GET /api/configs)");
  r.config = config->get<std::string>();
  if (!isValidRunName(r.config))
    throw BadRequest("'config' must name a file of rl_client/experiments/");
  const auto name = body.find("name");
  if (name != body.end() && name->is_string()) r.name = name->get<std::string>();
  if (!r.name.empty() && !isValidRunName(r.name)) {
    throw BadRequest("run name '" + shown(r.name) +
                     "' is not allowed: use letters, digits, '.', '_' and '-' only, at most 128");
  }
  r.overrides = stringList(body, "overrides", kMaxOverrides);
  for (std::size_t i = 0; i < r.overrides.size(); ++i) checkOverride(r.overrides[i], i);
  r.episodes = positive(body, "episodes");
  return r;
}

std::optional<std::int64_t> parseEvalEpisodes(const json& body) {
  return positive(body, "episodes");
}

TryRequest parseTryRequest(const json& body) {
  if (!body.is_object()) throw BadRequest("the body must be a JSON object");
  TryRequest r;
  const auto name = body.find("run");
  if (name == body.end() || !name->is_string())
    throw BadRequest("'run' must name a run with a checkpoint");
  r.run = name->get<std::string>();
  if (!isValidRunName(r.run)) {
    throw BadRequest("run name '" + shown(r.run) +
                     "' is not allowed: use letters, digits, '.', '_' and '-' only");
  }
  r.x = coordinate(body, "x");
  r.y = coordinate(body, "y");
  const auto refine = body.find("refine");
  if (refine != body.end() && !refine->is_null()) {
    if (!refine->is_boolean()) throw BadRequest("'refine' must be true or false");
    r.refine = refine->get<bool>();
  }
  return r;
}

void checkRunFilePath(std::string_view relative) {
  const std::filesystem::path rel(relative);
  const bool long_path = relative.size() > kMaxFilePathBytes ||
                         std::distance(rel.begin(), rel.end()) > kMaxFilePathComponents;
  if (long_path) {
    throw BadRequest("file path '" + shown(relative) + "' is longer than " +
                     std::to_string(kMaxFilePathBytes) + " bytes or " +
                     std::to_string(kMaxFilePathComponents) + " components");
  }
  if (relative.empty() || rel.is_absolute() ||
      std::any_of(rel.begin(), rel.end(), [](const auto& c) { return c == ".."; })) {
    throw BadRequest("file path '" + shown(relative) +
                     "' must be relative to the run folder, without '..'");
  }
}

}  // namespace reach::web
