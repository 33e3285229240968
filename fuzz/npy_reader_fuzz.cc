// The .npy reader (vocabularies, core/npy.h) on arbitrary bytes: an array
// or a core::InputError, nothing else.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "core/error.h"
#include "core/npy.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/gtrs_npy_fuzz_" + std::to_string(::getpid()) + ".npy";
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    gtrs::core::ReadNpy(path);
  } catch (const gtrs::core::InputError&) {
  }
  return 0;
}
