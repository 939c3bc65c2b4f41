#include "otsv/base/progress.h"

#include <gtest/gtest.h>

#include <chrono>
#include <sstream>
#include <string>
#include <thread>

namespace otsv {
namespace {

int CountLines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

// Progress prints at most every 0.5 s, so the test waits past that once.
TEST(ProgressTest, PrintsCountsAndTheFinalLine) {
  std::ostringstream out;
  Progress progress("frames", 4, &out);
  progress.Tick();
  EXPECT_EQ(out.str(), "");  // too soon after the start
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  progress.Tick();
  EXPECT_NE(out.str().find("[2/4] frames"), std::string::npos) << out.str();
  EXPECT_EQ(CountLines(out.str()), 1);
  progress.Tick(2);  // finished: printed however soon it comes
  EXPECT_NE(out.str().find("[4/4] frames"), std::string::npos) << out.str();
  EXPECT_EQ(CountLines(out.str()), 2);
  EXPECT_EQ(progress.done(), 4u);
}

TEST(ProgressTest, RapidTicksAreThrottled) {
  std::ostringstream out;
  Progress progress("items", 1000, &out);
  for (int i = 0; i < 999; ++i) progress.Tick();
  EXPECT_EQ(out.str(), "");
  progress.Tick();
  EXPECT_EQ(out.str().rfind("[1000/1000] items", 0), 0u) << out.str();
  EXPECT_EQ(CountLines(out.str()), 1);
}

TEST(ProgressTest, NullStreamCountsSilently) {
  Progress progress("quiet", 2, nullptr);
  progress.Tick(2);
  EXPECT_EQ(progress.done(), 2u);
}

}  // namespace
}  // namespace otsv
