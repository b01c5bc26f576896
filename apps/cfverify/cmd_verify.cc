// placeholder: being written
#include "cli.h"

namespace cfverify::cli {
void RegisterVerifyCommands(CLI::App&, CliContext&) {}
}  // namespace cfverify::cli
