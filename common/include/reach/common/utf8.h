#pragma once
// UTF-8 validity of text read from files and requests (configs, run names): JSON and the
// browser take only UTF-8, so text that is not is refused where it enters, with where it
// breaks, instead of failing far away in a JSON encoder.
#include <cstddef>
#include <optional>
#include <string_view>

namespace reach {

// The offset of the first byte that does not begin or continue a well-formed UTF-8 sequence
// (overlong forms, surrogates and code points past U+10FFFF are ill-formed), or nullopt.
std::optional<std::size_t> firstInvalidUtf8(std::string_view text);

}  // namespace reach
