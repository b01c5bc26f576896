#pragma once

// A verification problem from a scenario file (docs/scenario.md): the scenario, its models and
// its contact state graph (read from its file and validated, or generated). What the commands
// verify, relax and demo, and the tests of the bundled scenarios, start from.
#include <filesystem>
#include <ostream>

#include "cfverify/graph/contact_state_graph.h"
#include "cfverify/scenario/scenario.h"
#include "cfverify/verify/verify.h"

namespace cfverify::verify {

struct LoadedScenario {
  scenario::Scenario scenario;
  scenario::ScenarioModels models;
  graph::ContactStateGraph graph;

  Problem problem() const { return {models.held.get(), models.free.get(), &graph}; }
};

// Loads the scenario (which must have a robot), builds its models and reads and validates its
// graph file, or generates the graph (progress and warnings on `log`).
LoadedScenario LoadScenarioForVerification(const std::filesystem::path& path, std::ostream& log);

}  // namespace cfverify::verify
