#include "apps/cli.h"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <opencv2/core.hpp>

#include "body/body_files.h"
#include "core/camera_formats.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/logging.h"
#include "core/version.h"

namespace d3p::cli {
namespace {

// Stands for the config file's path in messages of JsonYamlConfig, which is not told it.
constexpr const char* kConfigFilePlaceholder = "<config file>";

// "<config file>: line L, column C: what", for JsonYamlConfig's errors.
CLI::ConversionError ConfigError(const YAML::Mark& mark, const std::string& what) {
  return CLI::ConversionError(std::string(kConfigFilePlaceholder) + ": line " +
                              std::to_string(mark.line + 1) + ", column " +
                              std::to_string(mark.column + 1) + ": " + what);
}

nlohmann::json TypedValue(const std::string& text) {
  if (text == "true") return true;
  if (text == "false") return false;
  double number = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), number);
  if (!text.empty() && r.ec == std::errc() && r.ptr == text.data() + text.size()) {
    int64_t integer = 0;
    const auto ri = std::from_chars(text.data(), text.data() + text.size(), integer);
    if (ri.ec == std::errc() && ri.ptr == text.data() + text.size()) return integer;
    return number;
  }
  return text;
}

void CollectItems(const YAML::Node& node, std::vector<std::string> parents,
                  std::vector<CLI::ConfigItem>* items) {
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    if (key.rfind("d3p_", 0) == 0) continue;
    const YAML::Node& value = entry.second;
    if (value.IsMap()) {
      auto child = parents;
      child.push_back(key);
      CollectItems(value, child, items);
      continue;
    }
    CLI::ConfigItem item;
    item.parents = parents;
    item.name = key;
    if (value.IsSequence()) {
      for (const auto& element : value) item.inputs.push_back(element.as<std::string>());
    } else if (value.IsScalar()) {
      item.inputs.push_back(value.as<std::string>());
    }
    items->push_back(std::move(item));
  }
}

class ProgressDisplay {
 public:
  explicit ProgressDisplay(bool terminal) : terminal_(terminal) {}
  void operator()(const ProgressEvent& e) {
    const auto now = std::chrono::steady_clock::now();
    const double fraction = e.total > 0 ? static_cast<double>(e.done) / e.total : 0.0;
    if (terminal_) {
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(fraction * kWidth);
      std::string bar(filled, '=');
      if (filled < kWidth) bar += '>' + std::string(kWidth - filled - 1, ' ');
      std::fprintf(stderr, "\r%s [%s] %3.0f%% %lld/%lld%s", e.task.c_str(), bar.c_str(),
                   100 * fraction, static_cast<long long>(e.done), static_cast<long long>(e.total),
                   e.finished ? "\n" : "");
      std::fflush(stderr);
      return;
    }
    // Plain lines: at the start, every 10% or 5 s, and at the end.
    const int decile = static_cast<int>(fraction * 10);
    if (e.finished || e.done == 0 || decile > last_decile_ ||
        now - last_line_ > std::chrono::seconds(5)) {
      std::fprintf(stderr, "%s: %lld/%lld (%.0f%%)%s\n", e.task.c_str(),
                   static_cast<long long>(e.done), static_cast<long long>(e.total), 100 * fraction,
                   e.finished ? " done" : "");
      last_decile_ = decile;
      last_line_ = now;
    }
  }

 private:
  bool terminal_;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point last_line_;
};

}  // namespace

nlohmann::json OptionsToJson(const CLI::App& app, bool default_also) {
  nlohmann::json out = nlohmann::json::object();
  for (const CLI::Option* opt : app.get_options({})) {
    if (!opt->get_configurable()) continue;
    const std::string name = opt->get_single_name();
    if (name.empty() || name == "help" || name == "config") continue;
    const bool is_flag = opt->get_expected_min() == 0;
    const auto results = opt->reduced_results();
    nlohmann::json value;
    if (is_flag) {
      value = opt->count() > 0;
    } else if (!results.empty()) {
      if (results.size() == 1 && opt->get_expected_max() <= 1) {
        value = TypedValue(results[0]);
      } else {
        value = nlohmann::json::array();
        for (const auto& r : results) value.push_back(TypedValue(r));
      }
    } else if (default_also && !opt->get_default_str().empty()) {
      value = TypedValue(opt->get_default_str());
    } else {
      continue;
    }
    out[name] = value;
  }
  return out;
}

std::string JsonYamlConfig::to_config(const CLI::App* app, bool default_also, bool,
                                      std::string) const {
  return OptionsToJson(*app, default_also).dump(2) + "\n";
}

std::vector<CLI::ConfigItem> JsonYamlConfig::from_config(std::istream& input) const {
  std::vector<CLI::ConfigItem> items;
  YAML::Node root;
  try {
    root = YAML::Load(input);
  } catch (const YAML::Exception& e) {
    throw ConfigError(e.mark, "invalid JSON/YAML: " + e.msg);
  }
  if (root.IsNull()) return items;
  if (!root.IsMap()) {
    throw CLI::ConversionError(std::string(kConfigFilePlaceholder) +
                               ": expected a mapping of option names to values");
  }
  try {
    CollectItems(root, {}, &items);
  } catch (const YAML::Exception& e) {
    throw ConfigError(e.mark, "expected an option name with a value or a list of values");
  }
  return items;
}

CLI::Option* AddModelOption(CLI::App& app, std::string* path, std::string_view role) {
  return app.add_option(
      "--model", *path,
      std::string(role) + " (.d3pbody; default: $D3P_BODY_MODEL, else the built-in default model)");
}

Command::Command(std::string name, std::string summary)
    : name_(std::move(name)), app_(std::move(summary), "d3p " + name_) {
  app_.config_formatter(std::make_shared<JsonYamlConfig>());
  app_.allow_config_extras(CLI::config_extras_mode::error);  // a typo in a config file is an error
  app_.set_config("--config", "", "Read options from a JSON or YAML file (keys are option names)");
  app_.add_flag("-v,--verbose", verbose_, "Log debug messages");
  app_.add_flag("-q,--quiet", quiet_, "Log only errors and show no progress");
  app_.get_formatter()->column_width(34);
}

nlohmann::json Command::EffectiveConfig() const {
  nlohmann::json config = OptionsToJson(app_, /*default_also=*/true);
  config["d3p_command"] = name_;
  config["d3p_version"] = kVersion;
  return config;
}

void Command::WriteEffectiveConfig(const std::filesystem::path& path,
                                   const nlohmann::json& extra) const {
  nlohmann::json config = EffectiveConfig();
  config.update(extra);
  WriteFileAtomic(path, config.dump(2) + "\n");
}

void Command::WriteEffectiveConfigBeside(const std::filesystem::path& output,
                                         const nlohmann::json& extra) const {
  if (std::filesystem::is_directory(output)) {
    WriteEffectiveConfig(output / "d3p-config.json", extra);
  } else {
    WriteEffectiveConfig(output.string() + ".config.json", extra);
  }
}

nlohmann::json Command::OptionsForKey(std::initializer_list<std::string_view> not_in_key) const {
  nlohmann::json options = OptionsToJson(app_, /*default_also=*/true);
  for (std::string_view name : not_in_key) options.erase(std::string(name));
  for (const char* common : {"verbose", "quiet"}) options.erase(common);
  // Numbers as doubles: "--sigma 3.0" and the default 3 are one value.
  std::function<void(nlohmann::json&)> canonical = [&](nlohmann::json& value) {
    if (value.is_number()) value = value.get<double>();
    if (value.is_structured()) {
      for (nlohmann::json& element : value) canonical(element);
    }
  };
  canonical(options);
  return options;
}

void ShapeOption::Add(CLI::App& app, const std::string& name, const std::string& description) {
  app.add_option(name, path, description);
  app.add_flag("--allow-extreme", allow_extreme,
               "Accept shapes beyond +-5 sigma of the model's tables (up to +-10)");
}

std::string ShapeJsonForm() {
  return "Shape JSON {\"alpha\": [" + std::to_string(kNumBoneScales) + "], \"beta\": [" +
         std::to_string(kNumShapeOffsets) + "]}";
}

BodyParameters ShapeOption::Read(const BodyModel& model) const {
  return path.empty() ? BodyParameters{} : ReadFile(model, path);
}

BodyParameters ShapeOption::ReadFile(const BodyModel& model, const std::string& file) const {
  BodyParameters parameters;
  ReadShapeFile(file, &parameters);
  CheckShapeInBox(model, parameters, file,
                  allow_extreme ? kExtremeShapeBoxSigmas : kShapeBoxSigmas);
  return parameters;
}

CLI::Option* AddCompletionCheckOption(CLI::App& app, std::string* check) {
  *check = kCompletionCheckNames.Name(CompletionCheck::kChecksums);
  return app
      .add_option("--verify", *check,
                  "What makes an earlier run's output count as whole: checksums (every file "
                  "read) or sizes")
      ->check(CLI::IsMember({std::string(kCompletionCheckNames.Name(CompletionCheck::kChecksums)),
                             std::string(kCompletionCheckNames.Name(CompletionCheck::kSizes))}))
      ->capture_default_str();
}

ProgressCallback Command::Progress() const {
  if (quiet_) return {};
  auto display = std::make_shared<ProgressDisplay>(::isatty(STDERR_FILENO) == 1);
  return [display](const ProgressEvent& e) { (*display)(e); };
}

std::string Command::ConfigFile() const {
  const CLI::Option* config = app_.get_config_ptr();
  if (!config || config->count() == 0) return "";
  return config->results().back();
}

int Command::Run(int argc, char** argv, const std::function<void()>& body) {
  auto usage = [&](std::string message) {
    // Errors from the config file name it.
    const std::string file = ConfigFile();
    const size_t at = message.find(kConfigFilePlaceholder);
    if (at != std::string::npos)
      message.replace(at, std::string_view(kConfigFilePlaceholder).size(), file);
    std::cerr << "d3p " << name_ << ": " << message << "\n"
              << "Run 'd3p " << name_ << " --help' for usage.\n";
    return kExitUsage;
  };
  try {
    app_.parse(argc, argv);
  } catch (const CLI::ConfigError& e) {  // e.g. an unknown option in the config file
    std::string what = e.what();
    constexpr std::string_view kExtras = "INI was not able to parse ";
    if (what.rfind(kExtras, 0) == 0)
      what = "unknown option \"" + what.substr(kExtras.size()) + "\"";
    return usage(ConfigFile() + ": " + what);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {
      app_.exit(e);  // --help
      return kExitOk;
    }
    return usage(e.what());
  }
  // CLI11's range checks let NaN through, and infinities are never meant: every number is finite.
  for (const CLI::Option* option : app_.get_options({})) {
    if (option->get_type_name().rfind("FLOAT", 0) != 0) continue;
    for (const std::string& text : option->reduced_results()) {
      const double value = std::strtod(text.c_str(), nullptr);
      if (!std::isfinite(value))
        return usage(option->get_name() + ": must be a finite number (got " + text + ")");
    }
  }
  SetLogLevel(quiet_ ? LogLevel::kError : verbose_ ? LogLevel::kDebug : LogLevel::kInfo);
  try {
    body();
    return kExitOk;
  } catch (const CLI::Error& e) {  // option combinations the body checks
    return usage(e.what());
  } catch (const Error& e) {
    std::cerr << "d3p " << name_ << ": error: " << e.what() << "\n";
  } catch (const InternalError& e) {
    std::cerr
        << "d3p " << name_ << ": " << e.what() << "\n"
        << "This is a bug in d3p, not in the input: please report it with the command line.\n";
    return kExitInternalError;
  } catch (const std::bad_alloc&) {
    std::cerr << "d3p " << name_
              << ": error: out of memory (try smaller images or fewer threads)\n";
  } catch (const cv::Exception& e) {
    if (e.code == cv::Error::StsNoMem) {
      std::cerr << "d3p " << name_ << ": error: out of memory: " << e.err
                << " (try smaller images or fewer threads)\n";
    } else {
      std::cerr << "d3p " << name_ << ": error: OpenCV: " << e.err << " (in " << e.func << ")\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "d3p " << name_ << ": error: " << e.what() << "\n";
  }
  return kExitFailure;
}

std::vector<Camera> SessionCameras(const Session& session) {
  const std::vector<Camera> calibrated = ReadCameras(session.CamerasPath());
  std::vector<Camera> out;
  for (const std::string& name : session.cameras()) {
    const auto it = std::find_if(calibrated.begin(), calibrated.end(),
                                 [&](const Camera& c) { return c.name == name; });
    if (it == calibrated.end())
      ThrowInputError(session.CamerasPath().string(), "cameras",
                      "has no camera of the session's name", name);
    out.push_back(*it);
  }
  return out;
}

}  // namespace d3p::cli
