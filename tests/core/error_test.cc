#include "core/error.h"

#include <gtest/gtest.h>

#include <cerrno>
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

namespace d3p {
namespace {

TEST(Error, VisibleTextShowsWhatATerminalHides) {
  EXPECT_EQ(VisibleText("stature"), "stature");
  EXPECT_EQ(VisibleText("Gr\xC3\xB6\xC3\x9F"
                        "e"),
            "Gr\xC3\xB6\xC3\x9F"
            "e");  // UTF-8 letters stay
  EXPECT_EQ(VisibleText("\xEF\xBB\xBFmeasurement"), "\\u{FEFF}measurement");
  EXPECT_EQ(VisibleText("a\tb\r"), "a\\u{0009}b\\u{000D}");
  EXPECT_EQ(VisibleText("x\xE2\x80\x8B"), "x\\u{200B}");
  EXPECT_EQ(VisibleText("\xC2\xA0"), "\\u{00A0}");
  EXPECT_EQ(VisibleText("bad\xFF"), "bad\\xFF");
  EXPECT_EQ(VisibleText("cut\xE2\x80"), "cut\\xE2\\x80");
  EXPECT_EQ(VisibleText("\xC0\xAF"), "\\xC0\\xAF");           // an overlong '/'
  EXPECT_EQ(VisibleText("\xED\xA0\x80"), "\\xED\\xA0\\x80");  // a surrogate
  EXPECT_EQ(VisibleText("a\xE2\x80\xAE"
                        "b"),
            "a\\u{202E}b");  // right-to-left override
  EXPECT_EQ(FormatInputError("f.csv", "\xEF\xBB\xBFheader", "wrong", "\xEF\xBB\xBFm"),
            "f.csv: \\u{FEFF}header: wrong (got \\u{FEFF}m)");
}

TEST(Error, SystemErrorTextIsTheSystemsReason) {
  EXPECT_EQ(SystemErrorText(ENOSPC), "No space left on device");
  EXPECT_EQ(SystemErrorText(EISDIR), "Is a directory");
}

}  // namespace
}  // namespace d3p
