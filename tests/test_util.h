#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "otsv/base/error.h"

namespace otsv::testing {

// The data root as the CLI would resolve it (OTSV_DATA, else ../shared/data next to the
// repository), or nullopt when it does not exist.
std::optional<std::filesystem::path> FindDataRoot();

// A fresh, empty temporary directory for one test; removed by the fixture's owner.
std::filesystem::path MakeTempDir(const std::string& name);

// The whole content of a file (empty when it cannot be read).
std::string ReadAll(const std::filesystem::path& path);

// Writes `text` to `path` as is.
void WriteText(const std::filesystem::path& path, const std::string& text);

// The message of the otsv::InputError that `f` throws; fails the test when it throws none.
template <typename F>
std::string InputErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an otsv::InputError";
  return "";
}

// What RunLimited's child did.
struct LimitedRun {
  enum class Outcome { kReturned, kInputError, kOtherException, kCrashed, kSkipped };
  Outcome outcome = Outcome::kCrashed;
  // kReturned: what f returned; kInputError / kOtherException: what(); kCrashed: how;
  // kSkipped: why the limit could not be set up.
  std::string message;
};

// How the disk of RunLimited's child is limited.
struct ChildLimits {
  // > 0: its files may grow to at most this many bytes (setrlimit RLIMIT_FSIZE, SIGXFSZ
  // ignored: a write past the limit fails with EFBIG, as a write to a full disk fails with
  // ENOSPC). Works unprivileged.
  std::size_t max_file_bytes = 0;
  // Non-empty: a tmpfs of small_disk_bytes is mounted on this (existing) folder in the
  // child's own mount namespace (gone with the child; the parent never sees it). Needs
  // root (CAP_SYS_ADMIN); where the mount is refused the outcome is kSkipped.
  std::filesystem::path small_disk;
  std::size_t small_disk_bytes = 0;
};

// Runs `f` in a forked child process under `limits` and reports how it ended. The parent's
// gtest state is not touched by the child.
LimitedRun RunLimited(const ChildLimits& limits, const std::function<std::string()>& f);
inline LimitedRun RunWithFileSizeLimit(std::size_t max_file_bytes, const std::function<std::string()>& f) {
  ChildLimits limits;
  limits.max_file_bytes = max_file_bytes;
  return RunLimited(limits, f);
}

// A fixture with its own empty temporary folder dir_, removed after the test.
class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;
  // Writes `text` to dir_/relative (creating folders) and returns the path.
  std::filesystem::path Write(const std::filesystem::path& relative, const std::string& text);

  std::filesystem::path dir_;
};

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
