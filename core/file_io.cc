#include "core/file_io.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace d3p {
namespace fs = std::filesystem;

std::string ReadTextFile(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec))
    ThrowInputError(path.string(), "", "is a folder, expected a file");
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    ThrowInputError(
        path.string(), "",
        "cannot open: " + (errno ? SystemErrorText(errno) : std::string("unknown reason")));
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) ThrowInputError(path.string(), "", "read failed");
  return buffer.str();
}

AtomicFileWriter::AtomicFileWriter(fs::path path) : path_(std::move(path)) {
  static std::atomic<int> counter{0};
  const fs::path parent = path_.has_parent_path() ? path_.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) ThrowInputError(parent.string(), "", "cannot create folder: " + ec.message());
  // Hidden name beside the target (same file system, so rename is atomic).
  temporary_ = parent / ("." + path_.filename().string() + ".tmp." + std::to_string(::getpid()) +
                         "." + std::to_string(counter++));
  fd_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0)
    ThrowInputError(temporary_.string(), "",
                    std::string("cannot create: ") + SystemErrorText(errno));
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ < 0) return;
  ::close(fd_);
  std::error_code ec;
  fs::remove(temporary_, ec);
}

void WriteAll(int fd, std::string_view bytes, const fs::path& path) {
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      ThrowInputError(path.string(), "", "write failed: " + SystemErrorText(errno));
    }
    written += static_cast<size_t>(n);
  }
}

void AtomicFileWriter::Write(std::string_view bytes) {
  D3P_CHECK(fd_ >= 0) << path_ << ": write after commit";
  WriteAll(fd_, bytes, path_);
  hasher_.Update(bytes);
}

FileDigest AtomicFileWriter::Commit() {
  D3P_CHECK(fd_ >= 0) << path_ << ": committed twice";
  const int fd = fd_;
  fd_ = -1;
  std::error_code ec;
  const bool synced = ::fsync(fd) == 0;
  const int sync_error = errno;
  const bool closed = ::close(fd) == 0;
  if (!synced || !closed) {
    const std::string reason = SystemErrorText(synced ? errno : sync_error);
    fs::remove(temporary_, ec);
    ThrowInputError(path_.string(), "", "flush failed: " + reason);
  }
  fs::rename(temporary_, path_, ec);
  if (ec) {
    const std::string reason = ec.message();
    std::error_code ignored;
    fs::remove(temporary_, ignored);
    ThrowInputError(path_.string(), "", "cannot replace: " + reason);
  }
  return hasher_.Digest();
}

FileDigest WriteFileAtomic(const fs::path& path, std::string_view contents) {
  AtomicFileWriter writer(path);
  writer.Write(contents);
  return writer.Commit();
}

std::optional<long> AtomicWriterTemporaryPid(const fs::path& path) {
  // "." name ".tmp." digits "." digits
  const std::string name = path.filename().string();
  if (name.size() < 8 || name[0] != '.') return std::nullopt;
  const size_t tmp = name.rfind(".tmp.");
  if (tmp == std::string::npos || tmp < 2) return std::nullopt;
  const std::string tail = name.substr(tmp + 5);
  const size_t dot = tail.find('.');
  auto digits = [](std::string_view s) {
    return !s.empty() && s.size() < 10 &&
           s.find_first_not_of("0123456789") == std::string_view::npos;
  };
  if (dot == std::string::npos || !digits(std::string_view(tail).substr(0, dot)) ||
      !digits(std::string_view(tail).substr(dot + 1)))
    return std::nullopt;
  return std::stol(tail.substr(0, dot));
}

bool IsAtomicWriterTemporary(const fs::path& path) {
  return AtomicWriterTemporaryPid(path).has_value();
}

std::string DescribeTextPosition(std::string_view text, size_t offset) {
  offset = std::min(offset, text.size());
  size_t line = 1, column = 1;
  for (size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

}  // namespace d3p
