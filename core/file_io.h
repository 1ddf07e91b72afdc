#pragma once

// File helpers. Every result file is written atomically: the contents go to a
// temporary file beside the target, are flushed to disk, then renamed over
// the target, so a crash leaves either the old file or the new one.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "core/content_hash.h"

namespace d3p {

// Reads a whole file; throws d3p::Error naming the file when it cannot.
std::string ReadTextFile(const std::filesystem::path& path);

// Writes `contents` to `path` atomically, creating missing parent folders.
// Returns the size and digest of what was written.
FileDigest WriteFileAtomic(const std::filesystem::path& path, std::string_view contents);

// The same in pieces, for files too big to hold in memory at once: Write()
// appends to the hidden temporary file, Commit() flushes it to disk and
// renames it over `path` and returns the size and digest of the bytes
// written (computed as they pass). Destroyed uncommitted, it removes the temporary and
// leaves any old file as it was. Errors name `path`.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  void Write(std::string_view bytes);
  FileDigest Commit();

 private:
  std::filesystem::path path_, temporary_;
  int fd_ = -1;
  ContentHasher hasher_;
};

// Writes all of `bytes` to the open file `fd` (retrying short and interrupted
// writes); throws d3p::Error naming `path` with the system's reason.
void WriteAll(int fd, std::string_view bytes, const std::filesystem::path& path);

// The temporary files AtomicFileWriter names: ".<name>.tmp.<pid>.<n>"; the
// pid of the process that wrote it, or nullopt for any other name.
std::optional<long> AtomicWriterTemporaryPid(const std::filesystem::path& path);
bool IsAtomicWriterTemporary(const std::filesystem::path& path);

// Line and column (1-based) of byte `offset` in `text`, as "line L, column C".
std::string DescribeTextPosition(std::string_view text, size_t offset);

}  // namespace d3p
