// Request bodies, read by reach-web itself. cpp-httplib 0.11 applies set_payload_max_length
// only to a Content-Length it is told in advance: a chunked body (read_content_chunked), one
// without a length (read until the connection closes), a compressed one (counted before it is
// inflated) and multipart parts are appended to memory whatever their size. So every route
// that takes a body reads it through a content reader that counts the bytes as they come.
#include <nlohmann/json.hpp>

#include "reach/web/request_checks.h"
#include "web_app.h"

namespace reach::web {
namespace {

// A body up to this size is read to its end, and dropped past kMaxBodyBytes, so that a client
// that sends it all before reading (most do) still gets the 413; a longer one is cut off. The
// sizes are of what httplib hands over, after inflating a compressed body: 16 MiB of that
// cost 40 ms, hence less for those.
constexpr std::size_t kDrainBytes = 16 << 20;
constexpr std::size_t kDrainInflatedBytes = 4 << 20;

struct BodyRead {
  std::string body;
  std::size_t seen = 0;
  bool complete = false;  // read to its end, as its framing says
};

BodyRead readBody(const httplib::Request& req, const httplib::ContentReader& reader) {
  const std::size_t drain = req.has_header("Content-Encoding") ? kDrainInflatedBytes : kDrainBytes;
  BodyRead r;
  r.complete = reader([&r, drain](const char* data, std::size_t n) {
    r.seen += n;
    if (r.seen <= kMaxBodyBytes) r.body.append(data, n);
    return r.seen <= drain;
  });
  return r;
}

}  // namespace

bool carriesBody(const httplib::Request& req) {
  if (req.has_header("Transfer-Encoding")) return true;
  const std::string length = req.get_header_value("Content-Length");
  return !length.empty() && length != "0";
}

void sendErrorAndClose(httplib::Response& res, int status, const std::string& message) {
  // httplib 0.11 keeps a connection open unless writing to it fails, but the bytes after a
  // body that was not read to its end are not a request: the answer comes from a provider
  // that reports a failure once it has written all of it, and the connection is closed.
  auto body = std::make_shared<std::string>(jsonText({{"error", message}}));
  res.status = status;
  res.set_header("Connection", "close");
  res.set_content_provider(body->size(), "application/json",
                           [body](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                             sink.write(body->data() + offset, length);
                             return false;
                           });
}

httplib::Server::HandlerWithContentReader withBody(BodyHandler f) {
  return [f = std::move(f)](const httplib::Request& req, httplib::Response& res,
                            const httplib::ContentReader& reader) {
    // httplib parses multipart bodies into parts of any size; no route takes one.
    if (req.is_multipart_form_data())
      return sendErrorAndClose(res, 400, "the body must be JSON, not multipart/form-data");
    const BodyRead r = readBody(req, reader);
    // 413 from httplib itself: a Content-Length over set_payload_max_length (not read).
    if (r.seen > kMaxBodyBytes || res.status == 413) {
      if (r.complete || res.status == 413) return sendError(res, 413, kBodyTooLarge);
      return sendErrorAndClose(res, 413, kBodyTooLarge);
    }
    if (!r.complete) {
      return sendErrorAndClose(res, res.status == 415 ? 415 : 400,
                               "the request body could not be read (cut short, a bad chunked "
                               "encoding or an unknown Content-Encoding)");
    }
    res.status = -1;  // the reader's bookkeeping; the route sets its own
    guarded([&](const httplib::Request& q, httplib::Response& s) { f(q, r.body, s); })(req, res);
  };
}

}  // namespace reach::web
