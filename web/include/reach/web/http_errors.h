#pragma once
// What can be wrong with a request, as exceptions the routes turn into an HTTP status and a
// JSON {"error": message}: the message says what to fix.
#include <stdexcept>

namespace reach::web {

struct HttpError : std::runtime_error {
  HttpError(int status, const std::string& message) : std::runtime_error(message), status(status) {}
  int status;
};
struct BadRequest : HttpError {  // malformed, or a path that leads where it may not
  explicit BadRequest(const std::string& m) : HttpError(400, m) {}
};
struct NotFound : HttpError {
  explicit NotFound(const std::string& m) : HttpError(404, m) {}
};
struct Conflict : HttpError {  // e.g. a run that is already running
  explicit Conflict(const std::string& m) : HttpError(409, m) {}
};
struct Unprocessable : HttpError {  // well-formed but wrong, e.g. a config that does not parse
  explicit Unprocessable(const std::string& m) : HttpError(422, m) {}
};
struct ServerError : HttpError {  // reach-server did not answer or refused
  explicit ServerError(const std::string& m) : HttpError(502, m) {}
};

}  // namespace reach::web
