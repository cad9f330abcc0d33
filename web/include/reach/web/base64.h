#pragma once
// Standard base64 (RFC 4648, with padding): camera frames inside JSON answers.
#include <string>
#include <string_view>

namespace reach::web {

std::string base64(std::string_view bytes);

}  // namespace reach::web
