#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>

namespace otsv::testing {

// The data root as the CLI would resolve it (OTSV_DATA, else ../shared/data next to the
// repository), or nullopt when it does not exist.
std::optional<std::filesystem::path> FindDataRoot();

// A fresh, empty temporary directory for one test; removed by the fixture's owner.
std::filesystem::path MakeTempDir(const std::string& name);

}  // namespace otsv::testing

// Skips the current test with a clear message when the data root or the given folder
// below it is missing; otherwise defines `data_root` (std::filesystem::path).
#define OTSV_REQUIRE_DATA(subdir)                                                         \
  const auto otsv_maybe_root_ = ::otsv::testing::FindDataRoot();                          \
  if (!otsv_maybe_root_ || !std::filesystem::exists(*otsv_maybe_root_ / (subdir))) {      \
    GTEST_SKIP() << "data set '" << (subdir) << "' not found under the data root "        \
                 << "(set OTSV_DATA or provide ../shared/data); skipping";                \
  }                                                                                       \
  const std::filesystem::path data_root = *otsv_maybe_root_
