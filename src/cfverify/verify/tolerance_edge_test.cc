// An arc whose start lies at the edge of its CF's region, on the real parts: the AGH octagonal
// peg held by the Kuka 361 against its block (the scale scenario's models), state 31 of the
// graph 1,600 of its automatic seeds generated before the fixes below,
// {edge-face(e20,f0) edge-edge(e21,e5)}, toward state 1158, {vertex-face(v12,f0)}. The peg's edge
// e20 lies on the block's side face f0; its end vertex v12 is 10.2 um from the block's corner edge
// e5 (the tolerance is 9.85 um), and the crossing of the peg's edge e21 with e5 lies 5 um from v12
// along e21. The constraining spring pulls e21 onto e5, so one step brings v12 within the tolerance
// of e5, where the crossing rule hands the contact to the edge-face PC and the edge-edge PC is lost
// (a CF_i-compliant motion cannot start here). The start already holds CF_j's EC (v12 on f0): it is
// a relaxation configuration itself.
//
// Two joint vectors of the start, one ulp (1.4e-17 rad) apart in joint 1 (the node's pose generated
// in memory, and read back from the graph file): before the fixes, the first gave a "feasible" arc
// and the second an "infeasible" one, because a fixed step whose displacement exceeded max_step
// by a rounding error was taken for a long step and undone, again and again, until the motion
// counted as at rest.
#include <random>
#include <vector>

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

const scenario::ScenarioModels& Models() {
  return testing::BundledModels("scale/agh_8gon_auto1650.yaml");
}

// The start (two roundings of one pose: joint 1 one step of its last bit apart) and two
// configurations of CF_j, the near one a few micrometres away and one 0.09 rad away in joint 2.
const std::vector<VectorXd>& Starts() {
  static const std::vector<VectorXd> q = [] {
    const VectorXd in_memory = Q({-0.0746062881287022, 0.9793197429957747, 1.6992392958976503,
                                  -3.3504531188822635, 0.23105900633999063, 2.550590721256918});
    VectorXd from_file = in_memory;
    from_file[0] = -0.07460628812870218;
    return std::vector<VectorXd>{in_memory, from_file};
  }();
  return q;
}
const std::vector<VectorXd>& Targets() {
  static const std::vector<VectorXd> q = {
      Q({-0.07439849508995024, 0.9792527048407006, 1.6992710833227391, -3.347342451538354,
         0.23057554322264445, 2.5477994307125766}),
      Q({-0.03899084377479784, 0.8900511942792403, 1.8249767566850341, -2.8260847081565297,
         0.30029826736133763, 2.177135895090224})};
  return q;
}

const ContactFormation& CfI() {
  static const ContactFormation cf = ParseContactFormation("{edge-face(e20,f0) edge-edge(e21,e5)}");
  return cf;
}
const ContactFormation& CfJ() {
  static const ContactFormation cf = ParseContactFormation("{vertex-face(v12,f0)}");
  return cf;
}

// The relaxation configuration CF_j asks for: v12 on f0, still in CF_i.
control::RelaxationConfigurationReached RelaxationEnd() {
  return {{{contact::EcType::kVertexFace, CfJ().pcs[0].a, CfJ().pcs[0].b}}, CfI()};
}

contact::ContactResult ContactsAt(const ControllerModel& m, const VectorXd& q) {
  robot::RobotWorkspace rws(m.held()->robot());
  return contact::DetectContacts(m.a(), m.b(), m.held()->PoseOfA(rws, q), m.X_WB(),
                                 {m.params().contact_tolerance, false});
}

TEST(ToleranceEdge, TheStartIsInCfiAndHoldsCfjsEc) {
  const ControllerModel& m = *Models().held;
  for (const VectorXd& q : Starts()) {
    const contact::ContactResult c = ContactsAt(m, q);
    EXPECT_EQ(c.cf, CfI());
    EXPECT_FALSE(c.penetrating);
    EXPECT_TRUE(control::HoldsRequiredEcs(c, RelaxationEnd()));
  }
  for (const VectorXd& q : Targets()) EXPECT_EQ(ContactsAt(m, q).cf, CfJ());
}

// Phase 1 alone (a held A takes fixed steps only): the contact is lost at the first step, from
// either rounding and toward either target, and the motion ends there; it neither repeats the
// step nor comes to rest.
TEST(ToleranceEdge, AFixedStepIsNeverUndone) {
  const ControllerModel& m = *Models().held;
  ControllerWorkspace ws(m);
  robot::RobotWorkspace rws(m.held()->robot());
  for (const VectorXd& q_start : Starts()) {
    for (const VectorXd& q_target : Targets()) {
      control::MotionTask task;
      task.phase = 1;
      task.constraining = CfI();
      const Pose X_goal = m.held()->PoseOfA(rws, q_target);
      ContactFormation at_goal;
      task.goal_points = control::GoalEcPoints(m, X_goal, &at_goal);
      ASSERT_EQ(at_goal, CfJ());
      task.end = RelaxationEnd();
      control::MotionState state;
      state.q = q_start;
      state.X_WA = m.held()->PoseOfA(rws, q_start);
      std::mt19937_64 rng(1);
      std::vector<control::TrajectoryPoint> trajectory;
      const control::MotionResult r = control::RunMotion(m, ws, task, state, rng, &trajectory);
      EXPECT_EQ(r.status, MotionStatus::kLostContact) << r.message;
      EXPECT_EQ(r.steps, 1);
      EXPECT_EQ(trajectory.size(), 2u) << "the start and the state where the contact is lost";
    }
  }
}

// The relaxation arc check's motion: phase 1 fails, and phase 2 runs from the start (here a
// relaxation configuration). Both roundings and both targets give a witness that starts at the
// start, ends in CF_j and replays.
TEST(ToleranceEdge, PhaseTwoRunsFromAStartThatRelaxes) {
  const ControllerModel& m = *Models().held;
  ControllerWorkspace ws(m);
  for (const VectorXd& q_start : Starts()) {
    for (const VectorXd& q_target : Targets()) {
      control::RelaxationRequest req;
      req.from = CfI();
      req.to = CfJ();
      req.q_start = q_start;
      req.q_goal = q_target;
      req.end = control::RelaxationEnd::kInCfj;
      std::mt19937_64 rng(1);
      const control::RelaxationResult r = control::RunRelaxation(m, ws, req, rng);
      ASSERT_TRUE(r.ok()) << r.message;
      EXPECT_EQ(r.steps[0], 0);
      EXPECT_GT(r.steps[1], 0);
      ASSERT_GE(r.trajectory.size(), 2u);
      EXPECT_EQ(r.trajectory.front().q, q_start);
      EXPECT_EQ(r.trajectory.front().phase, 1);
      EXPECT_EQ(r.trajectory.back().cf, CfJ());
      EXPECT_EQ(r.final_cf, CfJ());
      EXPECT_EQ(static_cast<int>(r.trajectory.size()), r.steps[1] + 2);
      EXPECT_TRUE(testing::Replays(m, testing::RowsOf(r.trajectory),
                                   testing::RelaxationCfs(m, CfI(), CfJ())));
    }
  }
}

}  // namespace
}  // namespace cfverify::verify
