#pragma once

#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json_fwd.hpp>

namespace cfverify::cli {

// State shared by the subcommands of one invocation.
struct CliContext {
  bool json = false;  // --json: one JSON document on stdout, errors as {"error": {...}}
  int exit_code = 0;  // set by a command that finished without an exception but failed
};

// Adds the `--json` flag every command takes.
void AddJsonFlag(CLI::App& command, CliContext& ctx);

// Adds `--threads N`, the thread count of every command that runs in parallel: N >= 0, 0 for
// every core; unset, the scenario's verify.threads applies.
void AddThreadsOption(CLI::App& command, std::optional<int>& threads);

// Prints `doc` on stdout as one JSON document (indented, full precision).
void PrintJson(const nlohmann::json& doc);

// Each file cmd_*.cc registers its subcommands here.
void RegisterMeshCommand(CLI::App& app, CliContext& ctx);
void RegisterContactsCommand(CLI::App& app, CliContext& ctx);
void RegisterDemoCommand(CLI::App& app, CliContext& ctx);
void RegisterRobotCommands(CLI::App& app, CliContext& ctx);
void RegisterGraphCommand(CLI::App& app, CliContext& ctx);     // graph
void RegisterGenerateCommand(CLI::App& app, CliContext& ctx);  // generate
void RegisterVerifyCommands(CLI::App& app, CliContext& ctx);   // verify, relax
void RegisterPlanCommand(CLI::App& app, CliContext& ctx);      // plan

}  // namespace cfverify::cli
