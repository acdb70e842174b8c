// Placeholder until this group of subcommands lands; registers nothing.
#include "app/cli.h"

namespace carbench::app {

void addGateCommands(CLI::App&) {}

}  // namespace carbench::app
