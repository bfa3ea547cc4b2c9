// tests/util/parse_test.cpp — the one number parser (util/parse.h) every
// reader and option uses.
#include "util/parse.h"

#include <gtest/gtest.h>

#include <string>

namespace beamrad {
namespace {

TEST(ParseDecimal, AcceptsWholeDecimalNumbers) {
  const std::pair<const char*, double> good[] = {{"0", 0},       {"1", 1},    {"-2.5", -2.5},
                                                 {"+3e2", 300},  {".5", 0.5}, {"5.", 5},
                                                 {"1E-3", 1e-3}, {" 7\t", 7}, {"\r8", 8}};
  for (const auto& [text, value] : good) {
    double v = -1;
    EXPECT_TRUE(ParseDecimal(text, &v)) << text;
    EXPECT_EQ(v, value) << text;
  }
  double tiny = -1;
  EXPECT_TRUE(ParseDecimal("1e-400", &tiny));  // underflow: 0, not an error
  EXPECT_EQ(tiny, 0);
}

TEST(ParseDecimal, RejectsWhatIsNotADecimalNumber) {
  for (const char* text : {"", " ", "inf", "-inf", "nan", "NaN", "0x10", "1e", "e5", "1.2.3", "--1",
                           "1,5", "1 2", "1e400", "-1e400", "12abc", "½"}) {
    double v = 42;
    EXPECT_FALSE(ParseDecimal(text, &v)) << "'" << text << "'";
    EXPECT_EQ(v, 42) << "output touched for '" << text << "'";
  }
}

TEST(ParseInteger, AcceptsAndRejects) {
  long long v = 0;
  EXPECT_TRUE(ParseInteger("-12", &v));
  EXPECT_EQ(v, -12);
  EXPECT_TRUE(ParseInteger(" 9223372036854775807 ", &v));
  EXPECT_EQ(v, 9223372036854775807LL);
  for (const char* text : {"", "1.0", "1e3", "9223372036854775808", "0x1", "+-1", "3 4"})
    EXPECT_FALSE(ParseInteger(text, &v)) << "'" << text << "'";
}

TEST(SplitCommas, KeepsEmptyFields) {
  EXPECT_EQ(SplitCommas("a,b,,c"), (std::vector<std::string>{"a", "b", "", "c"}));
  EXPECT_EQ(SplitCommas(""), (std::vector<std::string>{""}));
  EXPECT_EQ(SplitCommas("x,"), (std::vector<std::string>{"x", ""}));
}

}  // namespace
}  // namespace beamrad
