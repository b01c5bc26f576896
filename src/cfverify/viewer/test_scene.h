#pragma once

// Test data for the viewer's tests and the browser test's page: the Kuka 361 holding a 10 cm
// cube A 0.2 m beyond its flange, over a box B on a table in front of it, and a small
// hand-made graph. The states come from inverse kinematics of chosen poses of A; the witness
// motions are straight joint-space interpolations between two states, not compliant motions:
// they exist to exercise the page, not to verify anything.

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "cfverify/common/data_dir.h"
#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/geometry/polyhedron.h"
#include "cfverify/robot/ik.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/viewer/viewer_data.h"

namespace cfverify::viewer::testing {

inline std::filesystem::path Kuka361Urdf() {
  return RepositoryDataDir() / "robots/kuka361/kuka361.urdf";
}

// Everything a ViewerScene points to, kept alive together.
struct TestScene {
  robot::RobotModel robot;
  std::unique_ptr<contact::ContactGeometry> contact_A, contact_B;
  ViewerScene scene;
  ViewerGraph graph;
  std::vector<ViewerState> states;
  std::vector<ViewerMotion> motions;
  std::vector<Eigen::VectorXd> node_q;  // per node id (empty: none)
};

inline Pose RotationAbout(const Eigen::Vector3d& point, const Eigen::Vector3d& axis, double angle) {
  return Eigen::Translation3d(point) * Eigen::AngleAxisd(angle, axis.normalized()) *
         Eigen::Translation3d(-point);
}

// The joint vector nearest q_ref that puts A at X_base_A (throws when IK finds none).
inline Eigen::VectorXd SolveFor(const TestScene& t, const Pose& X_base_A,
                                const Eigen::VectorXd& q_ref) {
  robot::RobotWorkspace ws(t.robot);
  std::mt19937_64 rng(7);
  const robot::IkResult ik = robot::SolveIkForFrame(t.robot, ws, X_base_A, t.scene.X_tip_A, rng);
  const int best = robot::NearestSolution(ik.solutions, q_ref);
  if (best < 0) throw Error(ErrorCode::kInternal, "test scene: no IK solution for a state");
  return ik.solutions[best];
}

// The motion of the arc (from, to): a joint-space line from qa to qb in `steps` + 1 frames; the
// phase is 1, 2, 3 by thirds; contacts are left to the builder (computed from A's pose), the CF
// text is set here.
inline ViewerMotion Interpolate(const TestScene& t, int from, int to, const Eigen::VectorXd& qa,
                                const Eigen::VectorXd& qb, int steps) {
  ViewerMotion m;
  m.from = from;
  m.to = to;
  robot::RobotWorkspace ws(t.robot);
  for (int k = 0; k <= steps; ++k) {
    const double s = static_cast<double>(k) / steps;
    ViewerFrame f;
    f.q = (1.0 - s) * qa + s * qb;
    f.phase = 1 + std::min(2, 3 * k / (steps + 1));
    const Pose X_base_A = robot::ForwardKinematics(t.robot, ws, f.q, t.scene.X_tip_A);
    f.cf = contact::DetectContacts(*t.contact_A, *t.contact_B, X_base_A, t.scene.X_base_B)
               .cf.ToString();
    m.frames.push_back(std::move(f));
  }
  return m;
}

inline ViewerConfiguration Configuration(ViewerConfigOrigin origin, const Eigen::VectorXd& q,
                                         bool reached) {
  ViewerConfiguration c;
  c.origin = origin;
  c.q = q;
  c.reached = reached;
  return c;
}

// Nodes: 0 face-face (start), 1 edge-face, 2 vertex-face (feasible, reachable), 3 edge-face
// on the far edge (infeasible: A is shown alone). Arcs: 0 -> 1 and 1 -> 2 feasible with a
// motion (the second has 400 frames, so it is subsampled), 0 -> 3 infeasible.
// Configurations, as a verification with chained reachability would give them:
//   node 0: 0 own (reached: the start), 1 sample 1 (A 4 cm along x and turned 30 degrees about
//           the vertical; not reached);
//   node 1: 0 own (reached: joined from 2), 1 sample 2 (5 cm along -x; not reached), 2 the end
//           of arc 0 -> 1 (4 cm along x; reached);
//   node 2: 0 own (not reached), 1 the end of arc 1 -> 2 (3 cm along -y; reached).
// Arc 0 -> 1 runs from configuration 0 of node 0 to configuration 2 of node 1; arc 1 -> 2 from
// configuration 0 of node 1 to configuration 1 of node 2.
inline std::unique_ptr<TestScene> MakeTestScene() {
  auto t = std::make_unique<TestScene>(TestScene{
      robot::RobotModel::FromUrdfFile(Kuka361Urdf()), nullptr, nullptr, {}, {}, {}, {}, {}});
  ViewerScene& s = t->scene;
  s.title = "Kuka 361: cube on a box (test data)";
  s.robot = &t->robot;
  const double a = 0.1;
  s.mesh_A = geometry::MakeBoxMesh(Eigen::Vector3d(a, a, a));
  s.X_tip_A = Pose(Eigen::Translation3d(0.0, 0.0, 0.2));
  const Eigen::Vector3d table_size(0.7, 0.5, 0.7);
  const Eigen::Vector3d table_centre(0.0, 0.85, 0.35);
  const Eigen::Vector3d b_size(0.3, 0.24, 0.1);
  s.mesh_B = geometry::MakeBoxMesh(b_size);
  s.X_base_B = Pose(
      Eigen::Translation3d(table_centre.x(), table_centre.y(), table_size.z() + 0.5 * b_size.z()));
  s.obstacles.push_back(
      {"table", robot::ObjectShape::Box(table_size), Pose(Eigen::Translation3d(table_centre))});
  t->contact_A =
      std::make_unique<contact::ContactGeometry>(geometry::Polyhedron::FromMesh(s.mesh_A));
  t->contact_B =
      std::make_unique<contact::ContactGeometry>(geometry::Polyhedron::FromMesh(s.mesh_B));
  s.contact_A = t->contact_A.get();
  s.contact_B = t->contact_B.get();

  // A's poses: the tool points down (A's frame turned half a turn about x), resting on B's top.
  const double top = table_size.z() + b_size.z();
  const Eigen::Vector3d centre(table_centre.x(), table_centre.y(), top + 0.5 * a);
  const Pose flat =
      Eigen::Translation3d(centre) * Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX());
  const double tilt = 20.0 * std::numbers::pi / 180.0;
  // Lifted about A's bottom edge on the +y side, then about its (+x, +y) corner.
  const Eigen::Vector3d edge(centre.x(), centre.y() + 0.5 * a, top);
  const Pose edge_face = RotationAbout(edge, Eigen::Vector3d::UnitX(), tilt) * flat;
  const Eigen::Vector3d corner(centre.x() + 0.5 * a, centre.y() + 0.5 * a, top);
  const Pose vertex_face = RotationAbout(corner, Eigen::Vector3d(1.0, -1.0, 0.0), -tilt) *
                           RotationAbout(corner, Eigen::Vector3d::UnitX(), tilt) * flat;
  const Eigen::Vector3d far_edge(centre.x(), centre.y() - 0.5 * a, top);
  const Pose far_edge_face = RotationAbout(far_edge, Eigen::Vector3d::UnitX(), -tilt) * flat;

  const Pose poses[] = {flat, edge_face, vertex_face, far_edge_face};
  const int dofs[] = {3, 4, 5, 4};
  Eigen::VectorXd q_ref(6);
  q_ref << 0.0, 0.6, 1.2, 0.0, 1.3, 0.0;
  for (int id = 0; id < 4; ++id) {
    ViewerNode n;
    n.id = id;
    n.cf =
        contact::DetectContacts(*t->contact_A, *t->contact_B, poses[id], s.X_base_B).cf.ToString();
    n.dof = dofs[id];
    n.feasible = id != 3;
    n.reachable = id != 3;
    if (id == 3) {
      n.reason = "link_collision";
      n.message = "test data: marked infeasible by hand";
    }
    t->graph.nodes.push_back(n);
    ViewerState state;
    state.node = id;
    if (n.feasible) {
      state.q = SolveFor(*t, poses[id], id == 0 ? q_ref : t->node_q[0]);
    } else {
      state.X_base_A = poses[id];
    }
    t->node_q.push_back(state.q);
    t->states.push_back(state);
  }
  t->graph.start = 0;
  t->graph.arcs = {
      {0, 1, ViewerArcStatus::kFeasible, true, "", "test data: joint-space interpolation", 0, 2},
      {0, 3, ViewerArcStatus::kInfeasible, false, "infeasible_node", "node 3 is infeasible",
       std::nullopt, std::nullopt},
      {1, 2, ViewerArcStatus::kFeasible, true, "", "test data: joint-space interpolation", 0, 1},
  };

  // Further configurations: A moved (and turned) on B's top, its contacts kept.
  auto moved = [&](const Pose& X, const Eigen::Vector3d& d) {
    return Pose(Eigen::Translation3d(d)) * X;
  };
  const Eigen::VectorXd* q = t->node_q.data();
  const Pose sample_0 = RotationAbout(centre + Eigen::Vector3d(0.04, 0.0, 0.0),
                                      Eigen::Vector3d::UnitZ(), 30.0 * std::numbers::pi / 180.0) *
                        moved(flat, Eigen::Vector3d(0.04, 0.0, 0.0));
  const Eigen::VectorXd q_sample_0 = SolveFor(*t, sample_0, q[0]);
  const Eigen::VectorXd q_sample_1 = SolveFor(*t, moved(edge_face, {-0.05, 0.0, 0.0}), q[1]);
  const Eigen::VectorXd q_end_01 = SolveFor(*t, moved(edge_face, {0.04, 0.0, 0.0}), q[1]);
  const Eigen::VectorXd q_end_12 = SolveFor(*t, moved(vertex_face, {0.0, -0.03, 0.0}), q[2]);
  using O = ViewerConfigOrigin;
  t->states[0].configurations = {Configuration(O::kOwn, q[0], true),
                                 Configuration(O::kSample, q_sample_0, false)};
  t->states[0].configurations[1].sample = 1;
  t->states[1].configurations = {Configuration(O::kOwn, q[1], true),
                                 Configuration(O::kSample, q_sample_1, false),
                                 Configuration(O::kArc, q_end_01, true)};
  t->states[1].configurations[1].sample = 2;
  t->states[1].configurations[2].arc_from = 0;
  t->states[1].configurations[2].arc_to = 1;
  t->states[2].configurations = {Configuration(O::kOwn, q[2], false),
                                 Configuration(O::kArc, q_end_12, true)};
  t->states[2].configurations[1].arc_from = 1;
  t->states[2].configurations[1].arc_to = 2;

  t->motions.push_back(Interpolate(*t, 0, 1, q[0], q_end_01, 120));
  t->motions.push_back(Interpolate(*t, 1, 2, q[1], q_end_12, 399));
  return t;
}

}  // namespace cfverify::viewer::testing
