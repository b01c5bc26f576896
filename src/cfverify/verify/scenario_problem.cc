#include "cfverify/verify/scenario_problem.h"

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/graph/generation.h"

namespace cfverify::verify {

VerifyOptions VerifyOptionsOf(const scenario::VerifySpec& spec) {
  VerifyOptions o;
  o.mode = ParseMode(spec.mode);
  o.arc_check = ParseArcCheck(spec.arc_check);
  o.configurations = spec.configurations;
  o.arc_attempts = spec.arc_attempts;
  o.free_clearance = spec.free_clearance;
  o.start = spec.start;
  o.samples = spec.samples;
  o.seed = spec.seed;
  o.threads = spec.threads;
  return o;
}

graph::GenerationOptions GenerationOptionsOf(const scenario::Scenario& s) {
  graph::GenerationOptions o;
  o.seeds_X_BA = s.graph.generate->seeds_X_BA;
  o.auto_seeds = s.graph.generate->auto_seeds;
  o.seed = s.verify.seed;
  o.threads = s.verify.threads;
  return o;
}

LoadedScenario LoadScenarioForVerification(const std::filesystem::path& path, std::ostream& log) {
  LoadedScenario l;
  l.scenario = scenario::LoadScenario(path);
  if (!l.scenario.robot) {
    throw Error(ErrorCode::kInvalidScenario,
                StrCat(l.scenario.file.string(),
                       ": verification needs a robot: the scenario has no 'robot' section"));
  }
  l.models = scenario::BuildScenarioModels(l.scenario);
  if (l.scenario.graph.file) {
    l.graph = graph::LoadGraphFile(*l.scenario.graph.file);
    graph::GraphValidationOptions options;
    options.tolerance = l.models.held->params().contact_tolerance;
    const graph::GraphValidationReport report =
        graph::ValidateGraph(l.graph, *l.models.a, *l.models.b, options);
    for (const std::string& w : report.warnings) log << "warning: " << w << "\n";
  } else {
    log << "generating the contact state graph...\n";
    l.graph = graph::GenerateGraph(*l.models.free, GenerationOptionsOf(l.scenario));
  }
  return l;
}

}  // namespace cfverify::verify
