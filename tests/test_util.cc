#include "test_util.h"

#include <unistd.h>

#include "otsv/datasets/data_root.h"

namespace otsv::testing {

std::optional<std::filesystem::path> FindDataRoot() {
  const std::filesystem::path root = datasets::ResolveDataRoot("");
  if (std::filesystem::is_directory(root)) return root;
  return std::nullopt;
}

std::filesystem::path MakeTempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("otsv_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace otsv::testing
