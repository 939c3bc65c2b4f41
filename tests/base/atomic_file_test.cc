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

}  // namespace
}  // namespace otsv
