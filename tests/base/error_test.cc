#include "otsv/base/error.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace otsv {
namespace {

TEST(InputErrorTest, FileAndLine) {
  const InputError e("f.txt", 3, "bad");
  EXPECT_STREQ(e.what(), "f.txt:3: bad");
  EXPECT_EQ(e.file(), "f.txt");
  EXPECT_EQ(e.line(), 3u);
}

TEST(InputErrorTest, FileWithoutLine) {
  EXPECT_STREQ(InputError("f.txt", "bad").what(), "f.txt: bad");
  EXPECT_STREQ(InputError("f.txt", 0, "bad").what(), "f.txt: bad");
  EXPECT_EQ(InputError("f.txt", "bad").line(), 0u);
}

TEST(InputErrorTest, MessageOnly) {
  const InputError e(std::string("bad"));
  EXPECT_STREQ(e.what(), "bad");
  EXPECT_TRUE(e.file().empty());
  EXPECT_STREQ(InputError(std::filesystem::path(), 7, "bad").what(), "bad");
}

TEST(InputErrorTest, IsARuntimeError) {
  try {
    throw InputError("dir/f.csv", 12, "expected 3 cells");
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "dir/f.csv:12: expected 3 cells");
  }
}

}  // namespace
}  // namespace otsv
