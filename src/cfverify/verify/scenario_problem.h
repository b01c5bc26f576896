#pragma once

// A verification problem from a scenario file (docs/scenario.md): the scenario, its models and
// its contact state graph (read from its file and validated, or generated). What the commands
// verify, relax and demo, and the tests of the bundled scenarios, start from.
#include <filesystem>
#include <ostream>

#include "cfverify/graph/contact_state_graph.h"
#include "cfverify/graph/generation.h"
#include "cfverify/scenario/scenario.h"
#include "cfverify/verify/verify.h"

namespace cfverify::verify {

struct LoadedScenario {
  scenario::Scenario scenario;
  scenario::ScenarioModels models;
  graph::ContactStateGraph graph;

  Problem problem() const { return {models.held.get(), models.free.get(), &graph}; }
};

// The scenario's verification settings (mode, start, samples, seed, threads) as the request
// of Verify; the caller adds callbacks and checkpoints. Throws Error(kInvalidArgument) for an
// unknown mode.
VerifyOptions VerifyOptionsOf(const scenario::VerifySpec& spec);

// The scenario's generation settings (graph.generate's seeds; verify.seed and verify.threads)
// as the options of GenerateGraph. The scenario must say how to generate its graph.
graph::GenerationOptions GenerationOptionsOf(const scenario::Scenario& s);

// Loads the scenario (which must have a robot), builds its models and reads and validates its
// graph file, or generates the graph (progress and warnings on `log`).
LoadedScenario LoadScenarioForVerification(const std::filesystem::path& path, std::ostream& log);

}  // namespace cfverify::verify
