#pragma once

// The models of a bundled scenario, for the tests that run motions on its real parts: built once
// per test process and scenario, shared by the tests of one binary.

#include <map>
#include <string>

#include "cfverify/common/data_dir.h"
#include "cfverify/scenario/scenario.h"

namespace cfverify::verify::testing {

// The models of data/scenarios/<relative> (for example "cube_in_corner.yaml").
inline const scenario::ScenarioModels& BundledModels(const std::string& relative) {
  static std::map<std::string, scenario::ScenarioModels> models;
  auto it = models.find(relative);
  if (it == models.end()) {
    it = models
             .emplace(relative, scenario::BuildScenarioModels(scenario::LoadScenario(
                                    RepositoryDataDir() / "scenarios" / relative)))
             .first;
  }
  return it->second;
}

}  // namespace cfverify::verify::testing
