#include "body/model_location.h"

#include <cstdlib>
#include <system_error>

#include "body/body_model_file.h"
#include "core/error.h"

#ifndef D3P_CONFIGURED_DATA_DIR
#define D3P_CONFIGURED_DATA_DIR ""
#endif

namespace d3p {

std::filesystem::path ConfiguredDataDir() {
  if (const char* env = std::getenv("D3P_DATA_DIR"); env && *env) return env;
  return D3P_CONFIGURED_DATA_DIR;
}

std::filesystem::path InstalledSharePath(std::string_view file) {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return std::filesystem::path("share/d3p") / file;
  return exe.parent_path().parent_path() / "share/d3p" / file;
}

std::filesystem::path DefaultBodyModelPath() {
  if (const char* env = std::getenv("D3P_BODY_MODEL"); env && *env) return env;
  return InstalledSharePath("default_body.d3pbody");
}

BodyModel LoadDefaultBodyModel() {
  const std::filesystem::path path = DefaultBodyModelPath();
  if (!std::filesystem::exists(path)) {
    throw Error(
        "no body model: " + path.string() +
        " does not exist; pass --model, set D3P_BODY_MODEL, or run 'd3p body build-default -o " +
        path.string() + "' (it needs the shared data: makehuman/ and ansur2/)");
  }
  return ReadBodyModel(path);
}

BodyModel LoadBodyModel(const std::filesystem::path& path) {
  return path.empty() ? LoadDefaultBodyModel() : ReadBodyModel(path);
}

}  // namespace d3p
