// libFuzzer: the graph-file loader. Any input must load or throw lz::InputError naming a key; any
// other exception, a crash or a sanitizer report is a bug.
#include <cstdint>
#include <string>

#include "lz/core/error.hpp"
#include "lz/pipeline/graph_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const lz::pipeline::GraphConfig cfg = lz::pipeline::parseGraphConfig(text, "fuzz.yaml");
    (void)cfg;
  } catch (const lz::InputError&) {
  }
  return 0;
}
