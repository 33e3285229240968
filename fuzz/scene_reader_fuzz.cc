// The scene reader (epdms-scene/1, core/scene_io.h) on arbitrary bytes: a
// scene or a core::InputError naming the problem, nothing else.

#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "core/scene_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const gtrs::core::Scene scene = gtrs::core::ParseScene(
        std::string(reinterpret_cast<const char*>(data), size), "fuzz.json", "/nonexistent");
    // What was read writes back and reads again.
    gtrs::core::ParseScene(gtrs::core::SceneToJson(scene), "again.json", "/nonexistent");
  } catch (const gtrs::core::InputError&) {
  }
  return 0;
}
