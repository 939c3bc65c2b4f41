#include "otsv/base/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "otsv/base/error.h"
#include "test_util.h"

namespace otsv {
namespace {

namespace fs = std::filesystem;
using testing::ReadAll;

std::vector<std::string> FileNames(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    names.push_back(entry.path().filename().string());
  }
  return names;
}

class AtomicFileTest : public testing::TempDirTest {
 protected:
};

TEST_F(AtomicFileTest, WritesNewFileWithContent) {
  const fs::path path = dir_ / "out.txt";
  WriteFileAtomic(path, std::string("hello\nworld\0!", 13));
  EXPECT_EQ(ReadAll(path), std::string("hello\nworld\0!", 13));
  EXPECT_EQ(FileNames(dir_), std::vector<std::string>{"out.txt"});  // no temporary left
}

TEST_F(AtomicFileTest, ReplacesExistingFile) {
  const fs::path path = dir_ / "out.txt";
  WriteFileAtomic(path, "old");
  WriteFileAtomic(path, "new");
  EXPECT_EQ(ReadAll(path), "new");
  EXPECT_EQ(FileNames(dir_), std::vector<std::string>{"out.txt"});
}

TEST_F(AtomicFileTest, MissingDirectoryThrowsInputErrorNamingPath) {
  const fs::path path = dir_ / "no_such_dir" / "out.txt";
  try {
    WriteFileAtomic(path, "x");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_EQ(e.file(), path);
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(FileNames(dir_), std::vector<std::string>{});
}

// A stream error (what a full disk gives) must leave the old file as it was.
TEST_F(AtomicFileTest, FailedWriteLeavesExistingFileIntact) {
  const fs::path path = dir_ / "out.txt";
  WriteFileAtomic(path, "old content");
  {
    AtomicFileWriter writer(path);
    writer.stream() << "partial new content";
    writer.stream().setstate(std::ios::badbit);
    EXPECT_THROW(writer.Commit(), InputError);
  }
  EXPECT_EQ(ReadAll(path), "old content");
  EXPECT_EQ(FileNames(dir_), std::vector<std::string>{"out.txt"});
}

// Renaming onto a folder fails after the temporary is written: the folder stays, the
// temporary goes.
TEST_F(AtomicFileTest, FailedRenameRemovesTemporary) {
  const fs::path path = dir_ / "taken";
  fs::create_directories(path / "child");
  try {
    WriteFileAtomic(path, "x");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rename"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_directory(path / "child"));
  EXPECT_EQ(FileNames(dir_), std::vector<std::string>{"taken"});
}

TEST_F(AtomicFileTest, WriterWithoutCommitLeavesNoTemporaryAndOldFileUnchanged) {
  const fs::path path = dir_ / "out.txt";
  WriteFileAtomic(path, "old");
  {
    AtomicFileWriter writer(path);
    writer.stream() << "never committed";
    EXPECT_EQ(FileNames(dir_).size(), 2u);  // the temporary exists while writing
  }
  EXPECT_EQ(ReadAll(path), "old");
  EXPECT_EQ(FileNames(dir_), std::vector<std::string>{"out.txt"});
}

TEST_F(AtomicFileTest, WriterWithoutCommitCreatesNothing) {
  const fs::path path = dir_ / "new.txt";
  { AtomicFileWriter writer(path); }
  EXPECT_EQ(FileNames(dir_), std::vector<std::string>{});
}

TEST_F(AtomicFileTest, TwoWritersOfOnePathDoNotShareATemporary) {
  const fs::path path = dir_ / "out.txt";
  AtomicFileWriter first(path);
  AtomicFileWriter second(path);
  first.stream() << "first";
  second.stream() << "second";
  second.Commit();
  first.Commit();
  EXPECT_EQ(ReadAll(path), "first");
  EXPECT_EQ(FileNames(dir_), std::vector<std::string>{"out.txt"});
}

// A file written while the disk fills (here: the file-size limit of a child process, so a
// write fails with EFBIG as a full disk's fails with ENOSPC) fails with one error naming the
// file and why, and leaves the previous file as it was and no temporary behind.
TEST_F(AtomicFileTest, WriteFailingOnAFullDiskLeavesThePreviousFileIntact) {
  const fs::path path = dir_ / "summary.json";
  const std::string old_text = "{\"metrics\": {\"old\": 1}}\n";
  WriteFileAtomic(path, old_text);
  const std::string big(1 << 20, 'x');  // 1 MiB, over the 64 KiB limit
  const testing::LimitedRun r = testing::RunWithFileSizeLimit(64 * 1024, [&] {
    WriteFileAtomic(path, big);
    return std::string("wrote it");
  });
  ASSERT_EQ(r.outcome, testing::LimitedRun::Outcome::kInputError) << r.message;
  EXPECT_EQ(r.message, path.string() + ": write failed: File too large; previous file left unchanged");
  EXPECT_EQ(ReadAll(path), old_text);
  EXPECT_EQ(FileNames(dir_), std::vector<std::string>{"summary.json"});

  // The streaming writer: the same, whether the limit is met while writing or on Commit.
  const testing::LimitedRun s = testing::RunWithFileSizeLimit(64 * 1024, [&] {
    AtomicFileWriter writer(path);
    for (int i = 0; i < 100000; ++i) writer.stream() << "line " << i << "\n";
    writer.Commit();
    return std::string("committed");
  });
  ASSERT_EQ(s.outcome, testing::LimitedRun::Outcome::kInputError) << s.message;
  EXPECT_EQ(s.message, path.string() + ": write failed: File too large; previous file left unchanged");
  EXPECT_EQ(ReadAll(path), old_text);
  EXPECT_EQ(FileNames(dir_), std::vector<std::string>{"summary.json"});

  // Under the limit the same child writes it.
  const testing::LimitedRun ok = testing::RunWithFileSizeLimit(2 << 20, [&] {
    WriteFileAtomic(path, big);
    return std::string("wrote it");
  });
  EXPECT_EQ(ok.outcome, testing::LimitedRun::Outcome::kReturned) << ok.message;
  EXPECT_EQ(ReadAll(path), big);
}

// The same on a real full disk: a 64 KiB tmpfs (mounted in a child's own mount namespace;
// skipped where mounting is not allowed, as in an unprivileged CI container). The child
// fills the disk with a file of its own, then writes over the previous file.
TEST_F(AtomicFileTest, WriteFailingOnASmallTmpfsLeavesThePreviousFileIntact) {
  testing::ChildLimits limits;
  limits.small_disk = dir_;
  limits.small_disk_bytes = 64 * 1024;
  const fs::path path = dir_ / "teach.db";
  const testing::LimitedRun r = testing::RunLimited(limits, [&] {
    const std::string old_text(4096, 'o');
    WriteFileAtomic(path, old_text);
    std::string error;
    try {
      WriteFileAtomic(path, std::string(256 * 1024, 'n'));
    } catch (const InputError& e) {
      error = e.what();
    }
    const bool intact = ReadAll(path) == old_text;
    return error + "|" + (intact ? "intact" : "changed") + "|" + std::to_string(FileNames(dir_).size());
  });
  if (r.outcome == testing::LimitedRun::Outcome::kSkipped) GTEST_SKIP() << r.message;
  ASSERT_EQ(r.outcome, testing::LimitedRun::Outcome::kReturned) << r.message;
  EXPECT_EQ(r.message, path.string() + ": write failed: No space left on device; previous file left unchanged|intact|1");
}

// A WriteError is an InputError (the CLI reports it as one) of its own type.
TEST_F(AtomicFileTest, FailuresAreWriteErrors) {
  EXPECT_THROW(WriteFileAtomic(dir_ / "no_such_dir" / "x", "x"), WriteError);
}

}  // namespace
}  // namespace otsv
