#pragma once

// Content digests for resume keys and verified outputs: XXH3-128 (xxHash,
// Debian's libxxhash), written as 32 lower-case hex digits. Not a
// cryptographic hash: it detects changed inputs and damaged files, not forgery.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace d3p {

// A file's size and digest, as recorded when it was written.
struct FileDigest {
  std::uint64_t size = 0;
  std::string xxh3;  // 32 hex digits

  bool operator==(const FileDigest& other) const = default;
};

// Digest of bytes given in pieces.
class ContentHasher {
 public:
  ContentHasher();
  ~ContentHasher();
  ContentHasher(const ContentHasher&) = delete;
  ContentHasher& operator=(const ContentHasher&) = delete;
  void Update(std::string_view bytes);
  FileDigest Digest() const;

 private:
  void* state_;  // XXH3_state_t, kept out of this header
  std::uint64_t size_ = 0;
};

std::string HashBytes(std::string_view bytes);
// XXH3-64 of `bytes`: for seeds drawn from names.
std::uint64_t Hash64(std::string_view bytes);
// Reads `path` through; throws d3p::Error naming it (with the system's reason) when it cannot.
FileDigest HashFile(const std::filesystem::path& path);

}  // namespace d3p
