#pragma once

// Helpers shared by the tests: seeded random cameras and rigs, the shared
// data folder, scratch folders and running the d3p binary.

#include <filesystem>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/camera.h"

namespace d3p::test {

// ../shared/data, or $D3P_DATA_DIR; nullopt (tests skip) where absent.
std::optional<std::filesystem::path> DataDir();

// A fresh empty folder under the system temp dir, removed at destruction.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// A plausible studio camera with the given distortion model (realistic
// magnitudes), looking at the world origin from about 3-4 m.
Camera RandomCamera(std::mt19937& rng, DistortionModel model, const std::string& name);
// A ring of cameras around the origin, cycling through all distortion models.
std::vector<Camera> RandomRig(std::mt19937& rng, int count);
// A world point within the field of view of `camera`, 1-6 m in front of it.
Eigen::Vector3d RandomVisiblePoint(std::mt19937& rng, const Camera& camera);

// The message of the d3p::Error that `f` throws; "(no error)" when it throws none.
std::string ErrorOf(const std::function<void()>& f);

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};
// Whether `text` (a command's output) holds `part`.
bool Contains(const std::string& text, const std::string& part);

// Runs "d3p <arguments>" through the shell in `working_dir`.
CommandResult RunD3p(const std::string& arguments, const std::filesystem::path& working_dir = {});
// Runs an arbitrary shell command.
CommandResult RunShell(const std::string& command);
bool HaveProgram(const std::string& name);

// "d3p <arguments>" started in the background in `working_dir`, output to
// `log` (or discarded): for tests that kill a run or run two at once.
class BackgroundD3p {
 public:
  BackgroundD3p(const std::string& arguments, const std::filesystem::path& working_dir,
                const std::filesystem::path& log = "/dev/null");
  ~BackgroundD3p();  // kills and reaps a run still going
  BackgroundD3p(const BackgroundD3p&) = delete;
  BackgroundD3p& operator=(const BackgroundD3p&) = delete;
  int pid() const { return pid_; }
  void Kill(int signal);
  // Whether the run has ended (without waiting).
  bool Ended();
  // The exit code, or 128 + the signal that ended it.
  int Wait();

 private:
  int pid_ = -1;
  int status_ = -1;
};

}  // namespace d3p::test
