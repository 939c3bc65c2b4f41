// The inputs under tests/fuzz_regressions/<target>/ each once made a parser crash, hang,
// report undefined behaviour or throw something other than otsv::InputError under
// scripts/fuzz. Each is fed to the same target as the fuzzer (fuzz/targets.h), which
// accepts a clean parse or an InputError only: any other exception fails the test here,
// and a memory error shows under the sanitizer builds. The hand seeds of fuzz/seeds/ go
// through the same check.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "targets.h"
#include "test_util.h"

namespace otsv::fuzz {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> FilesIn(const fs::path& dir) {
  std::vector<fs::path> files;
  if (!fs::is_directory(dir)) return files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file()) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Feeds every file of <root>/<target>/ to the target; returns how many.
std::size_t FeedAll(const fs::path& root, const Target& target) {
  std::size_t n = 0;
  for (const fs::path& file : FilesIn(root / std::string(target.name))) {
    SCOPED_TRACE(file.string());
    const std::string bytes = otsv::testing::ReadAll(file);
    try {
      target.run(bytes);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "threw something other than otsv::InputError: " << e.what();
    } catch (...) {
      ADD_FAILURE() << "threw a non-std exception";
    }
    ++n;
  }
  return n;
}

TEST(FuzzRegressions, EveryFolderIsATarget) {
  for (const char* root : {OTSV_FUZZ_REGRESSIONS_DIR, OTSV_FUZZ_SEEDS_DIR}) {
    if (!fs::is_directory(root)) continue;
    for (const auto& entry : fs::directory_iterator(root)) {
      if (!entry.is_directory()) continue;
      EXPECT_NE(FindTarget(entry.path().filename().string()), nullptr)
          << entry.path() << " names no target of fuzz/targets.h";
    }
  }
}

TEST(FuzzRegressions, EveryInputParsesOrThrowsInputError) {
  std::size_t regressions = 0;
  std::size_t seeds = 0;
  for (const Target& target : Targets()) {
    SCOPED_TRACE(std::string(target.name));
    regressions += FeedAll(OTSV_FUZZ_REGRESSIONS_DIR, target);
    seeds += FeedAll(OTSV_FUZZ_SEEDS_DIR, target);
  }
  EXPECT_GT(regressions + seeds, 0u) << "no input found under " << OTSV_FUZZ_REGRESSIONS_DIR
                                     << " or " << OTSV_FUZZ_SEEDS_DIR;
  std::printf("%zu regression inputs, %zu seeds\n", regressions, seeds);
}

}  // namespace
}  // namespace otsv::fuzz
