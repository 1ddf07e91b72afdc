#include <iostream>

#include "apps/cli.h"
#include "apps/commands.h"
#include "core/error.h"
#include "core/session.h"

namespace d3p::cli {
namespace {

std::vector<std::string> Arguments(int argc, char** argv) {
  return std::vector<std::string>(argv + 1, argv + argc);
}

}  // namespace

int RunSessionInit(int argc, char** argv) {
  Command command("session init", "Create a session folder with its manifest");
  std::string root;
  SessionOptions options;
  CLI::App& app = command.app();
  app.add_option("folder", root, "Session folder to create")->required();
  app.add_option("--id", options.id, "Session id (default: the folder name)");
  app.add_option("--cameras", options.num_cameras, "Number of cameras, named cam0, cam1, ...")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--camera-names", options.cameras, "Explicit camera names instead of cam<k>")
      ->delimiter(',');
  app.add_option("--fps", options.frame_rate, "Frame rate (frames per second)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  return command.Run(argc, argv, [&] {
    Session session = Session::Create(root, options);
    session.RecordCommand(
        {command.name(), Arguments(argc, argv), command.EffectiveConfig(), "", ""});
    std::cout << "created session '" << session.id() << "' in " << root << " with "
              << session.cameras().size() << " cameras at " << session.frame_rate() << " fps\n";
  });
}

int RunSessionInfo(int argc, char** argv) {
  Command command("session info", "Print a session's manifest and history");
  std::string root;
  command.app().add_option("folder", root, "Session folder")->required();
  return command.Run(argc, argv, [&] {
    const Session session = Session::Open(root);
    std::cout << "session   " << session.id() << "\n"
              << "folder    " << session.root().string() << "\n"
              << "created   " << session.created() << "\n"
              << "cameras   ";
    for (const auto& c : session.cameras()) std::cout << c << " ";
    std::cout << "\nfps       " << session.frame_rate() << "\n"
              << "history   " << session.history().size() << " commands\n";
    for (const CommandRecord& r : session.history()) {
      std::cout << "  " << r.time << "  d3p " << r.command;
      for (const auto& a : r.arguments) std::cout << " " << a;
      std::cout << "\n";
    }
  });
}

int RunSessionValidate(int argc, char** argv) {
  Command command("session validate",
                  "Check a session folder: manifest, layout, cameras, keypoints");
  std::string root;
  command.app().add_option("folder", root, "Session folder")->required();
  return command.Run(argc, argv, [&] {
    const Session session = Session::Open(root);
    const SessionValidationSummary validation = session.Validate(command.Progress());
    std::cout << validation.BriefReport();
    if (!validation.ok()) {
      throw Error(root + ": session is invalid: " + std::to_string(validation.errors.size()) +
                  " errors (listed above)");
    }
  });
}

}  // namespace d3p::cli
