#include <iostream>

#include "apps/cli.h"
#include "apps/commands.h"
#include "body/skeleton.h"

namespace d3p::cli {

int RunBodySkeleton(int argc, char** argv) {
  Command command("body skeleton", "Print the 45-DOF skeleton: joints, DOFs, motions and limits");
  bool markdown = false;
  command.app().add_flag("--markdown", markdown, "Print a markdown table (as in docs/body_model.md)");
  return command.Run(argc, argv, [&] { std::cout << DescribeSkeleton(Skeleton::Default(), markdown); });
}

}  // namespace d3p::cli
