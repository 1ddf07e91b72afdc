#pragma once

// Shared plumbing of the d3p commands: common options (--config, --verbose,
// --quiet), JSON/YAML configuration files, the effective configuration
// written beside outputs, exit codes, and the terminal progress display.
//
// Exit codes: 0 success, 1 the run failed (d3p::Error: names file, field,
// value), 2 bad usage (unknown command or option, bad option value or combination).

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "body/body_evaluator.h"
#include "body/body_model.h"
#include "core/camera.h"
#include "core/output_folder.h"
#include "core/progress.h"
#include "core/session.h"

namespace d3p::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitInternalError = 3;  // a bug in d3p (a failed D3P_CHECK)

// A CLI11 app for the command "d3p <name>" with --config, --verbose, --quiet.
class Command {
 public:
  Command(std::string name, std::string summary);

  CLI::App& app() { return app_; }
  const std::string& name() const { return name_; }

  // Parses argv (argv[0] is the command name); runs `body` and maps
  // exceptions to exit codes with messages on stderr.
  int Run(int argc, char** argv, const std::function<void()>& body);

  // The options as they took effect (defaults included), as JSON.
  nlohmann::json EffectiveConfig() const;
  // Writes EffectiveConfig() to `path` atomically.
  void WriteEffectiveConfig(const std::filesystem::path& path,
                            const nlohmann::json& extra = nlohmann::json::object()) const;
  // Beside an output file: "<out>.config.json"; inside an output folder:
  // "<out>/d3p-config.json". `extra` adds fields (d3p_ keys: metadata, not options).
  void WriteEffectiveConfigBeside(const std::filesystem::path& output,
                                  const nlohmann::json& extra = nlohmann::json::object()) const;
  // For a resume key: the options as they took effect, without `not_in_key`
  // (inputs whose contents are keyed instead, threads, display options) and
  // without --config, --verbose and --quiet; every number as a double.
  nlohmann::json OptionsForKey(std::initializer_list<std::string_view> not_in_key) const;

  // The --config file given, or "".
  std::string ConfigFile() const;

  // Progress display for library calls: a bar on a terminal, plain lines otherwise.
  ProgressCallback Progress() const;

 private:
  std::string name_;
  CLI::App app_;
  bool verbose_ = false;
  bool quiet_ = false;
};

// The --model option of every body command: a .d3pbody file, else the
// default model (body/model_location.h). `role` says what the model is for.
CLI::Option* AddModelOption(CLI::App& app, std::string* path, std::string_view role = "Body model");

// A shape file option (--shape, or a positional) with --allow-extreme: the
// shape is checked against the model's box (CheckShapeInBox).
// "Shape JSON {"alpha": [8], "beta": [N]}": the shape file's form for option help.
std::string ShapeJsonForm();

struct ShapeOption {
  std::string path;
  bool allow_extreme = false;
  void Add(CLI::App& app, const std::string& name, const std::string& description);
  // The shape (zeros without a file) as alpha and beta of a BodyParameters.
  BodyParameters Read(const BodyModel& model) const;
  // Another shape file, checked against the same box.
  BodyParameters ReadFile(const BodyModel& model, const std::string& file) const;
};

// --verify checksums|sizes: what makes an earlier run's unit count as whole
// (kCompletionCheckNames parses the value).
CLI::Option* AddCompletionCheckOption(CLI::App& app, std::string* check);

// Reads JSON or YAML (a superset of JSON) into CLI11 items; keys starting with
// "d3p_" are metadata and skipped. Writes JSON.
class JsonYamlConfig : public CLI::Config {
 public:
  std::string to_config(const CLI::App* app, bool default_also, bool write_description,
                        std::string prefix) const override;
  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override;
};

// Options' values as JSON: numbers and booleans typed, repeated options as arrays.
nlohmann::json OptionsToJson(const CLI::App& app, bool default_also);

// The session calibration's cameras in the session's order, by name; throws
// naming calib/cameras.json where a session camera is missing from it.
std::vector<Camera> SessionCameras(const Session& session);

}  // namespace d3p::cli
