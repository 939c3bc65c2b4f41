#include "otsv/datasets/data_root.h"

#include <cstdlib>

namespace otsv::datasets {

std::filesystem::path ResolveDataRoot(const std::string& flag_value) {
  if (!flag_value.empty()) return flag_value;
  if (const char* env = std::getenv("OTSV_DATA"); env != nullptr && *env != '\0') return env;
  return std::filesystem::path(OTSV_DEFAULT_DATA_ROOT).lexically_normal();
}

}  // namespace otsv::datasets
