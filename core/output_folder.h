#pragma once

// An output folder that one run at a time writes into, made of units (a label
// set, a stage, a shard) that a rerun reuses only when what made them is
// unchanged and their files are whole (docs/resume.md):
//
//   <root>/.d3p-lock        held while a run writes (core/folder_lock.h)
//   <root>/d3p-units.jsonl  the journal: a line per run begun and per unit made
//
// A unit's key is a digest of the run's parts (version, options that change
// bytes, digests of the inputs every unit reads) and of the unit's own inputs
// (its camera, its pose). A unit is complete when the journal records it with
// the key asked for and every file it lists has the recorded size and digest.
//
//   OutputFolder folder(out, {.writer = "d3p render"});
//   folder.BeginRun(parts);
//   for each unit: key = folder.UnitKey(own_parts);
//                  if (!folder.Check(name, key).complete()) { write; folder.Record(name, key,
//                  files); }
//   folder.FinishRun();

#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/content_hash.h"
#include "core/enum_names.h"
#include "core/folder_lock.h"

namespace d3p {

inline constexpr const char* kJournalFileName = "d3p-units.jsonl";

// What makes a unit count as whole.
enum class CompletionCheck {
  kChecksums,  // every file's size and digest (reads every file once)
  kSizes,      // every file's size only
};
inline constexpr EnumNames<CompletionCheck, 2> kCompletionCheckNames{
    {{{CompletionCheck::kChecksums, "checksums"}, {CompletionCheck::kSizes, "sizes"}}}};

// A file of a unit: its path relative to the folder ('/'-separated) and what was written.
struct UnitFile {
  std::string path;
  FileDigest digest;
};

// Why a unit is (not) reusable.
enum class UnitState {
  kComplete,       // recorded with this key, files whole
  kNew,            // not recorded
  kOtherRun,       // recorded by a run with other options or inputs
  kInputsChanged,  // same run parts, but the unit's own inputs differ
  kFileMissing,    // a recorded file is gone
  kFileDamaged,    // a recorded file has another size or digest
  kInterrupted,    // a run began to remake it and did not finish
};
inline constexpr EnumNames<UnitState, 7> kUnitStateNames{
    {{{UnitState::kComplete, "complete"},
      {UnitState::kNew, "new"},
      {UnitState::kOtherRun, "made with other options or inputs"},
      {UnitState::kInputsChanged, "its own inputs changed"},
      {UnitState::kFileMissing, "a file is missing"},
      {UnitState::kFileDamaged, "a file is damaged"},
      {UnitState::kInterrupted, "a run was stopped while remaking it"}}}};

struct UnitCheck {
  UnitState state = UnitState::kNew;
  std::string detail;  // the file and what is wrong with it, where one is
  bool complete() const { return state == UnitState::kComplete; }
};

struct OutputFolderOptions {
  CompletionCheck check = CompletionCheck::kChecksums;
  std::string writer = "d3p";  // shown to a second run that finds the folder locked

  bool Check(std::string* why) const;
};

class OutputFolder {
 public:
  // Creates `root`, takes its lock (FolderLock: a killed run's temporaries
  // are removed), reads the journal. Throws d3p::Error naming the folder (and
  // the other writer's pid and command) when it cannot.
  OutputFolder(std::filesystem::path root, OutputFolderOptions options = {});
  ~OutputFolder();  // releases the lock
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::filesystem::path& root() const { return root_; }
  int removed_temporaries() const { return lock_.removed_temporaries(); }

  // Declares what every unit of this run depends on. Returns, for a folder
  // whose last run had other parts, the leaves that differ
  // ("options.size: \"64x48\" -> \"128x96\""); empty otherwise.
  std::vector<std::string> BeginRun(const nlohmann::json& parts);
  const std::string& run_key() const { return run_key_; }

  // The key of a unit of this run with its own inputs `unit_parts`.
  std::string UnitKey(const nlohmann::json& unit_parts) const;
  UnitCheck Check(const std::string& unit, const std::string& key) const;

  // Before a recorded unit's files are overwritten: marks it in the journal
  // (flushed) as being remade, so that a run stopped half-way never leaves it
  // counted whole, even where only sizes are checked. Safe from several threads.
  void BeginRemaking(const std::string& unit);

  // Records `unit`, whose files are written (committed): removes the files
  // its previous record listed that it no longer has, then appends to the
  // journal and flushes it. Safe to call from several threads.
  void Record(const std::string& unit, const std::string& key, const std::vector<UnitFile>& files);

  // Ends a run that made every unit it wanted: removes the units that runs
  // with other parts made (their files and empty folders), rewrites the
  // journal compactly. Returns how many units were removed.
  int FinishRun();

 private:
  struct Unit {
    std::string key, run_key;  // empty while being remade
    std::vector<UnitFile> files;
  };
  void ReadJournal();
  void AppendToJournal(const nlohmann::json& line);
  void RemoveUnitFile(const std::string& path);

  OutputFolderOptions options_;
  FolderLock lock_;
  std::filesystem::path root_;
  int journal_fd_ = -1;
  std::string run_key_;
  nlohmann::json last_run_parts_;  // of the journal's last run line
  mutable std::mutex mutex_;
  std::map<std::string, Unit> units_;
};

}  // namespace d3p
