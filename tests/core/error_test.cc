#include "core/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace d3p {
namespace {

int Require(int value) {
  D3P_REQUIRE(value > 0) << "frame rate " << value;
  return value;
}

int Invariant(int value) {
  D3P_CHECK(value > 0) << "count " << value;
  return value;
}

TEST(Error, RequireThrowsAnInputErrorWithTheValue) {
  EXPECT_EQ(Require(3), 3);
  try {
    Require(-2);
    FAIL() << "no throw";
  } catch (const InternalError&) {
    FAIL() << "bad input reported as a bug";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame rate -2"), std::string::npos) << e.what();
  }
}

TEST(Error, CheckThrowsAnInternalErrorWithFileAndLine) {
  EXPECT_EQ(Invariant(3), 3);
  try {
    Invariant(0);
    FAIL() << "no throw";
  } catch (const Error&) {
    FAIL() << "a failed invariant reported as bad input";
  } catch (const InternalError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("internal error: ", 0), 0u) << what;
    EXPECT_NE(what.find("count 0"), std::string::npos) << what;
    EXPECT_NE(what.find("value > 0"), std::string::npos) << what;
    EXPECT_NE(what.find("error_test.cc:"), std::string::npos) << what;
  }
}

TEST(Error, ChecksEvaluateTheirMessageOnlyOnFailure) {
  int evaluated = 0;
  auto count = [&] { return ++evaluated; };
  D3P_CHECK(true) << count();
  D3P_REQUIRE(true) << count();
  EXPECT_EQ(evaluated, 0);
  EXPECT_THROW(D3P_REQUIRE(false) << count(), Error);
  EXPECT_EQ(evaluated, 1);
}

TEST(Error, InputErrorNamesSourceFieldAndValue) {
  EXPECT_EQ(FormatInputError("cams.json", "fx", "must be positive", "-1"),
            "cams.json: fx: must be positive (got -1)");
  EXPECT_EQ(FormatInputError("", "", "empty"), "empty");
  EXPECT_THROW(ThrowInputError("a", "b", "c"), Error);
}

TEST(Error, DoublesReadBackExactly) {
  EXPECT_EQ(FormatDouble(0.1), "0.1");
  EXPECT_EQ(FormatDouble(1.0 / 3), "0.3333333333333333");
  EXPECT_EQ(FormatDouble(std::nan("")), "nan");
  EXPECT_EQ(FormatDouble(-std::numeric_limits<double>::infinity()), "-inf");
}

}  // namespace
}  // namespace d3p
