// Exit codes of a command: the CLI maps what its body throws.
#include <gtest/gtest.h>

#include <stdexcept>

#include "apps/cli.h"
#include "core/error.h"

namespace d3p::cli {
namespace {

int RunThrowing(const std::function<void()>& body) {
  Command command("test run", "a command for the test");
  char name[] = "run";
  char* argv[] = {name, nullptr};
  return command.Run(1, argv, body);
}

TEST(CommandExit, DoneBadInputAndBugAreDistinct) {
  EXPECT_EQ(RunThrowing([] {}), kExitOk);
  EXPECT_EQ(RunThrowing([] { D3P_REQUIRE(1 < 0) << "bad input"; }), kExitFailure);
  EXPECT_EQ(RunThrowing([] { throw std::runtime_error("disk full"); }), kExitFailure);
  EXPECT_EQ(RunThrowing([] { D3P_CHECK(1 < 0) << "broken invariant"; }), kExitInternalError);
}

TEST(CommandExit, UnknownOptionIsUsage) {
  Command command("test run", "a command for the test");
  char name[] = "run", option[] = "--no-such-option";
  char* argv[] = {name, option, nullptr};
  EXPECT_EQ(command.Run(2, argv, [] {}), kExitUsage);
}

}  // namespace
}  // namespace d3p::cli
