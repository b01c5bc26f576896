// `cfverify plan SCENARIO -o OUTDIR [--goal ID|CF] [--home Q]`: verification, then the assembly
// plan from the home posture to the goal state (docs/plan.md).
//   plan --json -> the document of plan.json (plus "output": OUTDIR)
#include <charconv>
#include <chrono>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/parse.h"
#include "cfverify/contact/contact_types.h"
#include "cfverify/plan/plan.h"
#include "cfverify/verify/scenario_problem.h"
#include "cfverify/verify/verify.h"
#include "cli.h"
#include "plan_output.h"
#include "progress.h"
#include "viewer_output.h"

namespace cfverify::cli {
namespace {

struct PlanArgs {
  std::string scenario;
  std::string out;
  std::optional<std::string> goal;
  std::optional<std::string> home;
  std::optional<std::uint64_t> seed;
  std::optional<int> threads;
};

// The scenario's plan section with the command line's overrides.
scenario::PlanSpec PlanSpecOf(const scenario::Scenario& s, const PlanArgs& args) {
  scenario::PlanSpec spec = s.plan.value_or(scenario::PlanSpec{});
  if (!s.plan) spec.where = s.file.filename().string();
  if (args.home) {
    const std::vector<double> q = ParseNumbers(*args.home, "--home");
    spec.home = Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(q.size()));
    spec.home_where.clear();
  }
  if (args.goal) {
    spec.goal_where.clear();
    spec.goal_id.reset();
    spec.goal_cf.reset();
    const std::string& g = *args.goal;
    if (!g.empty() && g.find_first_not_of("0123456789") == std::string::npos) {
      int id = 0;
      const auto [end, ec] = std::from_chars(g.data(), g.data() + g.size(), id);
      if (ec != std::errc() || end != g.data() + g.size()) {
        throw Error(ErrorCode::kInvalidArgument, StrCat("--goal: '", g, "' is too large an id"));
      }
      spec.goal_id = id;
    } else {
      try {
        spec.goal_cf = contact::ParseContactFormation(g);
      } catch (const Error& e) {
        throw Error(ErrorCode::kInvalidArgument,
                    StrCat("--goal: expected a state id or a CF: ", e.what()));
      }
    }
  }
  if (args.seed) spec.seed = *args.seed;
  return spec;
}

}  // namespace

plan::Plan PlanAndWrite(const verify::LoadedScenario& l, const verify::VerifyResult& result,
                        const plan::PlanRequest& request, const std::filesystem::path& out_dir) {
  const robot::CollisionScene scene = plan::MakePlanningScene(*l.models.held, l.models.obstacles);
  const plan::Plan p = plan::MakePlan(l.problem(), result, scene, request);
  plan::WritePlanDirectory(out_dir, p, result, {{"viewer.html", PlanViewerHtml(l, result, p)}});
  return p;
}

void RegisterPlanCommand(CLI::App& app, CliContext& ctx) {
  auto args = std::make_shared<PlanArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plan",
      "Verify a scenario, then plan the assembly from the robot's home posture to the goal "
      "state and write the plan directory (plan.json, trajectory.csv, joint_trajectory.yaml, "
      "viewer.html)");
  cmd->add_option("scenario", args->scenario, "Scenario file (YAML, docs/scenario.md)")->required();
  cmd->add_option("-o,--output", args->out, "Output folder (created if missing)")->required();
  cmd->add_option("--goal", args->goal,
                  "Goal state: a node id, or a CF as \"{face-face(f5,f8) edge-face(e2,f3)}\" "
                  "(default: the scenario's plan.goal)");
  cmd->add_option("--home", args->home,
                  "Home joint vector, comma- or space-separated (rad, m; default: the "
                  "scenario's plan.home)");
  cmd->add_option("--seed", args->seed, "Seed of the approach planner (default: plan.seed)");
  AddThreadsOption(*cmd, args->threads);
  AddJsonFlag(*cmd, ctx);
  cmd->callback([args, &ctx] {
    const auto t0 = std::chrono::steady_clock::now();
    verify::LoadedScenario l = verify::LoadScenarioForVerification(args->scenario, std::cerr);
    const scenario::PlanSpec spec = PlanSpecOf(l.scenario, *args);
    const robot::RobotModel& robot = l.models.held->held()->robot();
    const plan::PlanRequest request = plan::MakePlanRequest(spec, robot, l.graph);

    verify::VerifyOptions options = verify::VerifyOptionsOf(l.scenario.verify);
    if (args->threads) options.threads = *args->threads;
    ProgressBar bar;
    options.progress = VerifyProgress(bar);
    const verify::VerifyResult result = verify::Verify(l.problem(), options);
    bar.Finish();
    std::cerr << verify::Summary(result);

    const plan::Plan p = PlanAndWrite(l, result, request, args->out);
    std::cerr << plan::PlanSummary(p, result);
    std::cerr << "total "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
              << " s (loading included); wrote " << args->out << "\n";
    if (ctx.json) {
      nlohmann::json doc = plan::PlanToJson(p, result);
      doc["output"] = args->out;
      PrintJson(doc);
    }
  });
}

}  // namespace cfverify::cli
