// cfverify demo [-o OUTDIR]: runs the bundled scenarios end to end with no other argument:
// for each, the contact state graph is read (or generated), every node and arc is verified for
// the Kuka 361 holding A, and the result directory is written to OUTDIR/NAME
// (docs/verification.md); a scenario with a plan section gets its assembly plan in
// OUTDIR/NAME/plan (docs/plan.md). Says where its output is.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cfverify/common/data_dir.h"
#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/plan/plan.h"
#include "cfverify/verify/scenario_problem.h"
#include "cfverify/verify/verify.h"
#include "cli.h"
#include "plan_output.h"
#include "progress.h"
#include "viewer_output.h"

namespace cfverify::cli {
namespace {

namespace fs = std::filesystem;

// The bundled scenarios the demo runs, in order (data/scenarios/NAME.yaml).
struct DemoScenario {
  const char* name;
  const char* what;
};
constexpr DemoScenario kDemoScenarios[] = {
    {"peg_in_hole", "the AGH square peg held by the Kuka 361, its block on a table"},
    {"cube_in_corner", "a cube held by the Kuka 361 in a corner, a plate blocking some states"},
};

struct Counts {
  int nodes = 0, feasible_nodes = 0, arcs = 0, feasible_arcs = 0, infeasible_arcs = 0;
};

Counts Count(const verify::VerifyResult& r) {
  Counts c;
  c.nodes = static_cast<int>(r.nodes.size());
  for (const auto& n : r.nodes) c.feasible_nodes += n.feasible;
  c.arcs = static_cast<int>(r.arcs.size());
  for (const auto& a : r.arcs) {
    c.feasible_arcs += a.status == verify::ArcStatus::kFeasible;
    c.infeasible_arcs += a.status == verify::ArcStatus::kInfeasible;
  }
  return c;
}

}  // namespace

void RegisterDemoCommand(CLI::App& app, CliContext& ctx) {
  auto out_dir = std::make_shared<std::string>("cfverify-demo");
  auto threads = std::make_shared<std::optional<int>>();
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "Verify the bundled scenarios end to end (Kuka 361 with the AGH peg and its block; a cube "
      "in a corner) and write their result directories");
  cmd->add_option("-o,--output", *out_dir, "Output folder (created if missing)");
  AddThreadsOption(*cmd, *threads);
  AddJsonFlag(*cmd, ctx);
  cmd->callback([out_dir, threads, &ctx] {
    const auto t0 = std::chrono::steady_clock::now();
    std::ostream& log = ctx.json ? std::cerr : std::cout;
    log << "cfverify demo: verifying the bundled scenarios ("
        << (RepositoryDataDir() / "scenarios").string() << ") for the Kuka 361\n";
    nlohmann::json doc = {{"output", *out_dir}, {"scenarios", nlohmann::json::array()}};
    for (const DemoScenario& s : kDemoScenarios) {
      const fs::path file = RepositoryDataDir() / "scenarios" / (std::string(s.name) + ".yaml");
      const fs::path out = fs::path(*out_dir) / s.name;
      log << "\n" << s.name << ": " << s.what << "\n";
      verify::LoadedScenario l = verify::LoadScenarioForVerification(file, log);
      verify::VerifyOptions options = verify::VerifyOptionsOf(l.scenario.verify);
      options.threads = threads->value_or(options.threads);
      ProgressBar bar;
      options.progress = VerifyProgress(bar);
      const verify::VerifyResult result = verify::Verify(l.problem(), options);
      bar.Finish();
      for (const std::string& w : verify::WriteResultDirectory(out, l.graph, result)) {
        log << "  warning: " << w << "\n";
      }
      WriteViewer(l, result, out);
      const Counts c = Count(result);
      log << "  " << c.feasible_nodes << " of " << c.nodes << " states feasible, "
          << c.feasible_arcs << " of " << c.arcs << " transitions feasible (" << c.infeasible_arcs
          << " infeasible), reachable from state "
          << (result.start ? std::to_string(*result.start) : std::string("(none)")) << ": "
          << result.reachable_nodes.size() << " states, " << result.reachable_arcs.size()
          << " transitions\n";
      // The first few infeasible states and transitions (the rest are in result.json).
      constexpr int kShown = 5;
      int shown = 0, hidden = 0;
      for (const auto& n : result.nodes) {
        if (n.feasible) continue;
        if (shown++ < kShown) {
          log << "  state " << n.id << " infeasible: " << n.message << "\n";
        } else {
          ++hidden;
        }
      }
      shown = 0;
      for (const auto& a : result.arcs) {
        if (a.status != verify::ArcStatus::kInfeasible ||
            a.reason == verify::ArcReason::kInfeasibleNode) {
          continue;
        }
        if (shown++ < kShown) {
          log << "  transition " << a.from << " -> " << a.to << " infeasible: " << a.message
              << "\n";
        } else {
          ++hidden;
        }
      }
      if (hidden > 0) log << "  ... and " << hidden << " more (result.json)\n";
      log << "  wrote " << (out / "result.json").string() << ", " << (out / "graph.svg").string()
          << ", " << c.feasible_arcs << " witness motions in " << (out / "arcs").string()
          << "\n  open " << (out / "viewer.html").string() << " in a browser to see them\n";
      // The assembly plan, for a scenario that says what to plan (docs/plan.md).
      nlohmann::json plan_doc;
      if (l.scenario.plan) {
        const fs::path plan_out = out / "plan";
        const plan::Plan p = PlanAndWrite(
            l, result, plan::MakePlanRequest(*l.scenario.plan, *l.models.robot, l.graph), plan_out);
        log << "  plan: home";
        for (const int i : p.states) log << " -> " << result.nodes[i].id;
        log << " (the goal " << result.nodes[p.goal].cf.ToString() << "), " << p.segments.size()
            << " segments, " << p.duration << " s\n  wrote "
            << (plan_out / "trajectory.csv").string() << "; open "
            << (plan_out / "viewer.html").string() << " to play it\n";
        plan_doc = {{"output", plan_out.string()},
                    {"goal", result.nodes[p.goal].id},
                    {"segments", p.segments.size()},
                    {"duration", p.duration}};
      }
      doc["scenarios"].push_back({{"name", s.name},
                                  {"plan", plan_doc},
                                  {"output", out.string()},
                                  {"nodes", c.nodes},
                                  {"feasible_nodes", c.feasible_nodes},
                                  {"arcs", c.arcs},
                                  {"feasible_arcs", c.feasible_arcs},
                                  {"infeasible_arcs", c.infeasible_arcs},
                                  {"reachable_nodes", result.reachable_nodes.size()},
                                  {"reachable_arcs", result.reachable_arcs.size()}});
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    log << "\ndone in " << seconds << " s; output in " << *out_dir << "\n";
    if (ctx.json) PrintJson(doc);
  });
}

}  // namespace cfverify::cli
