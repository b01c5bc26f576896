// The contact-query scenes shared by bench_contacts and count_contact_queries: pairs of parts
// and poses near their contact states.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "cfverify/common/data_dir.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/geometry/triangle_mesh.h"

namespace cfverify::bench {

using contact::ContactGeometry;
using Eigen::AngleAxisd;
using Eigen::Vector3d;
using geometry::Polyhedron;
using geometry::TriangleMesh;

inline const std::string kData = RepositoryDataDir().string();

inline Pose At(const Vector3d& p, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  Pose X = Pose::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

// A pair of parts and poses X_BA near their contact states (touching, and just apart).
struct Scene {
  TriangleMesh mesh_a, mesh_b;
  std::unique_ptr<ContactGeometry> a, b;
  std::vector<Pose> poses;
};

inline Scene MakeScene(TriangleMesh ma, TriangleMesh mb, std::vector<Pose> poses) {
  Scene s;
  s.mesh_a = std::move(ma);
  s.mesh_b = std::move(mb);
  s.a = std::make_unique<ContactGeometry>(Polyhedron::FromMesh(s.mesh_a));
  s.b = std::make_unique<ContactGeometry>(Polyhedron::FromMesh(s.mesh_b));
  s.poses = std::move(poses);
  return s;
}

// A 1 cm cube against the AGH block with a square through-hole (10 faces): on the top face's
// rim, half over the hole, on an edge, against the hole's wall, hovering.
inline Scene& CubeVsHoleBlock() {
  static Scene s = [] {
    const double h = 0.005, top = 0.025, wall = 0.0144957;
    const Eigen::Matrix3d tilt = AngleAxisd(M_PI / 4, Vector3d::UnitX()).toRotationMatrix();
    return MakeScene(
        geometry::MakeBoxMesh(Vector3d::Constant(2 * h)),
        geometry::LoadTriangleMesh(kData + "/parts/agh_peg_hole/4gon_box_t5mm.stl", 0.001),
        {At({0.022, 0.0, top + h}), At({wall, 0.0, top + h}),
         At({0.022, 0.0, top + h * std::sqrt(2.0)}, tilt), At({wall - h, 0.0, 0.0}),
         At({0.022, 0.0, top + h + 1e-3})});
  }();
  return s;
}

// The AGH square peg in its block: against one wall, in a corner, on the rim, entering,
// hovering above the hole.
inline Scene& PegInHole() {
  static Scene s = [] {
    const double c = 0.0003536;
    return MakeScene(
        geometry::LoadTriangleMesh(kData + "/parts/agh_peg_hole/4gon_peg.stl", 0.001),
        geometry::LoadTriangleMesh(kData + "/parts/agh_peg_hole/4gon_box_t5mm.stl", 0.001),
        {At({c, 0, 0}), At({c, c, 0}), At({0.010, 0, 0.075}), At({c, 0, 0.06}),
         At({0, 0, 0.0755})});
  }();
  return s;
}

}  // namespace cfverify::bench
