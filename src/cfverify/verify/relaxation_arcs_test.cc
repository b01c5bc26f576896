// Relaxation arcs of generated graphs whose verdicts were false "infeasible", on the real parts
// (RelaxationArcs.* of docs/control.md's examples):
//
// - the scale scenario (the AGH octagonal peg held by the Kuka 361 over its block; graph of
//   agh_8gon_auto1650.yaml), state 1459, {edge-face(e2,f3)}, toward 1636, {edge-edge(e2,e24)}.
//   The peg's bottom edge e2 lies on the block's top face f3 from its end vertex v0 to the
//   hole's rim e24, 4.2 mm away, and the relaxation lifts v0 off f3 by turning the peg about the
//   rim. v0 separates at about a twelfth of the speed of the peg's far corners, 1 um per 100
//   steps near the end, and the corners' speed sits at the stall threshold (5 % of the largest
//   step): the instantaneous relaxation is moving on, not at rest. Counted by A's speed alone it
//   was a local minimum 1,900 steps into phase 2 with v0 1.1 um short of the break distance.
// - the same graph, state 615, {vertex-face(v0,f3) edge-edge(e2,e34)}, toward 1536,
//   {edge-edge(e2,e34)}: e2 crosses f3's edge e34 11 um from v0, which rests on f3. Phase 1 loses
//   v0's contact at once, and phase 2 from the start lays e2 on f3, with or without the
//   unintended springs; the answer says all three (this one stays infeasible).
// - the demo's corner (a 10 cm cube held by the Kuka 361 in the corner of corner_block.obj),
//   state 133, {edge-face(e4,f5) edge-face(e7,f6) face-face(f0,f7)}, toward 38,
//   {vertex-face(v1,f5) edge-face(e1,f7)}: the cube leans on the wall f7 with its face and on
//   the floor f5 and the wall f6 with two edges. Phase 1 meets the wall f6; phase 2 from the
//   start, tipping the cube onto one vertex, lays its edge e3 on the floor. With the unintended
//   springs (as the generation relaxes) the floor holds e3 off and the cube reaches CF_j.
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "cfverify/common/data_dir.h"
#include "cfverify/contact/contact_types.h"
#include "cfverify/control/controller.h"
#include "cfverify/control/relaxation.h"
#include "cfverify/robot/test_util.h"
#include "cfverify/scenario/scenario.h"
#include "cfverify/verify/replay_testing.h"
#include "cfverify/verify/scenario_testing.h"

namespace cfverify::verify {
namespace {

using contact::ContactFormation;
using contact::ParseContactFormation;
using control::ControllerModel;
using control::ControllerWorkspace;
using control::MotionStatus;
using Eigen::VectorXd;

using robot::testing::Q;

const ControllerModel& ScaleModel() {
  return *testing::BundledModels("scale/agh_8gon_auto1650.yaml").held;
}
const ControllerModel& CornerModel() { return *testing::BundledModels("cube_in_corner.yaml").held; }

control::RelaxationRequest Request(const std::string& from, const std::string& to,
                                   const VectorXd& q_start, const VectorXd& q_goal) {
  control::RelaxationRequest req;
  req.from = ParseContactFormation(from);
  req.to = ParseContactFormation(to);
  req.q_start = q_start;
  req.q_goal = q_goal;
  req.end = control::RelaxationEnd::kInCfj;  // the arc check's relaxation
  return req;
}

// The arc check's relaxation of `req` on model m, seed 1.
control::RelaxationResult Relax(const ControllerModel& m, const control::RelaxationRequest& req) {
  ControllerWorkspace ws(m);
  std::mt19937_64 rng(1);
  return control::RunRelaxation(m, ws, req, rng);
}

// v0's height over the block's top face f3, from forward kinematics.
double V0AboveF3(const ControllerModel& m, const VectorXd& q) {
  robot::RobotWorkspace rws(m.held()->robot());
  const Pose X_BA = m.X_WB().inverse() * m.held()->PoseOfA(rws, q);
  const auto& f3 = m.b().poly().faces()[3];
  return f3.normal_P.dot(X_BA * m.a().poly().vertices()[0].p_P) - f3.offset;
}

TEST(RelaxationArcs, ARelaxationECSeparatingSlowlyIsNotAtRest) {
  const ControllerModel& m = ScaleModel();
  const control::RelaxationRequest req =
      Request("{edge-face(e2,f3)}", "{edge-edge(e2,e24)}",
              Q({-0.12152794765982383, 0.9511344624994371, 1.515830282875155, -3.1366315347478455,
                 -0.6756480264599914, 0.48376890679626167}),
              Q({-0.12202306656328893, 0.9524917607548535, 1.513036902557387, -3.133156390412862,
                 -0.6835707120580715, 0.4805983712550822}));
  const double tol = m.params().contact_tolerance;
  ASSERT_LT(V0AboveF3(m, req.q_start), tol) << "v0 starts on f3";
  const control::RelaxationResult r = Relax(m, req);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.final_cf, req.to);
  // Phase 2 runs past the old stall (1,900 steps) to v0 beyond the break distance.
  EXPECT_GT(r.steps[1], 1900);
  EXPECT_LT(r.steps[1], m.params().max_relaxation_steps);
  EXPECT_GE(V0AboveF3(m, r.q_final), m.params().break_distance);
  EXPECT_FALSE(r.phase2_unintended_springs);  // the paper's relaxation did it
  EXPECT_TRUE(testing::Replays(m, testing::RowsOf(r.trajectory),
                               testing::RelaxationCfs(m, req.from, req.to)));
}

TEST(RelaxationArcs, APhaseOneFailureSaysWhyEveryPhaseTwoFromTheStartFailedToo) {
  const ControllerModel& m = ScaleModel();
  const control::RelaxationRequest req =
      Request("{vertex-face(v0,f3) edge-edge(e2,e34)}", "{edge-edge(e2,e34)}",
              Q({-0.20225600823233478, 0.9274825379286464, 1.6571511526160032, -1.1859859420149745,
                 -0.1101900991893878, 1.0139283700172637}),
              Q({-0.2023103245214901, 0.9274704091270959, 1.6571639877250253, -1.1870355140102264,
                 -0.1105338709682604, 1.0150066211354136}));
  const control::RelaxationResult r = Relax(m, req);
  ASSERT_EQ(r.status, MotionStatus::kLostContact) << r.message;
  EXPECT_EQ(r.failed_phase, 1);
  EXPECT_EQ(r.message,
            "phase 1: lost the contact {vertex-face(v0,f3)} that the motion must keep; from the "
            "start instead, phase 2: unwanted contact {edge-face(e2,f3)} (allowed: the closure "
            "of {vertex-face(v0,f3) edge-edge(e2,e34)}); with unintended springs, phase 2: "
            "unwanted contact {edge-face(e2,f3)} (allowed: the closure of {vertex-face(v0,f3) "
            "edge-edge(e2,e34)})");
}

TEST(RelaxationArcs, AnEdgeThePlainRelaxationLaysOnTheFloorIsHeldOffOnTheSecondTry) {
  const ControllerModel& m = CornerModel();
  const control::RelaxationRequest req =
      Request("{edge-face(e4,f5) edge-face(e7,f6) face-face(f0,f7)}",
              "{vertex-face(v1,f5) edge-face(e1,f7)}",
              Q({-0.11708676935868417, 1.0766176158118135, 1.3280480683003986,
                 -7.55988630962682e-05, 0.737359088932919, -0.11703079656670308}),
              Q({-0.11681711220086194, 1.0766241014339668, 1.327940053784976,
                 -0.0012977250656111459, 0.7373642191230584, -0.11585651289381428}));
  const control::RelaxationResult r = Relax(m, req);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.final_cf, req.to);
  // Phase 1 failed and left no step; the witness is the start, then phase 2 from it.
  EXPECT_EQ(r.steps[0], 0);
  EXPECT_GT(r.steps[1], 0);
  EXPECT_EQ(r.trajectory.front().q, req.q_start);
  EXPECT_EQ(static_cast<int>(r.trajectory.size()), r.steps[1] + 2);
  EXPECT_TRUE(r.phase2_unintended_springs);  // the second try did it
  EXPECT_TRUE(testing::Replays(m, testing::RowsOf(r.trajectory),
                               testing::RelaxationCfs(m, req.from, req.to)));
}

}  // namespace
}  // namespace cfverify::verify
