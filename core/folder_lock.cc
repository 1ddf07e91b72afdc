#include "core/folder_lock.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <ctime>

#include "core/error.h"
#include "core/file_io.h"
#include "core/logging.h"
#include "core/text_lines.h"

namespace d3p {
namespace fs = std::filesystem;
namespace {

std::string LocalTimeNow() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  localtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%d %H:%M:%S", &tm);
  return text;
}

}  // namespace

FolderLock::FolderLock(fs::path root, const std::string& writer) : root_(std::move(root)) {
  D3P_REQUIRE(!writer.empty() && writer.find('\n') == std::string::npos)
      << "the writer's name must be one non-empty line";
  std::error_code ec;
  fs::create_directories(root_, ec);
  if (ec) ThrowInputError(root_.string(), "", "cannot create the output folder: " + ec.message());
  if (!fs::is_directory(root_, ec))
    ThrowInputError(root_.string(), "", "is not a folder, expected an output folder");

  const fs::path lock_path = root_ / kFolderLockName;
  fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    ThrowInputError(lock_path.string(), "",
                    "cannot open the folder's lock: " + SystemErrorText(errno));
  const int lock_error = ::flock(fd_, LOCK_EX | LOCK_NB) == 0 ? 0 : errno;
  if (lock_error == ENOLCK || lock_error == EOPNOTSUPP) {
    // Some network and FUSE file systems lock nothing: write on, unguarded, and say so.
    D3P_LOG(kWarning) << root_.string() << ": this file system cannot lock ("
                      << SystemErrorText(lock_error)
                      << "); nothing stops a second run writing here";
  } else if (lock_error != 0) {
    const bool busy = lock_error == EWOULDBLOCK;
    const std::string reason = SystemErrorText(lock_error);
    std::string holder;
    if (busy) {
      char text[512] = {};
      const ssize_t n = ::pread(fd_, text, sizeof(text) - 1, 0);
      holder = n > 0 ? std::string(TrimSpaces(std::string_view(text, static_cast<size_t>(n)))) : "";
    }
    ::close(fd_);
    fd_ = -1;
    if (busy) {
      ThrowInputError(root_.string(), "",
                      "another run is writing into this folder (" +
                          (holder.empty() ? std::string("unknown process") : holder) +
                          "); wait for it to end, or choose another output folder");
    }
    ThrowInputError(lock_path.string(), "", "cannot lock: " + reason);
  }
  const std::string holder =
      "pid " + std::to_string(::getpid()) + ", " + writer + ", since " + LocalTimeNow() + "\n";
  if (::ftruncate(fd_, 0) != 0 ||
      ::pwrite(fd_, holder.data(), holder.size(), 0) != static_cast<ssize_t>(holder.size())) {
    D3P_LOG(kWarning) << lock_path.string()
                      << ": cannot note the writer: " << SystemErrorText(errno);
  }

  // Holding the lock, no other run writes here; a temporary whose writer is gone is a killed
  // run's. (One whose writer lives belongs to a run in a subfolder with a lock of its own.)
  for (auto it = fs::recursive_directory_iterator(
           root_, fs::directory_options::skip_permission_denied, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const std::optional<long> writer_pid = AtomicWriterTemporaryPid(it->path());
    const bool writer_lives =
        writer_pid && (::kill(static_cast<pid_t>(*writer_pid), 0) == 0 || errno == EPERM);
    if (writer_pid && !writer_lives && it->is_regular_file(ec)) {
      std::error_code remove_ec;
      if (fs::remove(it->path(), remove_ec)) ++removed_temporaries_;
    }
  }
  if (removed_temporaries_ > 0) {
    D3P_LOG(kInfo) << root_.string() << ": removed " << removed_temporaries_
                   << " temporary files that an interrupted run left";
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

}  // namespace d3p
