#include "tests/test_support.h"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <numbers>

#include "core/error.h"

namespace d3p::test {
namespace fs = std::filesystem;

std::optional<fs::path> DataDir() {
  const char* env = std::getenv("D3P_DATA_DIR");
  const fs::path dir = env ? fs::path(env) : fs::path(D3P_DEFAULT_DATA_DIR);
  if (fs::is_directory(dir)) return dir;
  return std::nullopt;
}

ScratchDir::ScratchDir() {
  static int counter = 0;
  std::random_device device;
  path_ = fs::temp_directory_path() /
          ("d3p-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" +
           std::to_string(device() % 100000));
  fs::create_directories(path_);
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

Camera RandomCamera(std::mt19937& rng, DistortionModel model, const std::string& name) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Camera c;
  c.name = name;
  c.width = 1920;
  c.height = 1200;
  c.fx = 1400 + 200 * u(rng);
  c.fy = c.fx * (1 + 0.01 * u(rng));
  c.cx = c.width / 2.0 + 20 * u(rng);
  c.cy = c.height / 2.0 + 20 * u(rng);
  const double k[8] = {-0.25 + 0.05 * u(rng), 0.08 + 0.02 * u(rng), 1e-3 * u(rng), 1e-3 * u(rng),
                       -0.02 + 0.01 * u(rng), 0.05 * u(rng),        0.01 * u(rng), 0.002 * u(rng)};
  c.model = model;
  for (int i = 0; i < NumDistortionParams(model); ++i) c.distortion[i] = k[i];
  // Camera centre on a ring, looking at the origin, z up in the world.
  const double azimuth = std::numbers::pi * u(rng);
  const Eigen::Vector3d centre(3.5 * std::cos(azimuth), 3.5 * std::sin(azimuth),
                               1.5 + 0.5 * u(rng));
  // Draws in sequence (argument evaluation order is unspecified): same cameras with every compiler.
  const double target_x = 0.1 * u(rng), target_y = 0.1 * u(rng);
  c.cam_from_world = CamFromWorldLookingAt(centre, Eigen::Vector3d(target_x, target_y, 1.0));
  return c;
}

std::vector<Camera> RandomRig(std::mt19937& rng, int count) {
  constexpr DistortionModel kModels[] = {DistortionModel::kOpenCV8, DistortionModel::kOpenCV5,
                                         DistortionModel::kOpenCV4, DistortionModel::kNone};
  std::vector<Camera> rig;
  for (int i = 0; i < count; ++i)
    rig.push_back(RandomCamera(rng, kModels[i % 4], "cam" + std::to_string(i)));
  return rig;
}

Eigen::Vector3d RandomVisiblePoint(std::mt19937& rng, const Camera& camera) {
  std::uniform_real_distribution<double> u(0.05, 0.95), depth(1.0, 6.0);
  const double su = u(rng), sv = u(rng), z = depth(rng);  // in sequence, for every compiler
  const Eigen::Vector3d ray((su * camera.width - camera.cx) / camera.fx,
                            (sv * camera.height - camera.cy) / camera.fy, 1.0);
  return camera.cam_from_world.Inverse() * (ray * z);
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

CommandResult RunShell(const std::string& command) {
  CommandResult result;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    result.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

CommandResult RunD3p(const std::string& arguments, const fs::path& working_dir) {
  std::string command;
  if (!working_dir.empty()) command = "cd '" + working_dir.string() + "' && ";
  command += std::string("'") + D3P_BINARY + "' " + arguments + " </dev/null";
  return RunShell(command);
}

BackgroundD3p::BackgroundD3p(const std::string& arguments, const fs::path& working_dir,
                             const fs::path& log) {
  const std::string command = "cd '" + working_dir.string() + "' && exec '" + D3P_BINARY + "' " +
                              arguments + " </dev/null >'" + log.string() + "' 2>&1";
  pid_ = ::fork();
  if (pid_ == 0) {
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
}

BackgroundD3p::~BackgroundD3p() {
  if (pid_ > 0 && status_ < 0) {
    Kill(SIGKILL);
    Wait();
  }
}

void BackgroundD3p::Kill(int signal) {
  if (pid_ > 0 && status_ < 0) ::kill(pid_, signal);
}

int BackgroundD3p::Wait() {
  if (status_ >= 0 || pid_ <= 0) return status_;
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return status_;
}

bool BackgroundD3p::Ended() {
  if (status_ >= 0 || pid_ <= 0) return true;
  int status = 0;
  if (::waitpid(pid_, &status, WNOHANG) != pid_) return false;
  status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return true;
}

bool HaveProgram(const std::string& name) {
  return RunShell("command -v " + name + " >/dev/null").exit_code == 0;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace d3p::test
