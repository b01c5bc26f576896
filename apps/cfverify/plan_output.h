#pragma once

// The plan directory of a verified scenario, as `cfverify plan` and `cfverify demo` write it.
#include <filesystem>

#include "cfverify/plan/plan.h"
#include "cfverify/verify/scenario_problem.h"
#include "cfverify/verify/verify.h"

namespace cfverify::cli {

// Plans from `result` (plan::MakePlan on the scenario's planning scene) and writes OUT_DIR with
// plan.json, trajectory.csv, joint_trajectory.yaml and viewer.html (plan::WritePlanDirectory).
// Throws what they throw.
plan::Plan PlanAndWrite(const verify::LoadedScenario& l, const verify::VerifyResult& result,
                        const plan::PlanRequest& request, const std::filesystem::path& out_dir);

}  // namespace cfverify::cli
