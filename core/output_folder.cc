#include "core/output_folder.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

#include "core/error.h"
#include "core/file_io.h"
#include "core/logging.h"
#include "core/text_lines.h"

namespace d3p {
namespace fs = std::filesystem;
namespace {

constexpr size_t kMaxDifferencesShown = 8;

// A journal path must stay inside the folder: relative, no "..".
bool IsSafeRelativePath(const std::string& path) {
  if (path.empty() || path[0] == '/') return false;
  for (const auto& part : fs::path(path)) {
    if (part == "..") return false;
  }
  return true;
}

void CollectDifferences(const nlohmann::json& before, const nlohmann::json& after,
                        const std::string& prefix, std::vector<std::string>* out) {
  if (before.is_object() && after.is_object()) {
    for (const auto& [key, value] : after.items()) {
      const std::string name = prefix.empty() ? key : prefix + "." + key;
      if (before.contains(key)) {
        CollectDifferences(before[key], value, name, out);
      } else {
        out->push_back(name + ": (none) -> " + value.dump());
      }
    }
    for (const auto& [key, value] : before.items()) {
      if (!after.contains(key))
        out->push_back((prefix.empty() ? key : prefix + "." + key) + ": " + value.dump() +
                       " -> (none)");
    }
    return;
  }
  if (before.dump() != after.dump())
    out->push_back(prefix + ": " + before.dump() + " -> " + after.dump());
}

nlohmann::json FilesToJson(const std::vector<UnitFile>& files) {
  nlohmann::json list = nlohmann::json::array();
  for (const UnitFile& f : files)
    list.push_back({{"path", f.path}, {"size", f.digest.size}, {"xxh3", f.digest.xxh3}});
  return list;
}

// The journal's two kinds of record, as docs/formats.md gives them.
nlohmann::json RunLine(const std::string& run_key, const nlohmann::json& parts) {
  return {{"run", run_key}, {"parts", parts}};
}
nlohmann::json UnitLine(const std::string& unit, const std::string& key, const std::string& run_key,
                        const std::vector<UnitFile>& files) {
  return {{"unit", unit}, {"key", key}, {"run_key", run_key}, {"files", FilesToJson(files)}};
}

int OpenForAppending(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) ThrowInputError(path.string(), "", "cannot open: " + SystemErrorText(errno));
  return fd;
}

}  // namespace

bool OutputFolderOptions::Check(std::string* why) const {
  if (kCompletionCheckNames.Name(check) == "?") {
    if (why) *why = "unknown completion check";
    return false;
  }
  return true;
}

namespace {

OutputFolderOptions Checked(OutputFolderOptions options) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << "output folder options: " << why;
  return options;
}

}  // namespace

OutputFolder::OutputFolder(fs::path root, OutputFolderOptions options)
    : options_(Checked(std::move(options))),
      lock_(std::move(root), options_.writer),
      root_(lock_.root()) {
  ReadJournal();
}

OutputFolder::~OutputFolder() {
  if (journal_fd_ >= 0) ::close(journal_fd_);
}

void OutputFolder::ReadJournal() {
  const fs::path path = root_ / kJournalFileName;
  std::error_code ec;
  std::string text;
  if (fs::exists(path, ec)) {
    text = ReadTextFile(path);
    const std::vector<std::string_view> lines = SplitLines(text);
    int unreadable = 0;
    for (size_t i = 0; i < lines.size(); ++i) {
      if (TrimSpaces(lines[i]).empty()) continue;
      const nlohmann::json line = nlohmann::json::parse(lines[i], nullptr, false);
      const bool last = i + 1 == lines.size();
      auto skip = [&] {
        // A last line cut short is a run killed while appending; others are damage.
        if (!last || text.back() == '\n') ++unreadable;
      };
      if (!line.is_object()) {
        skip();
        continue;
      }
      try {
        if (line.contains("run")) {
          last_run_parts_ = line.at("parts");
          continue;
        }
        Unit unit;
        const std::string name = line.at("unit").get<std::string>();
        const bool remaking = line.value("remaking", false);
        unit.key = remaking ? "" : line.at("key").get<std::string>();
        unit.run_key = remaking ? "" : line.at("run_key").get<std::string>();
        bool safe = true;
        for (const auto& f : line.at("files")) {
          UnitFile file{f.at("path").get<std::string>(),
                        {f.at("size").get<std::uint64_t>(), f.at("xxh3").get<std::string>()}};
          safe = safe && IsSafeRelativePath(file.path);
          unit.files.push_back(std::move(file));
        }
        if (!safe) {
          skip();
          continue;
        }
        units_[name] = std::move(unit);
      } catch (const nlohmann::json::exception&) {
        skip();
      }
    }
    if (unreadable > 0) {
      D3P_LOG(kWarning) << path.string() << ": " << unreadable
                        << " lines are not journal records and were ignored; the units they "
                           "described will be made again";
    }
  }
  journal_fd_ = OpenForAppending(path);
  // A line a killed run cut short is dropped, so the next record starts on its own line.
  if (!text.empty() && text.back() != '\n') {
    const size_t end = text.rfind('\n');
    if (::ftruncate(journal_fd_, static_cast<off_t>(end == std::string::npos ? 0 : end + 1)) != 0)
      ThrowInputError(path.string(), "", "cannot drop a cut last line: " + SystemErrorText(errno));
  }
}

void OutputFolder::AppendToJournal(const nlohmann::json& line) {
  const fs::path path = root_ / kJournalFileName;
  WriteAll(journal_fd_, line.dump() + "\n", path);
  if (::fdatasync(journal_fd_) != 0)
    ThrowInputError(path.string(), "", "flush failed: " + SystemErrorText(errno));
}

std::vector<std::string> OutputFolder::BeginRun(const nlohmann::json& parts) {
  const std::string text = parts.dump();
  const bool changed = last_run_parts_.dump() != text;
  std::vector<std::string> differences;
  if (changed && !last_run_parts_.is_null())
    CollectDifferences(last_run_parts_, parts, "", &differences);
  if (differences.size() > kMaxDifferencesShown) {
    const size_t more = differences.size() - kMaxDifferencesShown;
    differences.resize(kMaxDifferencesShown);
    differences.push_back("and " + std::to_string(more) + " more");
  }
  run_key_ = HashBytes(text);
  std::lock_guard lock(mutex_);
  if (changed) AppendToJournal(RunLine(run_key_, parts));
  last_run_parts_ = parts;
  return differences;
}

std::string OutputFolder::UnitKey(const nlohmann::json& unit_parts) const {
  D3P_CHECK(!run_key_.empty()) << "UnitKey before BeginRun";
  return HashBytes(run_key_ + "\n" + unit_parts.dump());
}

UnitCheck OutputFolder::Check(const std::string& unit, const std::string& key) const {
  Unit recorded;
  {
    std::lock_guard lock(mutex_);
    const auto it = units_.find(unit);
    if (it == units_.end()) return {UnitState::kNew, ""};
    recorded = it->second;
  }
  if (recorded.key.empty()) return {UnitState::kInterrupted, ""};
  if (recorded.key != key) {
    return {recorded.run_key == run_key_ ? UnitState::kInputsChanged : UnitState::kOtherRun, ""};
  }
  for (const UnitFile& file : recorded.files) {
    const fs::path path = root_ / file.path;
    std::error_code ec;
    const std::uintmax_t size = fs::file_size(path, ec);
    if (ec) return {UnitState::kFileMissing, file.path + " is missing"};
    if (size != file.digest.size) {
      return {UnitState::kFileDamaged, file.path + " has " + std::to_string(size) + " bytes, " +
                                           std::to_string(file.digest.size) + " were written"};
    }
    if (options_.check == CompletionCheck::kChecksums && HashFile(path) != file.digest)
      return {UnitState::kFileDamaged, file.path + " differs from what was written"};
  }
  return {UnitState::kComplete, ""};
}

void OutputFolder::RemoveUnitFile(const std::string& path) {
  if (!IsSafeRelativePath(path)) return;
  std::error_code ec;
  fs::path file = root_ / path;
  fs::remove(file, ec);
  // Folders the removal emptied go too, up to the root.
  for (fs::path dir = file.parent_path(); dir != root_ && dir.has_relative_path();
       dir = dir.parent_path()) {
    if (!fs::is_empty(dir, ec) || ec || !fs::remove(dir, ec)) break;
  }
}

void OutputFolder::BeginRemaking(const std::string& unit) {
  std::lock_guard lock(mutex_);
  const auto it = units_.find(unit);
  if (it == units_.end() || it->second.key.empty()) return;
  AppendToJournal({{"unit", unit}, {"remaking", true}, {"files", FilesToJson(it->second.files)}});
  it->second.key.clear();
  it->second.run_key.clear();
}

void OutputFolder::Record(const std::string& unit, const std::string& key,
                          const std::vector<UnitFile>& files) {
  for (const UnitFile& f : files) D3P_CHECK(IsSafeRelativePath(f.path)) << f.path;
  std::lock_guard lock(mutex_);
  // Files the unit no longer has go first: a kill after this leaves them listed in the journal.
  const auto it = units_.find(unit);
  if (it != units_.end()) {
    for (const UnitFile& old : it->second.files) {
      const bool kept = std::any_of(files.begin(), files.end(),
                                    [&](const UnitFile& f) { return f.path == old.path; });
      if (!kept) RemoveUnitFile(old.path);
    }
  }
  AppendToJournal(UnitLine(unit, key, run_key_, files));
  units_[unit] = {key, run_key_, files};
}

int OutputFolder::FinishRun() {
  D3P_CHECK(!run_key_.empty()) << "FinishRun before BeginRun";
  std::lock_guard lock(mutex_);
  int removed = 0;
  for (auto it = units_.begin(); it != units_.end();) {
    if (it->second.run_key == run_key_) {
      ++it;
      continue;
    }
    for (const UnitFile& f : it->second.files) RemoveUnitFile(f.path);
    it = units_.erase(it);
    ++removed;
  }
  std::string text = RunLine(run_key_, last_run_parts_).dump() + "\n";
  for (const auto& [name, unit] : units_)
    text += UnitLine(name, unit.key, unit.run_key, unit.files).dump() + "\n";
  const fs::path path = root_ / kJournalFileName;
  WriteFileAtomic(path, text);
  ::close(journal_fd_);
  journal_fd_ = OpenForAppending(path);
  return removed;
}

}  // namespace d3p
