#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace cfverify::contact {

// A surface element of a polyhedron's B-rep, named "fN", "eN" or "vN".
enum class ElementKind : std::uint8_t { kVertex = 0, kEdge = 1, kFace = 2 };

struct ElementRef {
  ElementKind kind = ElementKind::kVertex;
  int index = -1;

  std::string Name() const;  // "f3"
  // A total order (vertices, then edges, then faces; by index) for canonical sets.
  std::uint32_t Key() const { return (static_cast<std::uint32_t>(kind) << 28) | index; }
  friend bool operator==(const ElementRef&, const ElementRef&) = default;
};

// Parses "f3", "e12", "v0". Throws Error(kInvalidArgument) otherwise.
ElementRef ParseElementRef(std::string_view name);

// Type of a principal contact, A's element first. The first six are the non-degenerate types
// of the paper's Fig. 1; the last four are degenerate.
enum class PcType : std::uint8_t {
  kFaceFace,
  kFaceEdge,
  kEdgeFace,
  kFaceVertex,
  kVertexFace,
  kEdgeEdgeCross,     // two edges crossing at a point
  kEdgeEdgeParallel,  // degenerate: two edges touching along a segment
  kEdgeVertex,        // degenerate
  kVertexEdge,        // degenerate
  kVertexVertex,      // degenerate
};

// "face-face", "edge-face", ..., "edge-edge" (crossing), "edge-edge-parallel", "vertex-edge".
std::string_view PcTypeName(PcType type);
PcType ParsePcType(std::string_view name);  // throws Error(kInvalidArgument)
bool IsDegenerate(PcType type);
// The independent constraints a PC of this type imposes on A's motion: 3 for face-face; 2 for
// face-edge, edge-face and parallel edges (their contact is a segment); 1 for a point contact.
// It is also the least number of ECs that hold the PC (a segment needs two end points, a
// polygon three corners). A CF's nominal degrees of freedom are 6 minus their sum.
int PcConstraints(PcType type);
PcType PcTypeOf(ElementKind a, ElementKind b, bool parallel_edges);

// A principal contact between element `a` of A and element `b` of B.
struct PrincipalContact {
  PcType type = PcType::kVertexFace;
  ElementRef a;
  ElementRef b;

  std::uint64_t Key() const { return (std::uint64_t{a.Key()} << 32) | b.Key(); }
  friend bool operator==(const PrincipalContact&, const PrincipalContact&) = default;
};

// A contact formation: the set of principal contacts, kept sorted by Key() so that equal sets
// compare equal whatever order they were found in.
struct ContactFormation {
  std::vector<PrincipalContact> pcs;

  void Canonicalize();  // sort and drop duplicates
  bool empty() const { return pcs.empty(); }
  // "{face-face(f3,f0) edge-face(e2,f5)}"; "{}" for no contact.
  std::string ToString() const;
  friend bool operator==(const ContactFormation&, const ContactFormation&) = default;
};

// Parses a CF as ToString writes it: "{face-face(f3,f0) edge-face(e2,f5)}" (the braces may be
// left out; "{}" or "" is no contact), A's element first in each PC. Returns it canonical.
// Throws Error(kInvalidArgument) naming the PC that is malformed, has an unknown type, or whose
// type does not fit its elements' kinds (face-face needs two faces).
ContactFormation ParseContactFormation(std::string_view text);

// Type of an elementary contact (paper, Fig. 3).
enum class EcType : std::uint8_t { kVertexFace, kFaceVertex, kEdgeEdge };
std::string_view EcTypeName(EcType type);

// An elementary contact, in the frame W of the query. p_A_W lies on A, p_B_W on B;
// nhat_BA_W is the unit contact normal pointing from B into A; distance = (p_A - p_B) . nhat,
// positive when apart, negative when penetrating (metres).
struct ElementaryContact {
  EcType type = EcType::kVertexFace;
  ElementRef a;             // A's element of the EC (a vertex, a face or an edge)
  ElementRef b;             // B's element of the EC
  int pc = -1;              // index of the principal contact it belongs to
  bool degenerate = false;  // from a degenerate PC: the normal is a bisector, not a face normal
  Eigen::Vector3d p_A_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_B_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d nhat_BA_W = Eigen::Vector3d::UnitZ();
  double distance = 0.0;

  Eigen::Vector3d point_W() const { return 0.5 * (p_A_W + p_B_W); }
};

}  // namespace cfverify::contact
