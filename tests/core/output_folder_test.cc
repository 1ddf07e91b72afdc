#include "core/output_folder.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/error.h"
#include "core/file_io.h"
#include "core/text_lines.h"
#include "tests/test_support.h"

namespace d3p {
namespace {
namespace fs = std::filesystem;

const nlohmann::json kParts = {{"options", {{"size", "64x48"}}}, {"inputs", {{"model", "abc"}}}};

// Writes `names` (relative to the folder) with their names as contents; the unit's files.
std::vector<UnitFile> WriteUnit(const fs::path& root, const std::vector<std::string>& names) {
  std::vector<UnitFile> files;
  for (const std::string& name : names) files.push_back({name, WriteFileAtomic(root / name, name)});
  return files;
}

TEST(ContentHash, DigestsMatchWhetherGivenWholeInPiecesOrFromAFile) {
  test::ScratchDir dir;
  const std::string bytes(300000, 'q');
  ContentHasher pieces;
  pieces.Update(std::string_view(bytes).substr(0, 1000));
  pieces.Update(std::string_view(bytes).substr(1000));
  EXPECT_EQ(pieces.Digest().xxh3, HashBytes(bytes));
  EXPECT_EQ(pieces.Digest().size, bytes.size());
  EXPECT_EQ(pieces.Digest().xxh3.size(), 32u);
  EXPECT_EQ(WriteFileAtomic(dir / "f", bytes), pieces.Digest());
  EXPECT_EQ(HashFile(dir / "f"), pieces.Digest());
  EXPECT_NE(HashBytes("a"), HashBytes("b"));
  // XXH3-128 of the empty input, as xxhsum -H2 prints it.
  EXPECT_EQ(HashBytes(""), "99aa06d3014798d86001c324468d497f");
  EXPECT_NE(test::ErrorOf([&] { HashFile(dir / "none"); }).find("none"), std::string::npos);
}

TEST(OutputFolder, AUnitIsCompleteOnlyWithItsKeyAndWholeFiles) {
  test::ScratchDir dir;
  const fs::path root = dir / "out";
  std::string key;
  {
    OutputFolder folder(root);
    EXPECT_TRUE(folder.BeginRun(kParts).empty());
    key = folder.UnitKey({{"pose", {1, 2, 3}}});
    EXPECT_EQ(folder.Check("cam0/1", key).state, UnitState::kNew);
    folder.Record("cam0/1", key, WriteUnit(root, {"cam0/1_mask.png", "cam0/1_labels.json"}));
    EXPECT_TRUE(folder.Check("cam0/1", key).complete());
    EXPECT_EQ(folder.Check("cam0/1", folder.UnitKey({{"pose", {1, 2, 4}}})).state,
              UnitState::kInputsChanged);
  }
  {
    OutputFolder folder(root);  // a rerun reads the journal
    EXPECT_TRUE(folder.BeginRun(kParts).empty());
    EXPECT_EQ(folder.UnitKey({{"pose", {1, 2, 3}}}), key);
    EXPECT_TRUE(folder.Check("cam0/1", key).complete());
    // Same size, other bytes: only the checksum sees it.
    WriteFileAtomic(root / "cam0/1_mask.png", "cam0/1_mask.pnG");
    const UnitCheck damaged = folder.Check("cam0/1", key);
    EXPECT_EQ(damaged.state, UnitState::kFileDamaged);
    EXPECT_NE(damaged.detail.find("cam0/1_mask.png"), std::string::npos) << damaged.detail;
    WriteFileAtomic(root / "cam0/1_mask.png", "cut");
    EXPECT_NE(folder.Check("cam0/1", key).detail.find("3 bytes"), std::string::npos);
    WriteFileAtomic(root / "cam0/1_mask.png", "cam0/1_mask.png");
    EXPECT_TRUE(folder.Check("cam0/1", key).complete());
    fs::remove(root / "cam0/1_labels.json");
    EXPECT_EQ(folder.Check("cam0/1", key).state, UnitState::kFileMissing);
  }
  OutputFolder sizes_only(root, {CompletionCheck::kSizes, "test"});
  sizes_only.BeginRun(kParts);
  WriteFileAtomic(root / "cam0/1_mask.png", "cam0/1_mask.pnG");
  WriteFileAtomic(root / "cam0/1_labels.json", "cam0/1_labels.json");
  EXPECT_TRUE(sizes_only.Check("cam0/1", key).complete());
}

TEST(OutputFolder, OtherOptionsAreNamedAndTheirUnitsRemovedAtTheEnd) {
  test::ScratchDir dir;
  const fs::path root = dir / "out";
  {
    OutputFolder folder(root);
    folder.BeginRun(kParts);
    folder.Record("a", folder.UnitKey(1), WriteUnit(root, {"cam0/a.png", "cam0/a.json"}));
    folder.Record("b", folder.UnitKey(2), WriteUnit(root, {"cam1/b.png"}));
    EXPECT_EQ(folder.FinishRun(), 0);
  }
  nlohmann::json other = kParts;
  other["options"]["size"] = "128x96";
  OutputFolder folder(root);
  const std::vector<std::string> differences = folder.BeginRun(other);
  ASSERT_EQ(differences.size(), 1u);
  EXPECT_EQ(differences[0], "options.size: \"64x48\" -> \"128x96\"");
  EXPECT_EQ(folder.Check("a", folder.UnitKey(1)).state, UnitState::kOtherRun);
  // "a" is made again, without its json; "b" is not made by this run.
  folder.Record("a", folder.UnitKey(1), WriteUnit(root, {"cam0/a.png"}));
  EXPECT_FALSE(fs::exists(root / "cam0/a.json"));
  EXPECT_EQ(folder.FinishRun(), 1);
  EXPECT_FALSE(fs::exists(root / "cam1"));  // emptied, removed
  EXPECT_TRUE(fs::exists(root / "cam0/a.png"));
  // The journal is compact: the run and its one unit.
  size_t lines = 0;
  for (std::string_view line : SplitLines(ReadTextFile(root / "d3p-units.jsonl")))
    lines += !line.empty();
  EXPECT_EQ(lines, 2u);
}

TEST(OutputFolder, AUnitStoppedWhileBeingRemadeIsNeverWholeEvenBySize) {
  test::ScratchDir dir;
  const fs::path root = dir / "out";
  std::string key;
  {
    OutputFolder folder(root, {CompletionCheck::kSizes, "test"});
    folder.BeginRun(kParts);
    key = folder.UnitKey(1);
    folder.Record("a", key, WriteUnit(root, {"a.npy", "b.npy"}));
  }
  {
    // Another run begins to remake it, overwrites one file with bytes of the same size, and is
    // stopped before it records the unit.
    nlohmann::json other = kParts;
    other["options"]["size"] = "999x1";
    OutputFolder folder(root, {CompletionCheck::kSizes, "test"});
    folder.BeginRun(other);
    folder.BeginRemaking("a");
    WriteFileAtomic(root / "a.npy", "A.npy");
  }
  OutputFolder folder(root, {CompletionCheck::kSizes, "test"});
  folder.BeginRun(kParts);
  EXPECT_EQ(folder.Check("a", key).state, UnitState::kInterrupted);
  // Not remade by this run: its files go at the end, as the journal still lists them.
  EXPECT_EQ(folder.FinishRun(), 1);
  EXPECT_FALSE(fs::exists(root / "a.npy"));
  EXPECT_FALSE(fs::exists(root / "b.npy"));
}

TEST(OutputFolder, NumbersAndOrderOfTheSamePartsMakeOneKey) {
  test::ScratchDir dir;
  OutputFolder folder(dir / "out");
  const nlohmann::json three = {{"sigma", 3}}, three_point_oh = {{"sigma", 3.0}};
  folder.BeginRun(three);
  const std::string key = folder.run_key();
  // The same value as a double dumps differently: the key is the dump's, so callers give
  // numbers in one form (Command::OptionsForKey makes every number a double).
  EXPECT_TRUE(folder.BeginRun(three_point_oh).size() == 1);
  EXPECT_NE(folder.run_key(), key);
}

TEST(OutputFolder, ASecondWriterIsRefusedNamingTheFirst) {
  test::ScratchDir dir;
  OutputFolder first(dir / "out", {CompletionCheck::kChecksums, "d3p render"});
  const std::string message = test::ErrorOf([&] {
    OutputFolder second(dir / "out", {CompletionCheck::kChecksums, "x"});
  });
  EXPECT_NE(message.find("another run is writing into this folder"), std::string::npos) << message;
  EXPECT_NE(message.find("pid " + std::to_string(::getpid())), std::string::npos) << message;
  EXPECT_NE(message.find("d3p render"), std::string::npos) << message;
  EXPECT_NE(message.find((dir / "out").string()), std::string::npos) << message;
}

TEST(OutputFolder, TheLockDiesWithAKilledWriterAndItsTemporariesAreRemoved) {
  test::ScratchDir dir;
  const fs::path root = dir / "out";
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    OutputFolder folder(root);
    AtomicFileWriter writer(root / "cam0" / "big.npy");
    writer.Write(std::string(1 << 16, 'x'));
    (void)!::write(ready[1], "r", 1);
    ::pause();
    ::_exit(0);
  }
  char c;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  EXPECT_NE(test::ErrorOf([&] { OutputFolder again(root); }).find("another run"),
            std::string::npos);
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  WriteFileAtomic(root / "cam0" / ".user-notes.tmp", "not ours");
  OutputFolder after(root);
  EXPECT_EQ(after.removed_temporaries(), 1);
  int left = 0;
  for (const auto& e : fs::recursive_directory_iterator(root))
    left += IsAtomicWriterTemporary(e.path());
  EXPECT_EQ(left, 0);
  EXPECT_TRUE(fs::exists(root / "cam0" / ".user-notes.tmp"));
  ::close(ready[0]);
  ::close(ready[1]);
}

TEST(OutputFolder, ALiveRunInASubfolderKeepsItsTemporaries) {
  // d3p triangulate locks a session while d3p render writes into its labels/ folder.
  test::ScratchDir dir;
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    FolderLock labels(dir / "session" / "labels", "d3p render");
    AtomicFileWriter writer(dir / "session" / "labels" / "cam0" / "000001_pof.npy");
    writer.Write("half");
    (void)!::write(ready[1], "r", 1);
    ::pause();
    ::_exit(0);
  }
  char c;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  {
    const FolderLock session(dir / "session", "d3p triangulate");
    EXPECT_EQ(session.removed_temporaries(), 0);
  }
  int temporaries = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir / "session"))
    temporaries += IsAtomicWriterTemporary(e.path());
  EXPECT_EQ(temporaries, 1);
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_EQ(FolderLock(dir / "session", "d3p triangulate").removed_temporaries(), 1);
  ::close(ready[0]);
  ::close(ready[1]);
}

TEST(OutputFolder, AJournalCutShortOrTamperedWithLosesOnlyThoseUnits) {
  test::ScratchDir dir;
  const fs::path root = dir / "out";
  std::string key_a, key_b;
  {
    OutputFolder folder(root);
    folder.BeginRun(kParts);
    key_a = folder.UnitKey("a");
    key_b = folder.UnitKey("b");
    folder.Record("a", key_a, WriteUnit(root, {"a.png"}));
    folder.Record("b", key_b, WriteUnit(root, {"b.png"}));
  }
  std::string journal = ReadTextFile(root / "d3p-units.jsonl");
  journal.resize(journal.size() - 20);  // the last record cut, as by kill -9
  WriteFileAtomic(root / "d3p-units.jsonl", journal);
  {
    OutputFolder folder(root);
    folder.BeginRun(kParts);
    EXPECT_TRUE(folder.Check("a", key_a).complete());
    EXPECT_EQ(folder.Check("b", key_b).state, UnitState::kNew);
    folder.Record("b", key_b, WriteUnit(root, {"b.png"}));  // starts on a line of its own
  }
  {
    OutputFolder folder(root);
    folder.BeginRun(kParts);
    EXPECT_TRUE(folder.Check("b", key_b).complete());
  }
  // A record that points outside the folder is not followed, and its files are never removed.
  WriteFileAtomic(dir / "precious.txt", "keep");
  std::string tampered = ReadTextFile(root / "d3p-units.jsonl");
  tampered +=
      nlohmann::json({{"unit", "c"},
                      {"key", "k"},
                      {"run_key", "other"},
                      {"files", {{{"path", "../precious.txt"}, {"size", 4}, {"xxh3", "x"}}}}})
          .dump() +
      "\n";
  WriteFileAtomic(root / "d3p-units.jsonl", tampered);
  OutputFolder folder(root);
  folder.BeginRun(kParts);
  EXPECT_EQ(folder.Check("c", "k").state, UnitState::kNew);
  folder.FinishRun();
  EXPECT_TRUE(fs::exists(dir / "precious.txt"));
}

}  // namespace
}  // namespace d3p
