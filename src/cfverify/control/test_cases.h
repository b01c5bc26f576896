#pragma once

// The scenes and relaxation cases of the control layer's tests and benchmark, each built by
// hand from the geometry (see relaxation_test.cc for what is expected of them).

#include <memory>
#include <numbers>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "cfverify/contact/contact_types.h"
#include "cfverify/control/controller.h"
#include "cfverify/control/test_util.h"
#include "cfverify/robot/kinematics.h"

namespace cfverify::control::testing {

using contact::ContactFormation;
using contact::PcType;
using contact::PrincipalContact;

inline constexpr double kDeg = std::numbers::pi / 180.0;
inline const Vector3d kX = Vector3d::UnitX(), kY = Vector3d::UnitY(), kZ = Vector3d::UnitZ();

inline ContactFormation Cf(std::initializer_list<PrincipalContact> pcs) {
  ContactFormation cf;
  cf.pcs = pcs;
  cf.Canonicalize();
  return cf;
}

// ---- The scenes ----
//
// A 10 cm cube on a 1 m table (top face at z = 0.05): free.
// The same cube held by the Kuka 361 (A's frame 0.2 m beyond the flange, the tool pointing
// down) on a 0.6 m table whose top is at z = 0.6, in front of the robot.
// A 10 cm cube in the concave corner of data/meshes/corner_block.obj (inner faces x = 0,
// y = 0, z = 0 of B's frame), free and held.

struct Scene {
  std::shared_ptr<const ContactGeometry> cube = BoxPart(Vector3d::Constant(0.1));
  std::shared_ptr<const ContactGeometry> b;
  Pose X_WB = Pose::Identity();
};

inline Scene Table() {
  Scene s;
  s.b = BoxPart(Vector3d(1.0, 1.0, 0.1));
  return s;
}

inline Scene HeldTable() {
  Scene s;
  s.b = BoxPart(Vector3d(0.6, 0.6, 0.2));
  s.X_WB = At({0.1, 0.85, 0.5});
  return s;
}

inline Scene Corner(const Vector3d& where) {
  Scene s;
  s.b = testing::FilePart("meshes/corner_block.obj");
  s.X_WB = At(where);
  return s;
}

inline ControllerModel Free(const Scene& s, const ControllerParams& p = {}) {
  return ControllerModel(s.cube, s.b, s.X_WB, p);
}

inline ControllerModel Held(const Scene& s, const robot::RobotModel& robot = testing::Kuka361(),
                            const ControllerParams& p = {}) {
  HeldSetup held{MakeHeldScene(robot, *s.cube, *s.b, testing::KukaGrasp(), s.X_WB),
                 testing::KukaGrasp()};
  return ControllerModel(s.cube, s.b, s.X_WB, std::move(held), p);
}

// The relaxations, each built from a start pose of the (flat) cube by hand.

struct Case {
  Pose start, goal;
  ContactFormation from, to;
};

// Face-face to edge-face: the cube, flat with its centre at `c`, tips 5 degrees about its
// bottom edge on the -x side (the +x side lifts); that edge then lies on the table.
inline Case FaceFaceToEdgeFace(const ControllerModel& m, const Pose& flat) {
  Case c;
  c.start = flat;
  const Vector3d centre = flat.translation();
  const Vector3d pivot = centre + Vector3d(-0.05, 0, -0.05);
  c.goal = RotatedAbout(flat, pivot, -kY, 5 * kDeg);
  const ElementRef top = FaceWithNormal(m.b(), m.X_WB(), kZ);
  const ElementRef bottom = FaceWithNormal(m.a(), flat, -kZ);
  const ElementRef edge = EdgeBetween(m.a(), flat, -kZ, -kX);
  c.from = Cf({{PcType::kFaceFace, bottom, top}});
  c.to = Cf({{PcType::kEdgeFace, edge, top}});
  return c;
}

// Edge-face to vertex-face: the cube stands on that edge tilted 30 degrees and tips 5 degrees
// about the horizontal line through the edge's -y end, perpendicular to the edge: the +y end
// lifts.
inline Case EdgeFaceToVertexFace(const ControllerModel& m, const Pose& flat) {
  Case c;
  const Vector3d centre = flat.translation();
  const Vector3d pivot = centre + Vector3d(-0.05, 0, -0.05);
  c.start = RotatedAbout(flat, pivot, -kY, 30 * kDeg);
  const Vector3d v_W = centre + Vector3d(-0.05, -0.05, -0.05);  // unmoved by that rotation
  c.goal = RotatedAbout(c.start, v_W, kX, 5 * kDeg);
  const ElementRef top = FaceWithNormal(m.b(), m.X_WB(), kZ);
  const ElementRef edge = EdgeBetween(m.a(), flat, -kZ, -kX);
  const ElementRef v = testing::NearestVertex(m.a(), c.start, v_W);
  c.from = Cf({{PcType::kEdgeFace, edge, top}});
  c.to = Cf({{PcType::kVertexFace, v, top}});
  return c;
}

// A cube in the corner (its faces on B's inner faces x = 0, y = 0, z = 0) slides 2 mm along
// +y: the contact with the y = 0 wall breaks, the other two stay.
inline Case CornerThreeToTwo(const ControllerModel& m,
                             const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  Case c;
  c.start = m.X_WB() * At({0.05, 0.05, 0.05}, R);
  c.goal = m.X_WB() * At({0.05, 0.05 + 0.002, 0.05}, R);
  const Vector3d origin = m.X_WB().translation();
  const ElementRef floor = FaceWithNormal(m.b(), m.X_WB(), kZ, &origin);
  const ElementRef wall_x = FaceWithNormal(m.b(), m.X_WB(), kX, &origin);
  const ElementRef wall_y = FaceWithNormal(m.b(), m.X_WB(), kY, &origin);
  const auto face = [&](const Vector3d& n) { return FaceWithNormal(m.a(), c.start, n); };
  c.from = Cf({{PcType::kFaceFace, face(-kZ), floor},
               {PcType::kFaceFace, face(-kX), wall_x},
               {PcType::kFaceFace, face(-kY), wall_y}});
  c.to = Cf({{PcType::kFaceFace, face(-kZ), floor}, {PcType::kFaceFace, face(-kX), wall_x}});
  return c;
}

// The paper's Fig. 6: from face-face to face-edge, the cube's bottom face tipping over the
// table's +x edge (x = 0.5). It starts 2 cm short of the edge; the target hangs 2 cm over it,
// tilted 5 degrees about the edge.
inline Case FaceFaceToFaceEdge(const ControllerModel& m) {
  Case c;
  c.start = At({0.43, 0, 0.1});
  c.goal = RotatedAbout(At({0.47, 0, 0.1}), {0.5, 0, 0.05}, kY, 5 * kDeg);
  const ElementRef top = FaceWithNormal(m.b(), m.X_WB(), kZ);
  const ElementRef edge = EdgeBetween(m.b(), m.X_WB(), kZ, kX);
  const ElementRef bottom = FaceWithNormal(m.a(), c.start, -kZ);
  c.from = Cf({{PcType::kFaceFace, bottom, top}});
  c.to = Cf({{PcType::kFaceEdge, bottom, edge}});
  return c;
}

// The held cube's start pose on HeldTable(): flat, tool pointing down.
inline Pose HeldCubeFlat() { return DownAt({0.1, 0.85, 0.65}); }

// ---- The AGH square peg in its block, held by the Kuka 361 ----
//
// The block (data/parts/agh_peg_hole/4gon_box_t5mm.stl, mm) at (0.1, 0.8, 0.55); the peg (its
// frame at its centre, 100 mm long) held at its top end by the flange (A's z axis up, the
// tool's down), 45 mm deep in the hole with its +x face on the hole's +x wall. The motion
// inserts it 10 mm deeper along that wall.
struct PegInHole {
  std::shared_ptr<const ContactGeometry> peg = FilePart("parts/agh_peg_hole/4gon_peg.stl", 0.001);
  std::shared_ptr<const ContactGeometry> block =
      FilePart("parts/agh_peg_hole/4gon_box_t5mm.stl", 0.001);
  Pose X_WB = At({0.1, 0.8, 0.55});
  Pose X_tip_A =
      At({0, 0, 0.05}, AngleAxisd(std::numbers::pi, Vector3d::UnitX()).toRotationMatrix());
  double clearance = 0.0;  // between the peg's +x face and the hole's +x wall when centred, m
  Pose start, goal;

  PegInHole() {
    double peg_half = 0.0, wall = 1.0;
    for (const auto& v : peg->poly().vertices()) peg_half = std::max(peg_half, v.p_P.x());
    for (const auto& f : block->poly().faces()) {
      if (f.normal_P.dot(-Vector3d::UnitX()) > 1 - 1e-9 && -f.offset > 0) {
        wall = std::min(wall, -f.offset);
      }
    }
    clearance = wall - peg_half;
    start = X_WB * At({clearance, 0, 0.03});
    goal = X_WB * At({clearance, 0, 0.02});
  }

  ControllerModel Model(const ControllerParams& p = {}) const {
    HeldSetup held{MakeHeldScene(Kuka361(), *peg, *block, X_tip_A, X_WB), X_tip_A};
    return ControllerModel(peg, block, X_WB, std::move(held), p);
  }
  ControllerModel FreeModel(const ControllerParams& p = {}) const {
    return ControllerModel(peg, block, X_WB, p);
  }
  Eigen::VectorXd StartQ() const { return SolveHeld(Kuka361(), start, X_tip_A, KukaReference()); }
  // The insertion: keep the face-face contact with the wall, goal ECs 10 mm deeper.
  MotionTask Task(const ControllerModel& m) const {
    MotionTask task;
    task.goal_points = GoalEcPoints(m, goal, &task.constraining);
    return task;
  }
};

// ---- A 5 cm cube held by the Franka Panda (7 joints) on a table ----

// Distance of joint i of q to its nearer limit.
inline double LimitDistance(const robot::RobotModel& r, const Eigen::VectorXd& q, int i) {
  return std::min(q[i] - r.lower_limits()[i], r.upper_limits()[i] - q[i]);
}

// From q, along the Panda's self-motion (the null space of the Jacobian of PandaGrasp's frame,
// in steps of 1e-3 rad, so A's pose drifts only by second-order terms), starting in `direction`
// (+-1) along the null vector, until some joint is `gap` from a limit; *joint is that joint (-1
// if none after 20 rad).
inline Eigen::VectorXd WalkSelfMotion(const robot::RobotModel& r, Eigen::VectorXd q, double gap,
                                      double direction, int* joint) {
  robot::RobotWorkspace ws(r);
  robot::Jacobian6Xd J(6, r.num_joints());
  Eigen::VectorXd previous;
  for (int it = 0; it < 20000; ++it) {
    robot::ComputeJacobian(r, ws, q, PandaGrasp(), &J);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
    Eigen::VectorXd n = svd.matrixV().col(r.num_joints() - 1);
    if (previous.size() == 0) {
      n *= direction;
    } else if (n.dot(previous) < 0) {
      n = -n;
    }
    previous = n;
    q += 1e-3 * n;
    for (int i = 0; i < r.num_joints(); ++i) {
      if (LimitDistance(r, q, i) < gap) {
        *joint = i;
        return q;
      }
    }
  }
  *joint = -1;
  return q;
}

// The 5 cm cube held by the Panda (PandaGrasp) and a 0.2 x 0.2 x 0.05 m block placed under it at
// q_start: the block's top face on the cube's bottom face (A's +z, the flange's axis, points
// down), face-face.
struct PandaOnTable {
  std::shared_ptr<const contact::ContactGeometry> cube = BoxPart(Vector3d::Constant(0.05));
  std::shared_ptr<const contact::ContactGeometry> table = BoxPart(Vector3d(0.2, 0.2, 0.05));
  Eigen::VectorXd q_start;
  Pose X_WA_start, X_WB;

  explicit PandaOnTable(const Eigen::VectorXd& q) : q_start(q) {
    robot::RobotWorkspace ws(Panda());
    X_WA_start = robot::ForwardKinematics(Panda(), ws, q) * PandaGrasp();
    X_WB = X_WA_start *
           At({0, 0, 0.025 + 0.025}, AngleAxisd(M_PI, Vector3d::UnitX()).toRotationMatrix());
  }
  ControllerModel Model(const ControllerParams& p = {}) const {
    HeldSetup held{MakeHeldScene(Panda(), *cube, *table, PandaGrasp(), X_WB), PandaGrasp()};
    return ControllerModel(cube, table, X_WB, std::move(held), p);
  }
  // Slide the cube `distance` along the table's x axis, face-face kept.
  MotionTask Slide(const ControllerModel& m, double distance) const {
    MotionTask task;
    Pose goal = X_WA_start;
    goal.translation() += distance * X_WB.linear().col(0);
    ContactFormation cf_goal;
    task.goal_points = GoalEcPoints(m, goal, &cf_goal);
    GoalEcPoints(m, X_WA_start, &task.constraining);
    return task;
  }
};

// The self-motion from the ready configuration, walked until panda_joint2 is `gap` from its
// lower limit (the first joint to get there this way), with the cube on the table there.
inline PandaOnTable PandaNearALimit(double gap, int* joint) {
  return PandaOnTable(WalkSelfMotion(Panda(), PandaReady(), gap, -1.0, joint));
}

}  // namespace cfverify::control::testing
