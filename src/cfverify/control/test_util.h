#pragma once

// Shared helpers of the control layer's tests and benchmark: parts, poses, element lookups by
// geometry, a slab with a block on it, the Kuka 361 and the Franka Panda holding A.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>

#include <Eigen/Geometry>

#include "cfverify/common/data_dir.h"
#include "cfverify/common/error.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/control/controller.h"
#include "cfverify/geometry/polyhedron.h"
#include "cfverify/geometry/triangle_mesh.h"
#include "cfverify/robot/ik.h"
#include "cfverify/robot/robot_model.h"
#include "cfverify/robot/test_util.h"

namespace cfverify::control::testing {

using contact::ContactGeometry;
using contact::ElementKind;
using contact::ElementRef;
using Eigen::AngleAxisd;
using Eigen::Matrix3d;
using Eigen::Vector3d;

inline std::filesystem::path DataDir() { return RepositoryDataDir(); }

inline std::shared_ptr<const ContactGeometry> Part(const geometry::TriangleMesh& mesh) {
  return std::make_shared<const ContactGeometry>(geometry::Polyhedron::FromMesh(mesh));
}
inline std::shared_ptr<const ContactGeometry> BoxPart(const Vector3d& size) {
  return Part(geometry::MakeBoxMesh(size));
}
inline std::shared_ptr<const ContactGeometry> FilePart(const std::string& relative,
                                                       double scale = 1.0) {
  return Part(geometry::LoadTriangleMesh(DataDir() / relative, scale));
}

// Largest distance between the corners of A (its bounding box's) at two poses.
inline double PoseDistance(const ControllerModel& m, const Pose& X0, const Pose& X1) {
  double d = 0.0;
  for (const Vector3d& p : m.anchors_A()) d = std::max(d, (X0 * p - X1 * p).norm());
  return d;
}

inline Pose At(const Vector3d& p, const Matrix3d& R = Matrix3d::Identity()) {
  Pose X = Pose::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

// X rotated by `angle` about the line through p_W along axis_W (all in W).
inline Pose RotatedAbout(const Pose& X, const Vector3d& p_W, const Vector3d& axis_W, double angle) {
  Pose R = Pose::Identity();
  R.linear() = AngleAxisd(angle, axis_W.normalized()).toRotationMatrix();
  return Eigen::Translation3d(p_W) * R * Eigen::Translation3d(-p_W) * X;
}

// The face of part g (placed at X_WG) whose outward normal in W is n_W (and whose plane holds
// p_W, when given).
inline ElementRef FaceWithNormal(const ContactGeometry& g, const Pose& X_WG, const Vector3d& n_W,
                                 const Vector3d* p_W = nullptr) {
  const auto& faces = g.poly().faces();
  for (size_t f = 0; f < faces.size(); ++f) {
    const Vector3d n = X_WG.linear() * faces[f].normal_P;
    if (n.dot(n_W.normalized()) < 1 - 1e-9) continue;
    if (p_W) {
      const Vector3d p_G = X_WG.inverse() * *p_W;
      if (std::abs(faces[f].normal_P.dot(p_G) - faces[f].offset) > 1e-9) continue;
    }
    return {ElementKind::kFace, static_cast<int>(f)};
  }
  throw Error(ErrorCode::kInternal, "test: no face with that normal");
}

// The edge of g between its faces with W normals n1 and n2.
inline ElementRef EdgeBetween(const ContactGeometry& g, const Pose& X_WG, const Vector3d& n1,
                              const Vector3d& n2) {
  const int f1 = FaceWithNormal(g, X_WG, n1).index, f2 = FaceWithNormal(g, X_WG, n2).index;
  const auto& edges = g.poly().edges();
  for (size_t e = 0; e < edges.size(); ++e) {
    if ((edges[e].face_left == f1 && edges[e].face_right == f2) ||
        (edges[e].face_left == f2 && edges[e].face_right == f1)) {
      return {ElementKind::kEdge, static_cast<int>(e)};
    }
  }
  throw Error(ErrorCode::kInternal, "test: no edge between those faces");
}

// The vertex of g (at X_WG) nearest p_W.
inline ElementRef NearestVertex(const ContactGeometry& g, const Pose& X_WG, const Vector3d& p_W) {
  int best = -1;
  double d = std::numeric_limits<double>::infinity();
  for (size_t v = 0; v < g.poly().vertices().size(); ++v) {
    const double dv = (X_WG * g.poly().vertices()[v].p_P - p_W).norm();
    if (dv < d) d = dv, best = static_cast<int>(v);
  }
  return {ElementKind::kVertex, best};
}

// End points of an edge of g in W.
inline void EdgeEnds(const ContactGeometry& g, const Pose& X_WG, ElementRef e, Vector3d* p0,
                     Vector3d* p1) {
  const auto& edge = g.poly().edges()[e.index];
  *p0 = X_WG * g.poly().vertices()[edge.v0].p_P;
  *p1 = X_WG * g.poly().vertices()[edge.v1].p_P;
}

// A slab [lo, hi] with a box standing on its top face: x in [b_lo.x, b_hi.x], y in
// [b_lo.y, b_hi.y], from the slab's top (hi.z) up to b_hi.z. The box's footprint must lie
// strictly inside the slab's top. 28 outward counter-clockwise triangles, one closed solid.
inline geometry::TriangleMesh MakeBlockOnSlab(const Vector3d& lo, const Vector3d& hi,
                                              const Vector3d& b_lo, const Vector3d& b_hi) {
  geometry::TriangleMesh m;
  m.source = "block on slab";
  auto add = [&](double x, double y, double z) {
    m.vertices_P.emplace_back(x, y, z);
    return static_cast<int>(m.vertices_P.size()) - 1;
  };
  const double Z1 = hi.z();
  int b[4], t[4], in[4], k[4];
  const double X[4] = {lo.x(), hi.x(), hi.x(), lo.x()}, Y[4] = {lo.y(), lo.y(), hi.y(), hi.y()};
  const double x[4] = {b_lo.x(), b_hi.x(), b_hi.x(), b_lo.x()};
  const double y[4] = {b_lo.y(), b_lo.y(), b_hi.y(), b_hi.y()};
  for (int i = 0; i < 4; ++i) b[i] = add(X[i], Y[i], lo.z());
  for (int i = 0; i < 4; ++i) t[i] = add(X[i], Y[i], Z1);
  for (int i = 0; i < 4; ++i) in[i] = add(x[i], y[i], Z1);
  for (int i = 0; i < 4; ++i) k[i] = add(x[i], y[i], b_hi.z());
  auto tri = [&](int p, int q, int r) { m.triangles.push_back({p, q, r}); };
  tri(b[0], b[3], b[2]);
  tri(b[0], b[2], b[1]);
  for (int i = 0; i < 4; ++i) {
    const int j = (i + 1) % 4;
    tri(b[i], b[j], t[j]);  // slab sides
    tri(b[i], t[j], t[i]);
    tri(t[i], t[j], in[j]);  // slab top, a ring around the block
    tri(t[i], in[j], in[i]);
    tri(in[i], in[j], k[j]);  // block sides
    tri(in[i], k[j], k[i]);
  }
  tri(k[0], k[1], k[2]);
  tri(k[0], k[2], k[3]);
  return m;
}

// A slab with a roof over it, open toward +x, +y and -y: the C-shaped profile of a floor
// (x in [x0, x1], z in [z0, 0]), a back wall (x in [x0, x_wall], up to the roof) and a roof
// (z in [h, h_top]), extruded along y over [-w, w]. 28 outward counter-clockwise triangles.
inline geometry::TriangleMesh MakeRoofedSlab(double x0, double x1, double x_wall, double z0,
                                             double h, double h_top, double w) {
  geometry::TriangleMesh m;
  m.source = "roofed slab";
  // The profile in the x-z plane, counter-clockwise seen from -y.
  const double P[8][2] = {{x0, z0},    {x1, z0}, {x1, 0.0},   {x_wall, 0.0},
                          {x_wall, h}, {x1, h},  {x1, h_top}, {x0, h_top}};
  for (const double y : {-w, w}) {
    for (const auto& p : P) m.vertices_P.emplace_back(p[0], y, p[1]);
  }
  auto tri = [&](int p, int q, int r) { m.triangles.push_back({p, q, r}); };
  const int caps[6][3] = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 7}, {4, 5, 6}, {4, 6, 7}};
  for (const auto& c : caps) {
    tri(c[0], c[1], c[2]);              // y = -w, facing -y
    tri(8 + c[0], 8 + c[2], 8 + c[1]);  // y = +w, facing +y
  }
  for (int i = 0; i < 8; ++i) {
    const int j = (i + 1) % 8;
    tri(i, 8 + j, j);  // the side through profile edge i -> j, facing out of the profile
    tri(i, 8 + i, 8 + j);
  }
  return m;
}

// ---- The held A: the Kuka 361 ----

using robot::testing::Kuka361;
using robot::testing::ReadFile;

// The Kuka 361 with the limits of joint `joint` (0-based) replaced by [lower, upper].
inline robot::RobotModel Kuka361WithLimits(int joint, double lower, double upper) {
  const std::filesystem::path urdf = DataDir() / "robots/kuka361/kuka361.urdf";
  std::string text = ReadFile(urdf);
  const size_t at = text.find("<joint name=\"joint_" + std::to_string(joint + 1) + "\"");
  const size_t limit = text.find("<limit lower=\"", at);
  const size_t effort = text.find("effort=", limit);
  if (at == std::string::npos || limit == std::string::npos || effort == std::string::npos) {
    throw Error(ErrorCode::kInternal, "test: joint limit not found in the URDF");
  }
  std::ostringstream repl;
  repl.precision(17);
  repl << "<limit lower=\"" << lower << "\" upper=\"" << upper << "\" ";
  text.replace(limit, effort - limit, repl.str());
  return robot::RobotModel::FromUrdfString(text, urdf.parent_path(), {}, "kuka361 (test limits)");
}

// The grasp: A's frame 0.2 m beyond the flange along the tool axis, with the tool's axes.
inline Pose KukaGrasp() { return At({0, 0, 0.2}); }

// A pointing "down" (the tool's z along -z of W): A's pose for a part whose frame should sit at
// p_W with rotation R_W relative to that down-pointing orientation.
inline Pose DownAt(const Vector3d& p_W, const Matrix3d& R_W = Matrix3d::Identity()) {
  return At(p_W, R_W * AngleAxisd(M_PI, Vector3d::UnitX()).toRotationMatrix());
}

// The IK solution for A at X_WA nearest q_ref (throws when there is none).
inline Eigen::VectorXd SolveHeld(const robot::RobotModel& robot, const Pose& X_WA,
                                 const Pose& X_tip_A, const Eigen::VectorXd& q_ref) {
  robot::RobotWorkspace ws(robot);
  std::mt19937_64 rng(0);
  const robot::IkResult ik = robot::SolveIkForFrame(robot, ws, X_WA, X_tip_A, rng);
  if (ik.solutions.empty()) throw Error(ErrorCode::kInternal, "test: no IK solution");
  return ik.solutions[robot::NearestSolution(ik.solutions, q_ref)];
}

// Elbow up, wrist bent down: the branch the held tests use.
inline Eigen::VectorXd KukaReference() {
  Eigen::VectorXd q(6);
  q << 0.0, 0.4, 1.4, 0.0, 1.3, 0.0;
  return q;
}

// The joint vector that holds A at X_WA on the held tests' Kuka 361 branch.
inline Eigen::VectorXd SolveHeldKuka(const HeldPart& arm, const Pose& X_WA) {
  return SolveHeld(arm.robot(), X_WA, arm.X_tip_A(), KukaReference());
}

// ---- The held A: the Franka Panda (7 joints) ----

// The Panda from data/robots/franka_panda (no hand), its chain from panda_link0 to the flange
// panda_link8.
inline const robot::RobotModel& Panda() {
  static const robot::RobotModel model = [] {
    robot::RobotLoadOptions options;
    options.tip_link = "panda_link8";
    return robot::RobotModel::FromUrdfFile(DataDir() / "robots/franka_panda/panda.urdf", options);
  }();
  return model;
}

// The Panda's "ready" configuration: the flange pointing down about 0.3 m in front of the base.
inline Eigen::VectorXd PandaReady() {
  Eigen::VectorXd q(7);
  q << 0.0, -M_PI / 4, 0.0, -3 * M_PI / 4, 0.0, M_PI / 2, M_PI / 4;
  return q;
}

// The grasp of a part held by the Panda: A's frame 0.1 m beyond the flange (about where a hand
// holds it), with the flange's axes.
inline Pose PandaGrasp() { return At({0, 0, 0.1}); }

}  // namespace cfverify::control::testing
