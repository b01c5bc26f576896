// placeholder: being written
#include "cli.h"

namespace cfverify::cli {
void RegisterGraphCommand(CLI::App&, CliContext&) {}
}  // namespace cfverify::cli
