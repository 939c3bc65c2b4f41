// otsv/base/number.h: the one grammar of every reader's numbers.

#include "otsv/base/number.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

namespace otsv {
namespace {

TEST(NumberTest, ReadsDecimalAndScientific) {
  EXPECT_EQ(ParseFiniteNumber("12"), 12.0);
  EXPECT_EQ(ParseFiniteNumber("-0.5"), -0.5);
  EXPECT_EQ(ParseFiniteNumber("3e-2"), 3e-2);
  EXPECT_EQ(ParseFiniteNumber(".25"), 0.25);
  EXPECT_EQ(ParseFiniteNumber("1E3"), 1000.0);
}

TEST(NumberTest, OneLeadingPlusOnly) {
  EXPECT_EQ(ParseFiniteNumber("+4"), 4.0);
  EXPECT_EQ(ParseInteger<int>("+4"), 4);
  for (const char* bad : {"+", "++4", "+-4", "-+4", "+ 4"}) {
    EXPECT_FALSE(ParseFiniteNumber(bad)) << bad;
    EXPECT_FALSE(ParseInteger<int>(bad)) << bad;
  }
}

TEST(NumberTest, TheWholeFieldOrNothing) {
  for (const char* bad : {"", " 1", "1 ", "1.5x", "1,5", "0x10", "0x1p3", "1_000", "one"}) {
    EXPECT_FALSE(ParseNumber(bad)) << "'" << bad << "'";
    EXPECT_FALSE(ParseInteger<long long>(bad)) << "'" << bad << "'";
  }
}

TEST(NumberTest, NonFiniteIsANumberButNotAFiniteOne) {
  for (const char* text : {"inf", "-inf", "nan"}) {
    ASSERT_TRUE(ParseNumber(text)) << text;
    EXPECT_FALSE(std::isfinite(*ParseNumber(text))) << text;
    EXPECT_FALSE(ParseFiniteNumber(text)) << text;
  }
}

TEST(NumberTest, OutOfRangeIsRefusedNotRoundedOrWrapped) {
  EXPECT_FALSE(ParseNumber("1e999"));
  EXPECT_FALSE(ParseNumber("-1e999"));
  EXPECT_FALSE(ParseInteger<std::int64_t>("9223372036854775808"));
  EXPECT_EQ(ParseInteger<std::int64_t>("9223372036854775807"), std::numeric_limits<std::int64_t>::max());
  EXPECT_FALSE(ParseInteger<int>("4294967312"));  // 2^32 + 16 must not become 16
  EXPECT_FALSE(ParseInteger<std::uint64_t>("-1"));
}

TEST(NumberTest, IntegersRefuseFractionsAndExponents) {
  EXPECT_EQ(ParseInteger<int>("-7"), -7);
  for (const char* bad : {"1.0", "1e3", "1."}) EXPECT_FALSE(ParseInteger<int>(bad)) << bad;
}

}  // namespace
}  // namespace otsv
