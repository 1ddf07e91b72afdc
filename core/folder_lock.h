#pragma once

// One writer per output folder: a run takes the folder's lock (flock on
// <folder>/.d3p-lock, which names the writer) before it writes, and a second
// run into the same folder is refused with the first one's pid and command.
// The kernel drops the lock when its process ends, however it ends, so a
// killed run never leaves a folder locked; holding the lock, a run removes the
// temporary files (AtomicFileWriter's) that a killed run left anywhere under
// the folder.

#include <filesystem>
#include <string>

namespace d3p {

inline constexpr const char* kFolderLockName = ".d3p-lock";

class FolderLock {
 public:
  // Creates `root` and locks it for `writer` (one line, e.g. "d3p render").
  // Throws d3p::Error naming the folder when another run holds it, or when it
  // cannot be created or locked (with the system's reason).
  FolderLock(std::filesystem::path root, const std::string& writer);
  ~FolderLock();  // releases the lock
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  const std::filesystem::path& root() const { return root_; }
  int removed_temporaries() const { return removed_temporaries_; }

 private:
  std::filesystem::path root_;
  int fd_ = -1;
  int removed_temporaries_ = 0;
};

}  // namespace d3p
