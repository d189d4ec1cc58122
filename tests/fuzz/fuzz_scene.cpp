// libFuzzer target: the scene parser. Any input either parses or throws SceneError
// (file:line: key: why); anything else (another exception, a crash, a sanitizer
// report) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    app::parse_scene(std::string(reinterpret_cast<const char*>(data), size), "fuzz.toml");
  } catch (const app::SceneError&) {
  }
  return 0;
}
