// placeholder: being written
#include "cli.h"

namespace cfverify::cli {
void RegisterGenerateCommand(CLI::App&, CliContext&) {}
}  // namespace cfverify::cli
