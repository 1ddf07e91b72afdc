#include "core/file_io.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/error.h"
#include "tests/test_support.h"

namespace d3p {
namespace {
namespace fs = std::filesystem;

TEST(FileIo, AtomicWriteReplacesWholeAndCreatesFolders) {
  test::ScratchDir dir;
  const fs::path path = dir / "a" / "b" / "out.txt";
  WriteFileAtomic(path, "first");
  EXPECT_EQ(ReadTextFile(path), "first");
  WriteFileAtomic(path, std::string(1 << 20, 'x'));
  EXPECT_EQ(ReadTextFile(path).size(), 1u << 20);
  size_t entries = 0;
  for (const auto& e : fs::directory_iterator(path.parent_path())) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1u);  // no temporary left behind
}

TEST(FileIo, AKilledWriterLeavesTheOldFile) {
  // A child process dies in the middle of writing: the target keeps its old contents.
  test::ScratchDir dir;
  const fs::path path = dir / "result.json";
  WriteFileAtomic(path, "old");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Writes 64 MiB; killed long before it finishes.
    WriteFileAtomic(path, std::string(size_t{64} << 20, 'n'));
    ::_exit(0);
  }
  ::usleep(2000);
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  const std::string contents = ReadTextFile(path);
  EXPECT_TRUE(contents == "old" || contents.size() == (size_t{64} << 20)) << contents.size();
}

TEST(FileIo, ErrorsNameTheFile) {
  try {
    ReadTextFile("/no/such/file.txt");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/file.txt"), std::string::npos);
  }
  test::ScratchDir dir;
  EXPECT_THROW(ReadTextFile(dir.path()), Error);
}

TEST(FileIo, DescribesPositions) {
  EXPECT_EQ(DescribeTextPosition("ab\ncd", 4), "line 2, column 2");
  EXPECT_EQ(DescribeTextPosition("", 10), "line 1, column 1");
}

}  // namespace
}  // namespace d3p
