// Properties of contact detection on seeded random poses (docs/contacts.md): the answer does not
// depend on the frame it is asked in, on which part is called A, on perturbations far below the
// tolerance, and its distances agree with FCL's on the same meshes.
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <fcl/fcl.h>
#include <gtest/gtest.h>

#include "cfverify/common/data_dir.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/geometry/triangle_mesh.h"

namespace cfverify::contact {
namespace {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

const std::string kData = RepositoryDataDir().string();

struct Part {
  geometry::TriangleMesh mesh;
  ContactGeometry geometry;
  explicit Part(geometry::TriangleMesh m)
      : mesh(m), geometry(geometry::Polyhedron::FromMesh(std::move(m))) {}
};

Part Box(const Vector3d& size) { return Part(geometry::MakeBoxMesh(size)); }
Part File(const std::string& relative, double scale) {
  return Part(geometry::LoadTriangleMesh(kData + relative, scale));
}

Pose At(const Vector3d& p, const Matrix3d& R = Matrix3d::Identity()) {
  Pose X = Pose::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

// A small rigid perturbation: translation and rotation angle of `size` (m, rad).
Pose Perturbation(std::mt19937_64& rng, double size) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Vector3d axis = Vector3d(u(rng), u(rng), u(rng)).normalized();
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(size * u(rng), axis).toRotationMatrix();
  X.translation() = size * Vector3d(u(rng), u(rng), u(rng));
  return X;
}

// The same contact seen with the parts' roles swapped: A's element second, types mirrored.
PcType Mirrored(PcType t) {
  switch (t) {
    case PcType::kFaceEdge:
      return PcType::kEdgeFace;
    case PcType::kEdgeFace:
      return PcType::kFaceEdge;
    case PcType::kFaceVertex:
      return PcType::kVertexFace;
    case PcType::kVertexFace:
      return PcType::kFaceVertex;
    case PcType::kEdgeVertex:
      return PcType::kVertexEdge;
    case PcType::kVertexEdge:
      return PcType::kEdgeVertex;
    default:
      return t;  // face-face, edge-edge (both kinds), vertex-vertex
  }
}

ContactFormation Swapped(const ContactFormation& cf) {
  ContactFormation out;
  for (const PrincipalContact& pc : cf.pcs) out.pcs.push_back({Mirrored(pc.type), pc.b, pc.a});
  out.Canonicalize();
  return out;
}

// Poses of A touching B generically: A at a random orientation above B, lowered by its
// separation so that it touches B at distance 0 (usually at one vertex or edge).
struct Scene {
  const Part* a;
  const Part* b;
  Pose X_BA;
};

std::vector<Scene> RandomTouchingScenes(const Part& a, const Part& b, const Vector3d& above,
                                        int count, std::mt19937_64& rng) {
  std::vector<Scene> scenes;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  while (static_cast<int>(scenes.size()) < count) {
    const Pose X =
        At(above + 0.2 * above.norm() * Vector3d(u(rng), u(rng), 0.0), RandomRotation(rng));
    const ContactResult apart = DetectContacts(a.geometry, b.geometry, X, Pose::Identity());
    if (apart.in_contact() || apart.penetrating) continue;
    // Lower along the closest points' direction by the separation.
    const Vector3d dir = (apart.closest_p_B_W - apart.closest_p_A_W).normalized();
    Pose touching = X;
    touching.translation() += apart.distance * dir;
    scenes.push_back({&a, &b, touching});
  }
  return scenes;
}

std::string Describe(const ContactResult& r) {
  std::ostringstream out;
  out << r.cf.ToString();
  for (const ElementaryContact& e : r.ecs) {
    out << "\n  " << EcTypeName(e.type) << " " << e.a.Name() << "-" << e.b.Name() << " at "
        << e.point_W().transpose() << " n " << e.nhat_BA_W.transpose();
  }
  return out.str();
}

class ContactProperties : public ::testing::Test {
 protected:
  Part cube_ = Box(Vector3d::Constant(0.1));
  Part table_ = Box(Vector3d(1.0, 1.0, 0.1));
  Part peg_ = File("/parts/agh_peg_hole/4gon_peg.stl", 0.001);
  Part block_ = File("/parts/agh_peg_hole/4gon_box_t5mm.stl", 0.001);
  Part corner_ = File("/meshes/corner_block.obj", 1.0);

  // Hand-placed contact states (docs/contacts.md examples) plus random touching poses.
  std::vector<Scene> Scenes(std::mt19937_64& rng) {
    std::vector<Scene> s = {
        {&cube_, &table_, At({0.1, 0.0, 0.1})},             // face-face
        {&cube_, &table_, At({0.5, 0.0, 0.1})},             // over the table's edge
        {&cube_, &corner_, At(Vector3d::Constant(0.05))},   // three face-face
        {&peg_, &block_, At({0.0003536, 0.0, 0.0})},        // against a wall
        {&peg_, &block_, At({0.0003536, 0.0003536, 0.0})},  // in a corner
        {&peg_, &block_, At({0.010, 0.0, 0.075})},          // on the rim
    };
    for (const Scene& r : RandomTouchingScenes(cube_, table_, {0, 0, 0.3}, 15, rng)) s.push_back(r);
    for (const Scene& r : RandomTouchingScenes(peg_, block_, {0, 0, 0.15}, 15, rng)) {
      s.push_back(r);
    }
    return s;
  }
};

TEST_F(ContactProperties, SymmetricUnderSwappingAAndB) {
  std::mt19937_64 rng(101);
  for (const Scene& s : Scenes(rng)) {
    const ContactResult ab = DetectContacts(s.a->geometry, s.b->geometry, s.X_BA, Pose::Identity());
    const ContactResult ba = DetectContacts(s.b->geometry, s.a->geometry, Pose::Identity(), s.X_BA);
    ASSERT_TRUE(ab.in_contact()) << "scene at " << s.X_BA.translation().transpose();
    EXPECT_EQ(ba.cf, Swapped(ab.cf)) << ab.cf.ToString() << " swapped gives " << ba.cf.ToString();
    EXPECT_EQ(ab.penetrating, ba.penetrating);
    ASSERT_EQ(ab.ecs.size(), ba.ecs.size()) << ab.cf.ToString();
    // Every EC of one answer is an EC of the other: same point, opposite normal. (Where a
    // vertex of A meets a vertex of B, as in the corner, the EC may be named after either.)
    for (const ElementaryContact& e : ab.ecs) {
      bool found = false;
      for (const ElementaryContact& f : ba.ecs) {
        found = found || ((f.point_W() - e.point_W()).norm() < 1e-9 &&
                          (f.nhat_BA_W + e.nhat_BA_W).norm() < 1e-9);
      }
      EXPECT_TRUE(found) << "EC " << e.a.Name() << "-" << e.b.Name() << " of " << ab.cf.ToString()
                         << " has no mirror image; at " << e.point_W().transpose() << " n "
                         << e.nhat_BA_W.transpose() << " swapped: " << Describe(ba);
    }
  }
}

TEST_F(ContactProperties, InvariantUnderRigidMotionOfBoth) {
  std::mt19937_64 rng(102);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (const Scene& s : Scenes(rng)) {
    const ContactResult ref =
        DetectContacts(s.a->geometry, s.b->geometry, s.X_BA, Pose::Identity());
    for (int trial = 0; trial < 5; ++trial) {
      const Pose X_WB = At({u(rng), u(rng), u(rng)}, RandomRotation(rng));
      const ContactResult r = DetectContacts(s.a->geometry, s.b->geometry, X_WB * s.X_BA, X_WB);
      EXPECT_EQ(r.cf, ref.cf) << r.cf.ToString() << " vs " << ref.cf.ToString();
      EXPECT_EQ(r.penetrating, ref.penetrating);
      EXPECT_NEAR(r.distance, ref.distance, 1e-9);
      EXPECT_EQ(r.ecs.size(), ref.ecs.size());
    }
  }
}

TEST_F(ContactProperties, StableUnderPerturbationsFarBelowTheTolerance) {
  std::mt19937_64 rng(103);
  for (const Scene& s : Scenes(rng)) {
    const ContactResult ref =
        DetectContacts(s.a->geometry, s.b->geometry, s.X_BA, Pose::Identity());
    // 1e-3 of the tolerance, as a translation and as an angle over A's size.
    const double size = 1e-3 * ref.tolerance / s.a->geometry.poly().size();
    for (int trial = 0; trial < 10; ++trial) {
      Pose X = s.X_BA * Perturbation(rng, size);
      X.translation() += 1e-3 * ref.tolerance * RandomRotation(rng).col(0);
      const ContactResult r = DetectContacts(s.a->geometry, s.b->geometry, X, Pose::Identity());
      EXPECT_EQ(r.cf, ref.cf) << r.cf.ToString() << " vs " << ref.cf.ToString() << " at "
                              << s.X_BA.translation().transpose();
      EXPECT_EQ(r.penetrating, ref.penetrating);
    }
  }
}

std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> FclModel(const geometry::TriangleMesh& mesh) {
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Vector3d> points(mesh.vertices_P.begin(), mesh.vertices_P.end());
  std::vector<fcl::Triangle> triangles;
  for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  model->beginModel();
  model->addSubModel(points, triangles);
  model->endModel();
  return model;
}

TEST_F(ContactProperties, DistanceAgreesWithFcl) {
  struct Pair {
    const Part* a;
    const Part* b;
    Vector3d centre;  // around which A is placed
    double spread;    // m
  };
  const std::vector<Pair> pairs = {
      {&cube_, &table_, {0, 0, 0.2}, 0.3},
      {&peg_, &block_, {0, 0, 0.12}, 0.08},
      {&cube_, &corner_, {0.15, 0.15, 0.15}, 0.1},
  };
  std::mt19937_64 rng(104);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int compared = 0;
  for (const Pair& p : pairs) {
    fcl::CollisionObjectd fa(FclModel(p.a->mesh)), fb(FclModel(p.b->mesh));
    for (int trial = 0; trial < 40; ++trial) {
      const Pose X_BA =
          At(p.centre + p.spread * Vector3d(u(rng), u(rng), u(rng)), RandomRotation(rng));
      const ContactResult r = DetectContacts(p.a->geometry, p.b->geometry, X_BA, Pose::Identity());
      fa.setTransform(X_BA);
      fb.setTransform(fcl::Transform3d::Identity());
      fcl::DistanceRequestd request;
      request.enable_nearest_points = true;
      fcl::DistanceResultd result;
      fcl::distance(&fa, &fb, request, result);
      if (result.min_distance <= 2 * r.tolerance) {
        // Touching or overlapping for FCL: ours must not call them apart by more.
        EXPECT_LE(r.distance, 3 * r.tolerance);
        continue;
      }
      ASSERT_FALSE(r.in_contact() || r.penetrating)
          << "FCL finds " << result.min_distance << " m apart";
      EXPECT_NEAR(r.distance, result.min_distance, 1e-9 + 1e-9 * result.min_distance);
      ++compared;
    }
  }
  EXPECT_GT(compared, 60);  // most random poses are apart
}

}  // namespace
}  // namespace cfverify::contact
