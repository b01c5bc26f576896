#include "cfverify/graph/generation.h"

#include <cstdio>
#include <map>
#include <numbers>
#include <set>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include "cfverify/common/error.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/contact/neighbours.h"
#include "cfverify/control/relaxation.h"
#include "cfverify/control/test_cases.h"
#include "cfverify/control/test_util.h"

namespace cfverify::graph {
namespace {

using contact::ContactFormation;
using contact::ElementKind;
using contact::ElementRef;
using contact::PcType;
using control::ControllerModel;
using Eigen::AngleAxisd;
using Eigen::Matrix3d;
using Eigen::Vector3d;
namespace ct = control::testing;

constexpr double kPi = std::numbers::pi;

Matrix3d Rot(const Vector3d& axis, double angle) {
  return AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// The six orientations of a cube that put each of its faces down.
std::vector<Matrix3d> SixFacesDown() {
  return {Matrix3d::Identity(),
          Rot(Vector3d::UnitX(), kPi),
          Rot(Vector3d::UnitX(), kPi / 2),
          Rot(Vector3d::UnitX(), -kPi / 2),
          Rot(Vector3d::UnitY(), kPi / 2),
          Rot(Vector3d::UnitY(), -kPi / 2)};
}

void PrintSummary(const char* what, const ContactStateGraph& g, const GenerationStats& s) {
  std::map<std::string, int> by_shape;
  for (const GraphNode& n : g.nodes) {
    std::string shape;
    for (const auto& pc : n.cf.pcs) shape += std::string(contact::PcTypeName(pc.type)) + " ";
    by_shape[shape.empty() ? "(no contact)" : shape]++;
  }
  std::printf(
      "[ %s ] %zu nodes, %zu arcs; seeds settled %d, hypotheses %d, confirmed arcs %d, "
      "steps %d, %.3f s (relaxations %.3f s)\n",
      what, g.nodes.size(), g.arcs.size(), s.seeds_settled, s.hypotheses, s.confirmed_arcs,
      s.relaxation_steps, s.seconds, s.relaxation_seconds);
  for (const auto& [shape, n] : by_shape) std::printf("    %3d x %s\n", n, shape.c_str());
}

// Every node's configuration re-classifies to its CF, without penetration; every arc joins a
// CF to a less constrained neighbour; each CF appears once; the free state is there.
void ExpectConsistent(const ControllerModel& m, const ContactStateGraph& g) {
  std::set<std::string> cfs;
  for (size_t i = 0; i < g.nodes.size(); ++i) {
    const GraphNode& n = g.nodes[i];
    EXPECT_EQ(n.id, static_cast<int>(i));
    EXPECT_TRUE(cfs.insert(n.cf.ToString()).second) << "duplicate " << n.cf.ToString();
    const contact::ContactResult r = contact::DetectContacts(m.a(), m.b(), n.X_BA, Pose::Identity(),
                                                             {m.params().contact_tolerance, false});
    EXPECT_FALSE(r.penetrating) << "node " << n.id;
    EXPECT_EQ(r.cf, n.cf) << "node " << n.id << ": " << r.cf.ToString() << " vs "
                          << n.cf.ToString();
  }
  int free_nodes = 0;
  for (const GraphNode& n : g.nodes) free_nodes += n.cf.empty() ? 1 : 0;
  EXPECT_EQ(free_nodes, 1);
  for (const GraphArc& a : g.arcs) {
    ASSERT_GE(a.from, 0);
    ASSERT_LT(a.from, static_cast<int>(g.nodes.size()));
    ASSERT_GE(a.to, 0);
    ASSERT_LT(a.to, static_cast<int>(g.nodes.size()));
    EXPECT_TRUE(
        contact::IsLessConstrainedNeighbour(m.a(), m.b(), g.nodes[a.from].cf, g.nodes[a.to].cf))
        << a.from << " -> " << a.to;
  }
}

// Graphs equal node for node (CF and configuration bit for bit) and arc for arc.
void ExpectSameGraph(const ContactStateGraph& x, const ContactStateGraph& y) {
  ASSERT_EQ(x.nodes.size(), y.nodes.size());
  for (size_t i = 0; i < x.nodes.size(); ++i) {
    EXPECT_EQ(x.nodes[i].id, y.nodes[i].id);
    EXPECT_EQ(x.nodes[i].cf, y.nodes[i].cf) << i;
    EXPECT_TRUE(x.nodes[i].X_BA.matrix() == y.nodes[i].X_BA.matrix()) << i;
  }
  EXPECT_EQ(x.arcs, y.arcs);
}

int IdOf(const ContactStateGraph& g, const ContactFormation& cf) {
  for (const GraphNode& n : g.nodes) {
    if (n.cf == cf) return n.id;
  }
  return -1;
}

bool HasArc(const ContactStateGraph& g, int from, int to) {
  for (const GraphArc& a : g.arcs) {
    if (a.from == from && a.to == to) return true;
  }
  return false;
}

// ---- A cube on one large face of B ----

struct CubeOnTable {
  ct::Scene scene = ct::Table();  // 1 m x 1 m x 0.1 m, top face at z = 0.05
  ControllerModel m = ct::Free(scene);
  ElementRef top = ct::FaceWithNormal(m.b(), Pose::Identity(), Vector3d::UnitZ());

  GenerationOptions Options() const {
    GenerationOptions o;
    for (const Matrix3d& R : SixFacesDown()) o.seeds_X_BA.push_back(ct::At({0, 0, 0.11}, R));
    return o;
  }
};

// Counted by hand: the cube's 6 faces, 12 edges and 8 vertices each on B's top face, and the
// free state. The arcs: each face to its 4 edges (24), each edge to its 2 vertices (24).
TEST(Generation, CubeOnALargeFace) {
  CubeOnTable c;
  GenerationOptions o = c.Options();
  o.threads = 2;
  GenerationStats stats;
  const ContactStateGraph g = GenerateGraph(c.m, o, &stats);
  PrintSummary("cube on a face", g, stats);
  ExpectConsistent(c.m, g);
  EXPECT_EQ(stats.seeds_settled, 6);
  std::map<PcType, int> count;
  for (const GraphNode& n : g.nodes) {
    if (n.cf.empty()) continue;
    ASSERT_EQ(n.cf.pcs.size(), 1u) << n.cf.ToString();
    EXPECT_EQ(n.cf.pcs[0].b, c.top) << n.cf.ToString();
    count[n.cf.pcs[0].type]++;
  }
  EXPECT_EQ(g.nodes.size(), 27u);
  EXPECT_EQ(count[PcType::kFaceFace], 6);
  EXPECT_EQ(count[PcType::kEdgeFace], 12);
  EXPECT_EQ(count[PcType::kVertexFace], 8);
  // Each face relaxes to each of its edges, each edge to each of its vertices.
  const auto& poly = c.m.a().poly();
  auto one = [&](PcType type, ElementKind kind, int index) {
    return ct::Cf({{type, {kind, index}, c.top}});
  };
  int relaxing_arcs = 0;
  for (size_t f = 0; f < poly.faces().size(); ++f) {
    const int from = IdOf(g, one(PcType::kFaceFace, ElementKind::kFace, static_cast<int>(f)));
    ASSERT_GE(from, 0);
    for (int e : poly.faces()[f].loops[0].edges) {
      const int to = IdOf(g, one(PcType::kEdgeFace, ElementKind::kEdge, e));
      EXPECT_TRUE(HasArc(g, from, to)) << "f" << f << " -> e" << e;
      relaxing_arcs += HasArc(g, from, to) ? 1 : 0;
    }
  }
  for (size_t e = 0; e < poly.edges().size(); ++e) {
    const int from = IdOf(g, one(PcType::kEdgeFace, ElementKind::kEdge, static_cast<int>(e)));
    ASSERT_GE(from, 0);
    for (int v : {poly.edges()[e].v0, poly.edges()[e].v1}) {
      const int to = IdOf(g, one(PcType::kVertexFace, ElementKind::kVertex, v));
      EXPECT_TRUE(HasArc(g, from, to)) << "e" << e << " -> v" << v;
      relaxing_arcs += HasArc(g, from, to) ? 1 : 0;
    }
  }
  EXPECT_EQ(relaxing_arcs, 48);
  EXPECT_GE(g.arcs.size(), 48u);
}

// The same graph (node ids and configurations bit for bit) for 1 and 2 threads, and for the
// same seed twice.
TEST(Generation, DeterministicForThreadsAndSeed) {
  CubeOnTable c;
  GenerationOptions o = c.Options();
  o.seeds_X_BA.resize(2);
  o.auto_seeds = 2;
  o.seed = 7;
  o.threads = 1;
  const ContactStateGraph one = GenerateGraph(c.m, o);
  o.threads = 2;
  const ContactStateGraph two = GenerateGraph(c.m, o);
  const ContactStateGraph again = GenerateGraph(c.m, o);
  ExpectSameGraph(one, two);
  ExpectSameGraph(two, again);
  EXPECT_EQ(GraphToJson(one), GraphToJson(two));
  EXPECT_EQ(GraphToJson(two), GraphToJson(again));
  // Another seed samples other auto seeds.
  o.seed = 8;
  const ContactStateGraph other = GenerateGraph(c.m, o);
  EXPECT_NE(GraphToJson(other), GraphToJson(two));
}

// Seeds found automatically: poses sampled around B, pressed into it. Each settles in a CF
// whose configuration re-classifies to it; the graph is consistent and passes the graph
// layer's validation.
TEST(Generation, AutoSeedsSettleInContact) {
  CubeOnTable c;
  GenerationOptions o;
  o.auto_seeds = 6;
  o.threads = 2;
  GenerationStats stats;
  const ContactStateGraph g = GenerateGraph(c.m, o, &stats);
  PrintSummary("cube around a table, 6 auto seeds", g, stats);
  EXPECT_GE(stats.seeds_settled, 4);
  ExpectConsistent(c.m, g);
  EXPECT_NO_THROW(ValidateGraph(g, c.m.a(), c.m.b(), {c.m.params().contact_tolerance}));
}

TEST(Generation, InvalidOptionsAndLimits) {
  CubeOnTable c;
  GenerationOptions o = c.Options();
  o.max_nodes = 5;
  EXPECT_THAT([&] { GenerateGraph(c.m, o); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("max_nodes")));
  GenerationOptions none;
  EXPECT_THAT([&] { GenerateGraph(c.m, none); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("auto_seeds")));
  GenerationOptions inside = c.Options();
  inside.seeds_X_BA = {ct::At({0, 0, 0.05})};  // half inside the table
  EXPECT_THAT([&] { GenerateGraph(c.m, inside); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("penetrates")));
  const ControllerModel moved(c.scene.cube, c.scene.b, ct::At({0, 0, 1}));
  EXPECT_THAT([&] { GenerateGraph(moved, c.Options()); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("X_WB = identity")));
  const ct::Scene held = ct::HeldTable();
  const ControllerModel held_model = ct::Held(held);
  EXPECT_THAT([&] { GenerateGraph(held_model, c.Options()); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("free-A")));
}

// Progress reports: one per hypothesis, `done` counting up to the number of hypotheses.
TEST(Generation, ProgressCountsEveryHypothesis) {
  CubeOnTable c;
  GenerationOptions o = c.Options();
  o.seeds_X_BA.resize(1);
  o.threads = 2;
  int calls = 0, last_done = 0, last_total = 0;
  o.progress = [&](int done, int total) {
    ++calls;
    EXPECT_EQ(done, last_done + 1);
    EXPECT_LE(done, total);
    last_done = done;
    last_total = total;
  };
  GenerationStats stats;
  GenerateGraph(c.m, o, &stats);
  EXPECT_EQ(calls, stats.hypotheses);
  EXPECT_EQ(last_total, stats.hypotheses);
}

// ---- A cube in a corner of three mutually perpendicular faces ----

TEST(Generation, CubeInACorner) {
  const ct::Scene scene = ct::Corner(Vector3d::Zero());
  const ControllerModel m = ct::Free(scene);
  GenerationOptions o;
  o.seeds_X_BA = {ct::At({0.05, 0.05, 0.05})};
  o.threads = 2;
  GenerationStats stats;
  const ContactStateGraph g = GenerateGraph(m, o, &stats);
  PrintSummary("cube in a corner", g, stats);
  ExpectConsistent(m, g);
  EXPECT_NO_THROW(ValidateGraph(g, m.a(), m.b(), {m.params().contact_tolerance}));
  ASSERT_FALSE(g.nodes.empty());
  // The seed rests where it was put: three face-face PCs.
  EXPECT_EQ(g.nodes[0].cf.pcs.size(), 3u);
  for (const auto& pc : g.nodes[0].cf.pcs) EXPECT_EQ(pc.type, PcType::kFaceFace);
  // Sliding off one wall, two walls, all three: the 3 two-face and 3 one-face CFs, with arcs
  // from the seed.
  const ContactFormation& seed = g.nodes[0].cf;
  for (size_t drop = 0; drop < 3; ++drop) {
    ContactFormation two;
    ContactFormation one;
    for (size_t k = 0; k < 3; ++k) {
      if (k != drop) two.pcs.push_back(seed.pcs[k]);
    }
    one.pcs.push_back(seed.pcs[drop]);
    const int id2 = IdOf(g, two), id1 = IdOf(g, one);
    EXPECT_GE(id2, 0) << two.ToString();
    EXPECT_GE(id1, 0) << one.ToString();
    EXPECT_TRUE(HasArc(g, 0, id2)) << two.ToString();
  }
  const std::optional<int> free_id = [&]() -> std::optional<int> {
    for (const GraphNode& n : g.nodes) {
      if (n.cf.empty()) return n.id;
    }
    return std::nullopt;
  }();
  ASSERT_TRUE(free_id.has_value());
  EXPECT_TRUE(HasArc(g, 0, *free_id));
}

// ---- The AGH square peg in its block (clearance 0.3536 mm per side) ----

struct PegInHole {
  ct::PegInHole pih;
  ControllerModel m{pih.peg, pih.block, Pose::Identity()};
  GenerationOptions Options() const {
    GenerationOptions o;
    o.seeds_X_BA = {ct::At({pih.clearance, 0, 0}), ct::At({pih.clearance, pih.clearance, 0})};
    o.threads = 2;
    return o;
  }
};

TEST(Generation, PegInHole) {
  PegInHole p;
  ASSERT_NEAR(p.pih.clearance, 0.0003536, 1e-6);
  GenerationStats stats;
  const ContactStateGraph g = GenerateGraph(p.m, p.Options(), &stats);
  PrintSummary("peg in hole", g, stats);
  ExpectConsistent(p.m, g);
  EXPECT_NO_THROW(ValidateGraph(g, p.m.a(), p.m.b(), {p.m.params().contact_tolerance}));
  EXPECT_EQ(stats.seeds_settled, 2);
  // The seeds: one face-face PC against the wall, two in the corner.
  ASSERT_GE(g.nodes.size(), 2u);
  EXPECT_EQ(g.nodes[0].cf.pcs.size(), 1u);
  EXPECT_EQ(g.nodes[1].cf.pcs.size(), 2u);
  EXPECT_GT(g.arcs.size(), g.nodes.size() - 1);
  // Determinism on the peg: 1 thread gives the same file.
  GenerationOptions o1 = p.Options();
  o1.threads = 1;
  EXPECT_EQ(GraphToJson(GenerateGraph(p.m, o1)), GraphToJson(g));
}

// ---- Real parts: the AGH 8-gon peg around its block, automatic seeds ----

// Seeds pressed into a block with a hole slide along its faces, fall into the hole, and
// chatter where a vertex rides on the rim of a face; with adaptive steps (as every scenario
// runs) they slide in long steps. Whatever way a seed ends, the node it gives is a CF its
// configuration gives, without penetration: the graph is consistent and valid.
TEST(Generation, AghPegAroundItsBlockWithAutoSeeds) {
  control::ControllerParams p;
  p.adaptive_steps = true;
  const ControllerModel m(ct::FilePart("parts/agh_peg_hole/8gon_peg.stl", 0.001),
                          ct::FilePart("parts/agh_peg_hole/8gon_box_t5mm.stl", 0.001),
                          Pose::Identity(), p);
  GenerationOptions o;
  o.auto_seeds = 12;
  o.threads = 2;
  GenerationStats stats;
  const ContactStateGraph g = GenerateGraph(m, o, &stats);
  PrintSummary("AGH 8-gon peg around its block, 12 auto seeds", g, stats);
  ExpectConsistent(m, g);
  EXPECT_NO_THROW(ValidateGraph(g, m.a(), m.b(), {m.params().contact_tolerance}));
  EXPECT_GE(stats.seeds_settled, 9);
  EXPECT_GT(g.nodes.size(), static_cast<size_t>(stats.seeds_settled) / 2);
}

}  // namespace
}  // namespace cfverify::graph
