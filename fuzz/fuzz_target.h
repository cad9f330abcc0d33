#pragma once
// What every fuzz target here is: LLVMFuzzerTestOneInput over one input. Built with clang and
// -DREACH_FUZZ=ON the targets link libFuzzer (scripts/fuzz.sh runs them); in every other build
// they link replay_main.cc instead and ctest replays their corpus (fuzz/corpus/TARGET/), so a
// fixed crash stays fixed. A target swallows the errors its code is meant to throw for bad
// input (std::runtime_error, std::invalid_argument, ...): what remains is a crash, a hang, a
// leak or a sanitizer report.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace reach::fuzz {

inline std::string_view bytesOf(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// A scratch folder of this process (loaders that read files get the input through it).
inline const std::filesystem::path& scratchDir() {
  static const std::filesystem::path dir = [] {
    const auto d =
        std::filesystem::temp_directory_path() / ("reach_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

}  // namespace reach::fuzz
