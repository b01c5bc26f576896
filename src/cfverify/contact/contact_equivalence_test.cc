// The contact query against its brute-force reference (internal::QueryPath::kReference: all of
// A moved and boxed, every vertex tested, one nearest-element search per vertex and edge) on
// seeded random poses near contact: the same CF, ECs, penetration, distance and closest
// elements, whichever path each step takes. Consecutive queries share a workspace and move A
// a little or jump far, so that what a query leaves in the workspace is reused or stale; the
// queries with candidate reuse (ContactOptions::reuse_skin) keep their pairs across them.
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cfverify/common/data_dir.h"
#include "cfverify/common/error.h"
#include "cfverify/contact/detector_internal.h"
#include "cfverify/geometry/triangle_mesh.h"

namespace cfverify::contact {
namespace {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using internal::QueryPath;

const std::string kData = RepositoryDataDir().string();

std::unique_ptr<ContactGeometry> Load(const std::string& relative, double scale) {
  return std::make_unique<ContactGeometry>(
      geometry::Polyhedron::FromMesh(geometry::LoadTriangleMesh(kData + relative, scale)));
}

// An icosphere of radius r: 20 * 4^levels triangles, each its own face.
std::unique_ptr<ContactGeometry> Icosphere(double r, int levels) {
  return std::make_unique<ContactGeometry>(
      geometry::Polyhedron::FromMesh(geometry::MakeIcosphereMesh(r, levels)));
}

Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

// A point of a part's surface: a vertex, an edge's midpoint or a face's centroid.
Vector3d SurfacePoint(const ContactGeometry& g, std::mt19937_64& rng) {
  const auto& poly = g.poly();
  std::uniform_int_distribution<int> kind(0, 2);
  switch (kind(rng)) {
    case 0:
      return poly.vertices()[rng() % poly.vertices().size()].p_P;
    case 1: {
      const auto& e = poly.edges()[rng() % poly.edges().size()];
      return 0.5 * (poly.vertices()[e.v0].p_P + poly.vertices()[e.v1].p_P);
    }
    default:
      return poly.faces()[rng() % poly.faces().size()].centroid_P;
  }
}

// X_BA putting a surface point of A on a surface point of B, A at a random orientation (or an
// axis-aligned one, where faces meet flat), then moved by `offset` along a random direction.
Pose NearContact(const ContactGeometry& a, const ContactGeometry& b, double offset,
                 std::mt19937_64& rng) {
  Pose X = Pose::Identity();
  if (rng() % 3 == 0) {
    // A quarter turn about an axis: faces parallel to B's.
    X.linear() = Eigen::AngleAxisd(0.5 * M_PI * (rng() % 4), Vector3d::Unit(rng() % 3)).matrix();
  } else {
    X.linear() = RandomRotation(rng);
  }
  X.translation() = SurfacePoint(b, rng) - X.linear() * SurfacePoint(a, rng) +
                    offset * RandomRotation(rng).col(0);
  return X;
}

std::string Describe(const ContactResult& r) {
  std::ostringstream out;
  out.precision(17);
  out << r.cf.ToString() << " penetrating " << r.penetrating << " depth " << r.depth << " distance "
      << r.distance << " closest " << r.closest_a.Name() << "-" << r.closest_b.Name();
  for (const ElementaryContact& e : r.ecs) {
    out << "\n  " << EcTypeName(e.type) << " " << e.a.Name() << "-" << e.b.Name() << " at "
        << e.point_W().transpose() << " n " << e.nhat_BA_W.transpose();
  }
  return out.str();
}

bool Near(double x, double y) {
  if (std::isinf(x) || std::isinf(y)) return x == y;
  return std::abs(x - y) <= 1e-12 * std::max({1.0, std::abs(x), std::abs(y)});
}
bool Near(const Vector3d& x, const Vector3d& y) {
  return (x - y).norm() <= 1e-12 * std::max({1.0, x.norm(), y.norm()});
}

// The same answer: identical CF, EC types, elements, order and flags; numbers to 1e-12.
::testing::AssertionResult Same(const ContactResult& r, const ContactResult& ref) {
  auto fail = [&](const std::string& what) {
    return ::testing::AssertionFailure()
           << what << "\n got: " << Describe(r) << "\n reference: " << Describe(ref);
  };
  if (!(r.cf == ref.cf)) return fail("CF");
  if (r.penetrating != ref.penetrating || !Near(r.depth, ref.depth)) return fail("penetration");
  if (!Near(r.distance, ref.distance)) return fail("distance");
  if (!(r.closest_a == ref.closest_a) || !(r.closest_b == ref.closest_b)) return fail("closest");
  if (!r.penetrating &&
      (!Near(r.closest_p_A_W, ref.closest_p_A_W) || !Near(r.closest_p_B_W, ref.closest_p_B_W))) {
    return fail("closest points");
  }
  if (r.ecs.size() != ref.ecs.size()) return fail("EC count");
  for (size_t i = 0; i < r.ecs.size(); ++i) {
    const ElementaryContact& e = r.ecs[i];
    const ElementaryContact& f = ref.ecs[i];
    if (e.type != f.type || !(e.a == f.a) || !(e.b == f.b) || e.pc != f.pc ||
        e.degenerate != f.degenerate || !Near(e.p_A_W, f.p_A_W) || !Near(e.p_B_W, f.p_B_W) ||
        !Near(e.nhat_BA_W, f.nhat_BA_W) || !Near(e.distance, f.distance)) {
      return fail("EC " + std::to_string(i));
    }
  }
  return ::testing::AssertionSuccess();
}

struct Pair {
  std::string name;
  const ContactGeometry* a;
  const ContactGeometry* b;
};

class ContactEquivalence : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    parts_ = new std::map<std::string, std::unique_ptr<ContactGeometry>>();
    auto& p = *parts_;
    p["4gon_peg"] = Load("/parts/agh_peg_hole/4gon_peg.stl", 0.001);
    p["4gon_box"] = Load("/parts/agh_peg_hole/4gon_box_t5mm.stl", 0.001);
    p["8gon_peg"] = Load("/parts/agh_peg_hole/8gon_peg.stl", 0.001);
    p["8gon_box"] = Load("/parts/agh_peg_hole/8gon_box_t5mm.stl", 0.001);
    p["cube"] = Load("/meshes/cube.obj", 1.0);
    p["corner"] = Load("/meshes/corner_block.obj", 1.0);
    p["sphere2"] = Icosphere(0.05, 2);
    p["sphere3"] = Icosphere(0.03, 3);
  }
  static void TearDownTestSuite() { delete parts_; }

  static std::vector<Pair> Pairs() {
    auto& p = *parts_;
    return {{"4gon peg in box", p["4gon_peg"].get(), p["4gon_box"].get()},
            {"8gon peg in box", p["8gon_peg"].get(), p["8gon_box"].get()},
            {"4gon box on peg", p["4gon_box"].get(), p["4gon_peg"].get()},
            {"cube in corner", p["cube"].get(), p["corner"].get()},
            {"corner on cube", p["corner"].get(), p["cube"].get()},
            {"spheres", p["sphere2"].get(), p["sphere3"].get()},
            {"sphere on 8gon box", p["sphere3"].get(), p["8gon_box"].get()},
            {"peg on sphere", p["4gon_peg"].get(), p["sphere2"].get()}};
  }

  // Runs `count` queries of a pair, each path with its own workspace kept from query to query,
  // and compares them with the reference. Offsets in tolerances: from touching to far apart or
  // deep in; with probability `small_steps` a query only nudges the previous pose.
  // Returns the reused queries' workspace, for its statistics.
  static ContactWorkspace Compare(const Pair& pair, int count, double small_steps,
                                  std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double tol = DefaultTolerance(*pair.a, *pair.b);
    ContactWorkspace ws_ref, ws_auto, ws_sub, ws_reuse;
    ContactResult ref, got_auto, got_sub, got_reuse;
    Pose X = NearContact(*pair.a, *pair.b, 0.0, rng);
    for (int i = 0; i < count; ++i) {
      if (u(rng) < small_steps) {
        // A nudge of up to a few tolerances.
        Pose step = Pose::Identity();
        step.linear() = Eigen::AngleAxisd(tol / pair.a->poly().size() * (u(rng) - 0.5),
                                          RandomRotation(rng).col(0))
                            .matrix();
        step.translation() = 3.0 * tol * u(rng) * RandomRotation(rng).col(0);
        X = X * step;
      } else {
        const double offsets[] = {0.0, 0.3, 1.0, 3.0, 30.0, 1e3, -0.5, -3.0, -100.0};
        X = NearContact(*pair.a, *pair.b, offsets[rng() % 9] * tol, rng);
      }
      ContactOptions options;
      options.compute_distance = rng() % 4 != 0;
      if (rng() % 5 == 0) options.tolerance = tol * (0.5 + 2.0 * u(rng));
      // A random world frame for B.
      Pose X_WB = Pose::Identity();
      if (rng() % 2 == 0) {
        X_WB.linear() = RandomRotation(rng);
        X_WB.translation() = Vector3d(0.1, -0.2, 0.3);
      }
      internal::DetectContactsBy(QueryPath::kReference, *pair.a, *pair.b, X_WB * X, X_WB, options,
                                 ws_ref, ref);
      internal::DetectContactsBy(QueryPath::kAuto, *pair.a, *pair.b, X_WB * X, X_WB, options,
                                 ws_auto, got_auto);
      internal::DetectContactsBy(QueryPath::kSublinear, *pair.a, *pair.b, X_WB * X, X_WB, options,
                                 ws_sub, got_sub);
      // Reuse with two skins on one workspace (its two slots), as a controller's contact
      // check and neighbour list do, on either path.
      ContactOptions reuse = options;
      reuse.reuse_skin = (rng() % 2 == 0 ? 2.0 : 20.0) * tol;
      internal::DetectContactsBy(rng() % 2 == 0 ? QueryPath::kAuto : QueryPath::kSublinear, *pair.a,
                                 *pair.b, X_WB * X, X_WB, reuse, ws_reuse, got_reuse);
      EXPECT_TRUE(Same(got_auto, ref)) << pair.name << " query " << i << " (auto)";
      EXPECT_TRUE(Same(got_sub, ref)) << pair.name << " query " << i << " (sublinear)";
      EXPECT_TRUE(Same(got_reuse, ref)) << pair.name << " query " << i << " (reuse)";
      if (::testing::Test::HasFailure()) break;
    }
    return ws_reuse;
  }

  static std::map<std::string, std::unique_ptr<ContactGeometry>>* parts_;
};
std::map<std::string, std::unique_ptr<ContactGeometry>>* ContactEquivalence::parts_ = nullptr;

TEST_F(ContactEquivalence, SameAnswersOnJumpsBetweenPosesNearContact) {
  std::uint64_t seed = 1;
  for (const Pair& pair : Pairs()) Compare(pair, 400, 0.0, seed++);
}

TEST_F(ContactEquivalence, SameAnswersOnSmallStepsAndJumps) {
  std::uint64_t seed = 100;
  for (const Pair& pair : Pairs()) {
    const ContactWorkspace ws = Compare(pair, 400, 0.8, seed++);
    // Nudges of a few tolerances stay within a skin of 20 tolerances for several queries,
    // so most queries reuse pairs (and a jump always rebuilds them).
    EXPECT_GT(ws.reuse_hits, 100u) << pair.name;
    EXPECT_GT(ws.reuse_builds, 40u) << pair.name;
  }
}

TEST_F(ContactEquivalence, ReusedPairsAreNeverTakenForAnotherPartsOrTolerance) {
  // One workspace, queries with reuse on random pairs of parts (and on copies of a part, which
  // are the same elements) at random tolerances: each answer is the reference's.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<Pair> pairs = Pairs();
  const ContactGeometry peg_copy = *(*parts_)["4gon_peg"];
  ContactWorkspace shared, own;
  ContactResult got, ref;
  for (int i = 0; i < 600; ++i) {
    Pair pair = pairs[rng() % pairs.size()];
    if (pair.a == (*parts_)["4gon_peg"].get() && rng() % 2 == 0) pair.a = &peg_copy;
    const double tol = DefaultTolerance(*pair.a, *pair.b);
    const Pose X = NearContact(*pair.a, *pair.b, (rng() % 3) * tol, rng);
    ContactOptions options;
    options.tolerance = rng() % 2 == 0 ? tol : 2.0 * tol;
    options.reuse_skin = 5.0 * tol;
    internal::DetectContactsBy(QueryPath::kAuto, *pair.a, *pair.b, X, Pose::Identity(), options,
                               shared, got);
    options.reuse_skin = 0.0;
    internal::DetectContactsBy(QueryPath::kReference, *pair.a, *pair.b, X, Pose::Identity(),
                               options, own, ref);
    ASSERT_TRUE(Same(got, ref)) << pair.name << " query " << i;
  }
}

TEST_F(ContactEquivalence, AQueryWithABadSkinIsRefused) {
  const ContactGeometry& a = *(*parts_)["cube"];
  const ContactGeometry& b = *(*parts_)["corner"];
  ContactWorkspace ws;
  ContactResult r;
  for (const double skin : {-1e-3, std::nan(""), HUGE_VAL}) {
    ContactOptions options;
    options.reuse_skin = skin;
    EXPECT_THROW(DetectContacts(a, b, Pose::Identity(), Pose::Identity(), options, ws, r), Error)
        << skin;
  }
}

TEST_F(ContactEquivalence, OneWorkspaceAcrossPairsOfPartsGivesTheSameAnswers) {
  // Stamps left by a query on other parts (larger or smaller) must not leak into the next.
  std::mt19937_64 rng(7);
  ContactWorkspace shared, own;
  ContactResult got, ref;
  const std::vector<Pair> pairs = Pairs();
  for (int i = 0; i < 400; ++i) {
    const Pair& pair = pairs[rng() % pairs.size()];
    const double tol = DefaultTolerance(*pair.a, *pair.b);
    const Pose X = NearContact(*pair.a, *pair.b, (rng() % 3) * tol, rng);
    internal::DetectContactsBy(QueryPath::kSublinear, *pair.a, *pair.b, X, Pose::Identity(), {},
                               shared, got);
    internal::DetectContactsBy(QueryPath::kReference, *pair.a, *pair.b, X, Pose::Identity(), {},
                               own, ref);
    ASSERT_TRUE(Same(got, ref)) << pair.name << " query " << i;
  }
}

TEST_F(ContactEquivalence, APartDeepInsideTheOtherIsMeasuredInFull) {
  // No surface pair is near: one containment test per piece, then every vertex is measured.
  const ContactGeometry& small = *(*parts_)["sphere3"];
  const ContactGeometry& large = *(*parts_)["sphere2"];
  Pose shifted = Pose::Identity();
  shifted.translation() = Vector3d(0.005, 0.0, 0.0);
  for (const Pose& X : {shifted, Pose::Identity()}) {
    ContactWorkspace ws;
    ContactResult got, ref;
    for (const bool swap : {false, true}) {
      const ContactGeometry& a = swap ? large : small;
      const ContactGeometry& b = swap ? small : large;
      internal::DetectContactsBy(QueryPath::kSublinear, a, b, X, Pose::Identity(), {}, ws, got);
      internal::DetectContactsBy(QueryPath::kReference, a, b, X, Pose::Identity(), {}, ws, ref);
      EXPECT_TRUE(got.penetrating);
      EXPECT_TRUE(Same(got, ref));
    }
  }
}

}  // namespace
}  // namespace cfverify::contact
