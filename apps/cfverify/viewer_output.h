#pragma once

// viewer.html for a verification's result directory (docs/viewer.md).
#include <filesystem>
#include <string>

#include "cfverify/plan/plan.h"
#include "cfverify/verify/scenario_problem.h"
#include "cfverify/verify/verify.h"

namespace cfverify::cli {

// Writes OUT_DIR/viewer.html (atomically) showing `result` for the scenario `l`: the revised
// graph, each state's robot configuration, and each feasible arc's witness motion.
void WriteViewer(const verify::LoadedScenario& l, const verify::VerifyResult& result,
                 const std::filesystem::path& out_dir);

// The page of an assembly plan (docs/viewer.md, "The plan view"): WriteViewer's page for
// `result` with `plan` to play (its states highlighted in the graph, its segments, the robot
// and A posed along its trajectory, the contacts of its compliant segments), titled
// "SCENARIO: assembly plan". The plan must be MakePlan's for this scenario and result. Throws
// Error(kInvalidArgument) on a plan that does not fit them.
std::string PlanViewerHtml(const verify::LoadedScenario& l, const verify::VerifyResult& result,
                           const plan::Plan& plan);

}  // namespace cfverify::cli
