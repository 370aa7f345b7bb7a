#include "tryon/core/errors.h"

namespace tryon {

bool is_bad_input(const std::exception& e) {
  return dynamic_cast<const InvalidInput*>(&e) != nullptr ||
         dynamic_cast<const IoError*>(&e) != nullptr ||
         dynamic_cast<const TopologyError*>(&e) != nullptr;
}

namespace internal {
void throw_internal(const char* file, int line, const std::string& what) {
  throw std::logic_error(std::string("internal error at ") + file + ":" + std::to_string(line) +
                         ": " + what);
}
}  // namespace internal

}  // namespace tryon
