// The cfverify command line: parses the subcommand, runs it, and is the only place where
// errors become exit codes and JSON error documents (docs/errors.md).
#include <cstring>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cli.h"

namespace cfverify::cli {

void AddJsonFlag(CLI::App& command, CliContext& ctx) {
  command.add_flag("--json", ctx.json, "Print one JSON document on stdout");
}

void AddThreadsOption(CLI::App& command, std::optional<int>& threads) {
  command.add_option("--threads", threads, "Threads, 0 = every core (default: the scenario's)")
      ->check(CLI::NonNegativeNumber);
}

void PrintJson(const nlohmann::json& doc) { std::cout << doc.dump(2) << std::endl; }

namespace {

int ReportError(bool json, std::string_view code, const std::string& message, int exit_code) {
  if (json) {
    nlohmann::json doc = {{"error", {{"code", code}, {"message", message}}}};
    std::cerr << doc.dump() << std::endl;
  } else {
    std::cerr << "cfverify: error: " << message << std::endl;
  }
  return exit_code;
}

}  // namespace
}  // namespace cfverify::cli

int main(int argc, char** argv) {
  using namespace cfverify;
  CLI::App app{
      "cfverify: which contact states between a part A held by a manipulator and a fixed part B "
      "are reachable, and which transitions the manipulator can perform."};
  app.require_subcommand(1);
  cli::CliContext ctx;
  cli::RegisterMeshCommand(app, ctx);
  cli::RegisterContactsCommand(app, ctx);
  cli::RegisterDemoCommand(app, ctx);
  cli::RegisterRobotCommands(app, ctx);
  cli::RegisterGraphCommand(app, ctx);
  cli::RegisterGenerateCommand(app, ctx);
  cli::RegisterVerifyCommands(app, ctx);
  cli::RegisterPlanCommand(app, ctx);

  // --json is known before parsing, so that even usage errors come out as JSON.
  bool json = false;
  for (int i = 1; i < argc; ++i) json = json || std::strcmp(argv[i], "--json") == 0;
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (!json) return app.exit(e);
    return cli::ReportError(true, "usage", e.what(), 2);
  } catch (const Error& e) {
    return cli::ReportError(json, ErrorCodeName(e.code()), e.what(), ErrorExitCode(e.code()));
  } catch (const std::exception& e) {
    return cli::ReportError(json, "internal", e.what(), ErrorExitCode(ErrorCode::kInternal));
  }
  return ctx.exit_code;
}
