#include "core/content_hash.h"

#include <fcntl.h>
#include <unistd.h>
#include <xxhash.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include "core/error.h"

namespace d3p {
namespace {

XXH3_state_t* State(void* state) { return static_cast<XXH3_state_t*>(state); }

std::string Hex(XXH128_hash_t hash) {
  XXH128_canonical_t canonical;
  XXH128_canonicalFromHash(&canonical, hash);
  std::string hex(2 * sizeof(canonical.digest), '0');
  for (size_t i = 0; i < sizeof(canonical.digest); ++i)
    std::snprintf(&hex[2 * i], 3, "%02x", canonical.digest[i]);
  return hex;
}

}  // namespace

ContentHasher::ContentHasher() : state_(XXH3_createState()) {
  if (!state_) throw std::bad_alloc();
  XXH3_128bits_reset(State(state_));
}

ContentHasher::~ContentHasher() { XXH3_freeState(State(state_)); }

void ContentHasher::Update(std::string_view bytes) {
  XXH3_128bits_update(State(state_), bytes.data(), bytes.size());
  size_ += bytes.size();
}

FileDigest ContentHasher::Digest() const {
  return {size_, Hex(XXH3_128bits_digest(State(state_)))};
}

std::string HashBytes(std::string_view bytes) {
  return Hex(XXH3_128bits(bytes.data(), bytes.size()));
}

std::uint64_t Hash64(std::string_view bytes) { return XXH3_64bits(bytes.data(), bytes.size()); }

FileDigest HashFile(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    ThrowInputError(path.string(), "", std::string("cannot open: ") + SystemErrorText(errno));
  ContentHasher hasher;
  std::vector<char> buffer(1 << 20);
  for (;;) {
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string reason = SystemErrorText(errno);
      ::close(fd);
      ThrowInputError(path.string(), "", "read failed: " + reason);
    }
    hasher.Update(std::string_view(buffer.data(), static_cast<size_t>(n)));
  }
  ::close(fd);
  return hasher.Digest();
}

}  // namespace d3p
