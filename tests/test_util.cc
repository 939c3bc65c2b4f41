#include "test_util.h"

#include <unistd.h>

#include <fstream>
#include <sstream>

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

std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

void TempDirTest::SetUp() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  dir_ = MakeTempDir(std::string(info->test_suite_name()) + "_" + info->name());
}

void TempDirTest::TearDown() { std::filesystem::remove_all(dir_); }

std::filesystem::path TempDirTest::Write(const std::filesystem::path& relative,
                                         const std::string& text) {
  const std::filesystem::path path = dir_ / relative;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

}  // namespace otsv::testing
