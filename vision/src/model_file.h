#pragma once
// The vision models' file format: a tagged archive (magic, version, the model's own bytes)
// followed by a 64-bit FNV-1a checksum of everything before it, written atomically. One
// format for the CNN locator and the autoencoder, so a damaged or foreign file gets the same
// clear refusal from both.
#include <cstdint>
#include <functional>
#include <string>

#include "reach/nn/binary_io.h"

namespace reach::vision {

struct ModelFormat {
  const char* kind;   // for messages: "CNN model"
  const char* magic;  // the archive's first tag
  std::uint32_t version;
};

void saveModelFile(const std::string& path, const ModelFormat& format,
                   const std::function<void(nn::BinaryWriter&)>& body);
// Reads and checks path, then hands the archive after its version to body. Every error,
// body's included, is a std::runtime_error "KIND PATH: what is wrong".
void loadModelFile(const std::string& path, const ModelFormat& format,
                   const std::function<void(nn::BinaryReader&)>& body);

}  // namespace reach::vision
