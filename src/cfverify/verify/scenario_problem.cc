#include "cfverify/verify/scenario_problem.h"

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/graph/generation.h"

namespace cfverify::verify {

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
    const scenario::GenerateSpec& spec = *l.scenario.graph.generate;
    graph::GenerationOptions options;
    options.seeds_X_BA = spec.seeds_X_BA;
    options.auto_seeds = spec.auto_seeds;
    options.seed = l.scenario.verify.seed;
    options.threads = l.scenario.verify.threads;
    log << "generating the contact state graph...\n";
    l.graph = graph::GenerateGraph(*l.models.free, options);
  }
  return l;
}

}  // namespace cfverify::verify
