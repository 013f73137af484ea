#include "lz/core/types.hpp"

namespace lz {

const char* toString(Decision d) {
  switch (d) {
    case Decision::Land: return "LAND";
    case Decision::Abort: return "ABORT";
    case Decision::Unknown: return "UNKNOWN";
  }
  return "UNKNOWN";
}

}  // namespace lz
