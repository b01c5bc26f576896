#pragma once

// viewer.html for a verification's result directory (docs/viewer.md).
#include <filesystem>

#include "cfverify/verify/scenario_problem.h"
#include "cfverify/verify/verify.h"

namespace cfverify::cli {

// Writes OUT_DIR/viewer.html (atomically) showing `result` for the scenario `l`: the revised
// graph, each state's robot configuration, and each feasible arc's witness motion.
void WriteViewer(const verify::LoadedScenario& l, const verify::VerifyResult& result,
                 const std::filesystem::path& out_dir);

}  // namespace cfverify::cli
