#include "cfverify/control/relaxation.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cfverify/common/error.h"
#include "cfverify/control/test_cases.h"
#include "cfverify/control/test_util.h"
#include "cfverify/robot/kinematics.h"

namespace cfverify::control {
namespace {

using contact::ContactFormation;
using contact::ContactGeometry;
using contact::ElementRef;
using contact::PcType;
using contact::PrincipalContact;
using Eigen::Vector3d;
using testing::At;
using testing::BoxPart;
using testing::EdgeBetween;
using testing::FaceWithNormal;
using testing::PoseDistance;
using testing::RotatedAbout;

using namespace testing;  // the scenes and cases of test_cases.h

ContactFormation Detect(const ControllerModel& m, const Pose& X_WA) {
  return contact::DetectContacts(m.a(), m.b(), X_WA, m.X_WB(),
                                 {m.params().contact_tolerance, false})
      .cf;
}

int StepsOfPhase(const RelaxationResult& r, int phase) { return r.steps[phase - 1]; }

// What every successful relaxation must show: success, the intended CF at the end (the CF that
// DetectContacts reports at the hand-built target), the phases in order, the target reached.
void ExpectRelaxedTo(const ControllerModel& m, const RelaxationResult& r,
                     const ContactFormation& cf_j, const std::optional<Pose>& goal) {
  std::printf("[ relaxation ] steps per phase %d / %d / %d, escapes %d, final %s\n", r.steps[0],
              r.steps[1], r.steps[2], r.escapes, r.final_cf.ToString().c_str());
  ASSERT_TRUE(r.ok()) << MotionStatusName(r.status) << " in phase " << r.failed_phase << ": "
                      << r.message;
  EXPECT_EQ(r.final_cf, cf_j) << r.final_cf.ToString();
  ASSERT_FALSE(r.trajectory.empty());
  EXPECT_EQ(r.trajectory.back().cf, cf_j);
  for (size_t i = 1; i < r.trajectory.size(); ++i) {
    ASSERT_LE(r.trajectory[i - 1].phase, r.trajectory[i].phase);
  }
  if (goal) {
    EXPECT_LT(PoseDistance(m, r.X_WA_final, *goal), 2 * m.params().goal_tolerance);
  }
  // The instantaneous relaxation is short: A moves about the break distance.
  EXPECT_GT(StepsOfPhase(r, 2), 0);
  EXPECT_LT(StepsOfPhase(r, 2), m.params().max_relaxation_steps);
}

// For a held A: every recorded pose is the forward kinematics of its joint vector, within the
// limits: A only ever moved as the robot moved it.
void ExpectPosesFollowTheArm(const ControllerModel& m, const RelaxationResult& r) {
  robot::RobotWorkspace ws(m.held()->robot());
  for (size_t i = 0; i < r.trajectory.size(); i += 25) {
    const auto& p = r.trajectory[i];
    ASSERT_EQ(p.q.size(), 6);
    ASSERT_TRUE(m.held()->robot().IsWithinLimits(p.q));
    ASSERT_LT((m.held()->PoseOfA(ws, p.q).matrix() - p.X_WA.matrix()).norm(), 1e-12)
        << "point " << i;
  }
  // The step limit holds through the arm too (to first order: the joints integrate the
  // linearised motion, so allow a sliver).
  for (size_t i = 1; i < r.trajectory.size(); ++i) {
    ASSERT_LE(PoseDistance(m, r.trajectory[i - 1].X_WA, r.trajectory[i].X_WA), 1.01 * m.max_step())
        << "step " << i;
  }
}

// Every case's CFs are what DetectContacts reports at its hand-built poses.
void ExpectCaseIsConsistent(const ControllerModel& m, const Case& c) {
  ASSERT_EQ(Detect(m, c.start), c.from) << Detect(m, c.start).ToString();
  ASSERT_EQ(Detect(m, c.goal), c.to) << Detect(m, c.goal).ToString();
}

RelaxationResult RunFree(const ControllerModel& m, const Case& c, bool with_goal = true,
                         std::uint64_t seed = 1) {
  ControllerWorkspace ws(m);
  RelaxationRequest req;
  req.from = c.from;
  req.to = c.to;
  req.X_WA_start = c.start;
  if (with_goal) req.X_WA_goal = c.goal;
  std::mt19937_64 rng(seed);
  return RunRelaxation(m, ws, req, rng);
}

RelaxationResult RunHeld(const ControllerModel& m, const Case& c, bool with_goal = true) {
  ControllerWorkspace ws(m);
  RelaxationRequest req;
  req.from = c.from;
  req.to = c.to;
  req.q_start =
      testing::SolveHeld(m.held()->robot(), c.start, m.held()->X_tip_A(), testing::KukaReference());
  if (with_goal) req.X_WA_goal = c.goal;
  std::mt19937_64 rng(1);
  return RunRelaxation(m, ws, req, rng);
}

// ---- Free A ----

TEST(FreeRelaxation, FaceFaceToEdgeFace) {
  const ControllerModel m = Free(Table());
  const Case c = FaceFaceToEdgeFace(m, At({0, 0, 0.1}));
  ExpectCaseIsConsistent(m, c);
  const RelaxationResult r = RunFree(m, c);
  ExpectRelaxedTo(m, r, c.to, c.goal);
  // C_i already holds both ECs the edge-face CF needs (the edge's ends on the table).
  EXPECT_EQ(StepsOfPhase(r, 1), 0);
  EXPECT_GT(StepsOfPhase(r, 3), 0);
}

TEST(FreeRelaxation, EdgeFaceToVertexFace) {
  const ControllerModel m = Free(Table());
  const Case c = EdgeFaceToVertexFace(m, At({0, 0, 0.1}));
  ExpectCaseIsConsistent(m, c);
  ExpectRelaxedTo(m, RunFree(m, c), c.to, c.goal);
}

TEST(FreeRelaxation, CornerFromThreeFaceFaceToTwo) {
  const ControllerModel m = Free(Corner(Vector3d::Zero()));
  const Case c = CornerThreeToTwo(m);
  ExpectCaseIsConsistent(m, c);
  const RelaxationResult r = RunFree(m, c);
  ExpectRelaxedTo(m, r, c.to, c.goal);
}

// The corner case left with the floor's face-face only: both walls' contacts break. The cube
// is turned 0.1 mrad about x and 0.03 mrad about z through the corner, as a settled seed rests
// (its faces still within the tolerance of all three): its bottom edges then cross the corner
// lines where the floor meets the walls, and each wall's face-face contact has edge-edge ECs
// there (along the wall's normal) whose elements lie in the closure of the floor's PC. They
// must not hold the cube on the floor: constraining springs along the walls' normals would hold
// it against the walls it has to leave, and it would pivot about them instead (a local
// minimum).
Case CornerToTheFloorOnly(const ControllerModel& m, const Eigen::Matrix3d& R) {
  Case c = CornerThreeToTwo(m, R);
  const Pose turn =
      At(Vector3d::Zero(), (Eigen::AngleAxisd(3e-5, kZ) * Eigen::AngleAxisd(1e-4, kX)).matrix());
  c.start = m.X_WB() * turn * m.X_WB().inverse() * c.start;
  const Vector3d origin = m.X_WB().translation();
  const ElementRef floor = FaceWithNormal(m.b(), m.X_WB(), kZ, &origin);
  const ContactFormation from = c.from;
  c.to = ContactFormation{};
  for (const PrincipalContact& pc : from.pcs) {
    if (pc.b == floor) c.to.pcs.push_back(pc);
  }
  return c;
}

TEST(FreeRelaxation, CornerFromThreeFaceFaceToTheFloorOnly) {
  const ControllerModel m = Free(Corner(Vector3d::Zero()));
  const Case c = CornerToTheFloorOnly(m, Eigen::Matrix3d::Identity());
  ASSERT_EQ(c.to.pcs.size(), 1u);
  ASSERT_EQ(Detect(m, c.start), c.from) << Detect(m, c.start).ToString();
  const RelaxationResult r = RunFree(m, c, /*with_goal=*/false);
  ExpectRelaxedTo(m, r, c.to, std::nullopt);
  // Off both walls: A moved along +x and +y, and stayed on the floor.
  const Vector3d moved = r.X_WA_final.translation() - c.start.translation();
  std::printf("[ corner ] moved (%.3g, %.3g, %.3g) um\n", 1e6 * moved.x(), 1e6 * moved.y(),
              1e6 * moved.z());
  EXPECT_GT(moved.x(), m.params().break_distance);
  EXPECT_GT(moved.y(), m.params().break_distance);
  EXPECT_LT(std::abs(moved.z()), m.params().contact_tolerance);
}

// The paper's Fig. 6: from face-face to face-edge, the cube's bottom face tipping over the
// table's edge. The start holds none of the edge-edge ECs the face-edge CF needs, so phase 1
// must first slide the cube over the edge.
TEST(FreeRelaxation, FaceFaceToFaceEdgeOverTheTableEdge) {
  const ControllerModel m = Free(Table());
  const Case c = FaceFaceToFaceEdge(m);
  ExpectCaseIsConsistent(m, c);
  const RelaxationResult r = RunFree(m, c);
  ExpectRelaxedTo(m, r, c.to, c.goal);
  EXPECT_GT(StepsOfPhase(r, 1), 1000);  // 2 cm at a few um per step
  // At the end of phase 1 the cube is still flat on the table, just over its edge.
  for (size_t i = 1; i < r.trajectory.size(); ++i) {
    if (r.trajectory[i].phase == 2) {
      EXPECT_EQ(r.trajectory[i - 1].cf, c.from);
      EXPECT_GT(r.trajectory[i - 1].X_WA.translation().x() + 0.05, 0.5);
      break;
    }
  }
}

// When phase 1 fails, phase 2 is tried from the start, and phase 1's failure stands when that
// fails too: here the cube lies flat 2 cm from the table's edge (phase 1's step budget is used
// far short of it), and relaxing from there breaks the face-face ECs without making the
// face-edge CF, whose edge is out of reach.
TEST(FreeRelaxation, APhaseOneFailureStandsWhenPhaseTwoFromTheStartFailsToo) {
  const ControllerModel m = Free(Table());
  const Case c = FaceFaceToFaceEdge(m);
  ControllerWorkspace ws(m);
  RelaxationRequest req;
  req.from = c.from;
  req.to = c.to;
  req.X_WA_start = c.start;
  req.X_WA_goal = c.goal;
  req.max_steps = 50;
  std::mt19937_64 rng(1);
  const RelaxationResult r = RunRelaxation(m, ws, req, rng);
  EXPECT_EQ(r.status, MotionStatus::kStepBudget) << r.message;
  EXPECT_EQ(r.failed_phase, 1);
  EXPECT_EQ(StepsOfPhase(r, 1), 50);
  EXPECT_EQ(StepsOfPhase(r, 2), 0);
  for (const TrajectoryPoint& p : r.trajectory) EXPECT_EQ(p.phase, 1);
}

// Without a goal configuration the relaxation is the instantaneous motion alone, and ends at
// the first configuration of the target CF.
TEST(FreeRelaxation, WithoutAGoalEndsAfterTheInstantaneousRelaxation) {
  const ControllerModel m = Free(Table());
  const Case c = FaceFaceToEdgeFace(m, At({0, 0, 0.1}));
  const RelaxationResult r = RunFree(m, c, /*with_goal=*/false);
  ExpectRelaxedTo(m, r, c.to, std::nullopt);
  EXPECT_EQ(StepsOfPhase(r, 1), 0);
  EXPECT_EQ(StepsOfPhase(r, 3), 0);
  EXPECT_EQ(r.trajectory.back().phase, 2);
}

// A wall 1.5 tolerances beside the cube's -x face. Tipping about the -x bottom edge swings
// the top of that face toward the wall: it comes within the tolerance after moving 0.5
// tolerance, long before the lifted side reaches the break distance (2.5 tolerances). The
// paper's instantaneous relaxation has no obstacle springs (section V.B): it touches the wall.
// Tried again with them, the wall holds the face off, the cube slides away from it as it tips,
// and the relaxation succeeds; 20 tolerances away the wall is never near.
TEST(FreeRelaxation, AWallBesideTheTippingFaceIsHeldOffOnTheSecondTry) {
  for (const double gap_tolerances : {1.5, 20.0}) {
    SCOPED_TRACE(gap_tolerances);
    const double tol = 1.7320508075688772e-5;  // DefaultTolerance: 1e-4 x the cube's diagonal
    const double wall = -0.05 - gap_tolerances * tol;
    Scene s;
    s.b = testing::Part(testing::MakeBlockOnSlab({-0.3, -0.3, -0.05}, {0.3, 0.3, 0.0},
                                                 {wall - 0.02, -0.1, 0.0}, {wall, 0.1, 0.15}));
    const ControllerModel m = Free(s);
    ASSERT_NEAR(m.params().contact_tolerance, tol, 1e-12);
    ControllerParams paper_only;
    paper_only.relaxation_second_try = false;
    const ControllerModel m_paper = Free(s, paper_only);
    const Pose flat = At({0, 0, 0.05});
    const Vector3d on_floor(0.2, 0.2, 0.0);
    const ElementRef floor = FaceWithNormal(m.b(), m.X_WB(), kZ, &on_floor);
    Case c;
    c.start = flat;
    c.from = Cf({{PcType::kFaceFace, FaceWithNormal(m.a(), flat, -kZ), floor}});
    c.to = Cf({{PcType::kEdgeFace, EdgeBetween(m.a(), flat, -kZ, -kX), floor}});
    ASSERT_EQ(Detect(m, flat), c.from);
    const RelaxationResult r = RunFree(m, c, /*with_goal=*/false);
    ExpectRelaxedTo(m, r, c.to, std::nullopt);
    // Every state's CF is the floor's alone: the wall never came within the tolerance.
    for (const TrajectoryPoint& p : r.trajectory) {
      ASSERT_TRUE(p.cf == c.from || p.cf == c.to) << p.cf.ToString();
    }
    // The second try, with unintended springs, made the witness only beside the near wall.
    EXPECT_EQ(r.phase2_unintended_springs, gap_tolerances < 2);
    if (gap_tolerances < 2) {
      EXPECT_GT(r.X_WA_final.translation().x(), 0.5 * tol) << "slid away from the wall";
    }
    // Without the second try the paper's relaxation alone decides: it touches the near wall.
    const RelaxationResult paper = RunFree(m_paper, c, /*with_goal=*/false);
    if (gap_tolerances < 2) {
      EXPECT_EQ(paper.status, MotionStatus::kUnwantedContact) << paper.message;
      EXPECT_EQ(paper.failed_phase, 2);
      EXPECT_THAT(paper.message, ::testing::Not(::testing::HasSubstr("with unintended springs")));
    } else {
      ExpectRelaxedTo(m_paper, paper, c.to, std::nullopt);
      EXPECT_FALSE(paper.phase2_unintended_springs);
    }
  }
}

// A roof 1.5 tolerances above the cube's top face: tipping about any bottom edge lifts the
// opposite top edge by the lifted side's rise, 2.5 tolerances at the break distance, and no
// slide helps. Both tries meet the roof; the first failure is the answer, the second's message
// with it. 20 tolerances up, the roof is never near.
TEST(FreeRelaxation, UnderALowRoofTheTipIsBlocked) {
  for (const double gap_tolerances : {1.5, 20.0}) {
    SCOPED_TRACE(gap_tolerances);
    const double tol = 1.7320508075688772e-5;
    const double roof = 0.1 + gap_tolerances * tol;
    Scene s;
    s.b = testing::Part(testing::MakeRoofedSlab(-0.3, 0.3, -0.2, -0.05, roof, roof + 0.05, 0.3));
    const ControllerModel m = Free(s);
    ASSERT_NEAR(m.params().contact_tolerance, tol, 1e-12);
    const Pose flat = At({0, 0, 0.05});
    const Vector3d on_floor(0.2, 0.2, 0.0), under_roof(0.2, 0.2, roof);
    const ElementRef floor = FaceWithNormal(m.b(), m.X_WB(), kZ, &on_floor);
    const ElementRef roof_face = FaceWithNormal(m.b(), m.X_WB(), -kZ, &under_roof);
    Case c;
    c.start = flat;
    c.from = Cf({{PcType::kFaceFace, FaceWithNormal(m.a(), flat, -kZ), floor}});
    c.to = Cf({{PcType::kEdgeFace, EdgeBetween(m.a(), flat, -kZ, kX), floor}});
    ASSERT_EQ(Detect(m, flat), c.from);
    const RelaxationResult r = RunFree(m, c, /*with_goal=*/false);
    if (gap_tolerances < 2) {
      std::printf("[ failure ] %s\n", r.message.c_str());
      EXPECT_EQ(r.status, MotionStatus::kUnwantedContact) << r.message;
      EXPECT_EQ(r.failed_phase, 2);
      EXPECT_THAT(r.message, ::testing::StartsWith("phase 2: unwanted contact {"));
      EXPECT_THAT(r.message, ::testing::HasSubstr("," + roof_face.Name() + ")"));
      EXPECT_THAT(r.message, ::testing::HasSubstr("; with unintended springs, phase 2: "));
      // Where the first try stopped: touching the roof.
      bool at_roof = false;
      for (const PrincipalContact& pc : r.final_cf.pcs) at_roof = at_roof || pc.b == roof_face;
      EXPECT_TRUE(at_roof) << r.final_cf.ToString();
    } else {
      ExpectRelaxedTo(m, r, c.to, std::nullopt);
    }
  }
}

TEST(FreeRelaxation, InvalidRequestsAreRejected) {
  const ControllerModel m = Free(Table());
  const Case c = FaceFaceToEdgeFace(m, At({0, 0, 0.1}));
  // CF_j is not a neighbour: its PC names a face of B the start does not touch.
  Case bad = c;
  bad.to = Cf({{PcType::kEdgeFace, c.to.pcs[0].a, FaceWithNormal(m.b(), m.X_WB(), -kZ)}});
  EXPECT_THAT([&] { RunFree(m, bad); }, ::testing::ThrowsMessage<Error>(::testing::HasSubstr(
                                            "to be a less constrained neighbour of CF_i")));
  // The goal is not CF_j-compliant.
  bad = c;
  bad.goal = c.start;
  EXPECT_THAT([&] { RunFree(m, bad); }, ::testing::ThrowsMessage<Error>(::testing::HasSubstr(
                                            "expected a CF_j-compliant goal configuration")));
  // The start is not CF_i-compliant: 1 mm above the table.
  bad = c;
  bad.start = At({0, 0, 0.101});
  const RelaxationResult r = RunFree(m, bad);
  EXPECT_EQ(r.status, MotionStatus::kInvalidStart);
  EXPECT_THAT(r.message, ::testing::HasSubstr("not CF_i-compliant"));
}

// ---- Held by the Kuka 361 ----

TEST(HeldRelaxation, FaceFaceToEdgeFace) {
  const Scene s = HeldTable();
  const ControllerModel m = Held(s);
  const Case c = FaceFaceToEdgeFace(m, HeldCubeFlat());
  ExpectCaseIsConsistent(m, c);
  const RelaxationResult r = RunHeld(m, c);
  ExpectRelaxedTo(m, r, c.to, c.goal);
  ExpectPosesFollowTheArm(m, r);
}

TEST(HeldRelaxation, EdgeFaceToVertexFace) {
  const ControllerModel m = Held(HeldTable());
  const Case c = EdgeFaceToVertexFace(m, HeldCubeFlat());
  ExpectCaseIsConsistent(m, c);
  const RelaxationResult r = RunHeld(m, c);
  ExpectRelaxedTo(m, r, c.to, c.goal);
  ExpectPosesFollowTheArm(m, r);
}

TEST(HeldRelaxation, CornerFromThreeFaceFaceToTwo) {
  const ControllerModel m = Held(Corner({0.05, 0.8, 0.4}));
  // The cube's orientation in the held scene: tool pointing down.
  const Case c = CornerThreeToTwo(m, testing::DownAt(Vector3d::Zero()).linear());
  ExpectCaseIsConsistent(m, c);
  const RelaxationResult r = RunHeld(m, c);
  ExpectRelaxedTo(m, r, c.to, c.goal);
  ExpectPosesFollowTheArm(m, r);
}

TEST(HeldRelaxation, CornerFromThreeFaceFaceToTheFloorOnly) {
  const ControllerModel m = Held(Corner({0.05, 0.8, 0.4}));
  const Case c = CornerToTheFloorOnly(m, testing::DownAt(Vector3d::Zero()).linear());
  ASSERT_EQ(c.to.pcs.size(), 1u);
  ASSERT_EQ(Detect(m, c.start), c.from) << Detect(m, c.start).ToString();
  const RelaxationResult r = RunHeld(m, c, /*with_goal=*/false);
  ExpectRelaxedTo(m, r, c.to, std::nullopt);
  ExpectPosesFollowTheArm(m, r);
}

// The joint that the tipping of FaceFaceToEdgeFace moves fastest, frozen to +-1e-5 rad around
// its start value: the instantaneous relaxation would need it beyond a limit.
TEST(HeldRelaxation, NeedingAJointBeyondItsLimitFails) {
  const Scene s = HeldTable();
  const ControllerModel nominal = Held(s);
  const Case c = FaceFaceToEdgeFace(nominal, HeldCubeFlat());
  const Eigen::VectorXd q0 = testing::SolveHeld(
      nominal.held()->robot(), c.start, nominal.held()->X_tip_A(), testing::KukaReference());
  // Joint velocities of the tipping twist: rotation about -y through the pivot edge.
  robot::RobotWorkspace rws(nominal.held()->robot());
  robot::Jacobian6Xd J(6, 6);
  const Pose X_WC = robot::ForwardKinematicsAndJacobian(nominal.held()->robot(), rws, q0,
                                                        nominal.held()->X_tip_C(), &J);
  const Vector3d pivot = c.start.translation() + Vector3d(-0.05, 0, -0.05);
  Vector6d twist;
  twist.tail<3>() = -kY;
  twist.head<3>() = twist.tail<3>().cross(X_WC.translation() - pivot);
  const Eigen::VectorXd qdot = J.fullPivLu().solve(twist);
  int k = 0;
  qdot.cwiseAbs().maxCoeff(&k);
  const robot::RobotModel frozen = testing::Kuka361WithLimits(k, q0[k] - 1e-5, q0[k] + 1e-5);
  const ControllerModel m = Held(s, frozen);
  const RelaxationResult r = RunHeld(m, c, /*with_goal=*/false);
  std::printf("[ failure ] %s\n", r.message.c_str());
  EXPECT_EQ(r.status, MotionStatus::kJointLimit) << r.message;
  EXPECT_EQ(r.failed_phase, 2);
  EXPECT_THAT(r.message, ::testing::HasSubstr("joint_" + std::to_string(k + 1)));
  // The nominal arm does it.
  ExpectRelaxedTo(nominal, RunHeld(nominal, c, false), c.to, std::nullopt);
}

// The cube flat on the table lifts off it (face-face to free space, no goal), with joint 5
// (the wrist) 0.01 rad above its lower limit: inside the joint-limit spring's margin (0.1 rad).
// Lifting needs no wrist motion, so the arm can do it; a limit spring pushing the wrist away
// from its limit would turn the cube about a bottom corner, which stays on the table (the
// relaxation fails). The spring guards the limit only nearer than where the motion starts:
// the cube lifts off, and the wrist comes no nearer its limit.
TEST(HeldRelaxation, AWristStartingNearItsLimitDoesNotTurnTheCubeIntoTheTable) {
  const Scene s = HeldTable();
  const ControllerModel nominal = Held(s);
  Case c = FaceFaceToEdgeFace(nominal, HeldCubeFlat());
  c.to = ContactFormation{};
  const Eigen::VectorXd q0 = testing::SolveHeld(
      nominal.held()->robot(), c.start, nominal.held()->X_tip_A(), testing::KukaReference());
  const int wrist = 4;
  const double gap = 0.01;
  ASSERT_LT(gap, nominal.params().joint_limit_margin);
  const robot::RobotModel near_limit =
      testing::Kuka361WithLimits(wrist, q0[wrist] - gap, q0[wrist] + 2.0);
  const ControllerModel m = Held(s, near_limit);
  const RelaxationResult r = RunHeld(m, c, /*with_goal=*/false);
  ExpectRelaxedTo(m, r, c.to, std::nullopt);
  ExpectPosesFollowTheArm(m, r);
  double nearest = gap;
  for (const auto& p : r.trajectory) nearest = std::min(nearest, p.q[wrist] - q0[wrist] + gap);
  std::printf("[ limit ] wrist %.6f rad from its limit at the start, %.6f at the nearest\n", gap,
              nearest);
  EXPECT_GT(nearest, gap - 1e-3);
  // The same start with the wrist's limits far away: the same motion, to the step.
  const RelaxationResult far = RunHeld(nominal, c, /*with_goal=*/false);
  ExpectRelaxedTo(nominal, far, c.to, std::nullopt);
  EXPECT_EQ(far.steps, r.steps);
}

// A 4 m table: the target configuration 2.4 m further along it is CF_j-compliant, but far
// beyond the arm's reach (about 1.45 m from the shoulder to A).
TEST(HeldRelaxation, AGoalTheArmCannotReach) {
  Scene s;
  s.b = BoxPart(Vector3d(4.0, 0.6, 0.2));
  s.X_WB = At({1.5, 0.85, 0.5});
  const ControllerModel m = Held(s);
  Case c = FaceFaceToEdgeFace(m, HeldCubeFlat());
  c.goal = At({2.4, 0, 0}) * c.goal;
  ExpectCaseIsConsistent(m, c);
  const RelaxationResult r = RunHeld(m, c);
  std::printf("[ failure ] %s\n", r.message.c_str());
  EXPECT_EQ(r.status, MotionStatus::kGoalUnreachable) << r.message;
  EXPECT_EQ(r.failed_phase, 0);
  EXPECT_THAT(r.message, ::testing::HasSubstr("unreachable"));
}

// A 1 mm ball placed just inside the wrist's collision sphere (link_5, radius 75 mm) at the
// target configuration, on the far side from where the wrist starts: free at the start, hit on
// the way.
TEST(HeldRelaxation, ALinkHittingAnObstacleFails) {
  const Scene s = HeldTable();
  const ControllerModel nominal = Held(s);
  const Case c = FaceFaceToEdgeFace(nominal, HeldCubeFlat());
  const Eigen::VectorXd q0 = testing::SolveHeld(
      nominal.held()->robot(), c.start, nominal.held()->X_tip_A(), testing::KukaReference());
  const Eigen::VectorXd q1 =
      testing::SolveHeld(nominal.held()->robot(), c.goal, nominal.held()->X_tip_A(), q0);
  robot::RobotWorkspace rws(nominal.held()->robot());
  const int wrist = nominal.held()->robot().FindLink("link_5");
  ASSERT_GE(wrist, 0);
  const Vector3d w0 =
      robot::ComputeLinkPoses(nominal.held()->robot(), rws, q0)[wrist].translation();
  const Vector3d w1 =
      robot::ComputeLinkPoses(nominal.held()->robot(), rws, q1)[wrist].translation();
  ASSERT_GT((w1 - w0).norm(), 0.01);
  const Vector3d ball = w1 + 0.073 * (w1 - w0).normalized();
  robot::EnvironmentObject obstacle{"obstacle", robot::ObjectShape::Sphere(0.001), At(ball)};
  HeldSetup held{MakeHeldScene(nominal.held()->robot(), *s.cube, *s.b, testing::KukaGrasp(), s.X_WB,
                               {obstacle}),
                 testing::KukaGrasp()};
  const ControllerModel m(s.cube, s.b, s.X_WB, std::move(held));
  const RelaxationResult r = RunHeld(m, c);
  std::printf("[ failure ] %s\n", r.message.c_str());
  EXPECT_EQ(r.status, MotionStatus::kLinkCollision) << r.message;
  EXPECT_EQ(r.failed_phase, 3);
  EXPECT_THAT(r.message, ::testing::HasSubstr("with 'obstacle'"));
}

TEST(HeldRelaxation, ASingularArmFails) {
  // Every arm is "singular" for a minimum singular value of 1000: the check fires at once.
  ControllerParams p;
  p.singular_value_min = 1e3;
  const Scene s = HeldTable();
  const ControllerModel m = Held(s, testing::Kuka361(), p);
  const RelaxationResult r = RunHeld(m, FaceFaceToEdgeFace(m, HeldCubeFlat()));
  EXPECT_EQ(r.status, MotionStatus::kSingularity) << r.message;
  EXPECT_THAT(r.message, ::testing::HasSubstr("smallest singular value"));
}

TEST(HeldRelaxation, SameInputsGiveTheSameTrajectory) {
  const ControllerModel m = Held(Corner({0.05, 0.8, 0.4}));
  const Case c = CornerThreeToTwo(m, testing::DownAt(Vector3d::Zero()).linear());
  const RelaxationResult a = RunHeld(m, c), b = RunHeld(m, c);
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (size_t i = 0; i < a.trajectory.size(); ++i) {
    ASSERT_TRUE(a.trajectory[i].q == b.trajectory[i].q) << i;
    ASSERT_EQ(a.trajectory[i].cf, b.trajectory[i].cf) << i;
  }
}

}  // namespace
}  // namespace cfverify::control
