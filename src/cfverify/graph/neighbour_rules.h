#pragma once

// Neighbour hypotheses of the graph generator (docs/generation.md, "Neighbour rules"): from a
// contact formation CF_i and the elementary contacts (ECs) found at one CF_i-compliant
// configuration, the CFs CF_j that an instantaneous relaxation motion from that configuration
// could reach. The rules are topological (each PC of CF_i is kept, dropped, or replaced by one
// of its boundary PCs; the choices are combined), then pruned with what the configuration
// shows:
//   1. the ECs CF_j keeps are those of the configuration in the closure of CF_j's PCs (what the
//      relaxation motion keeps, control/relaxation.h); each PC of CF_j needs enough of them to
//      be that PC (face-face 3, edge-face / face-edge / parallel edge-edge 2, the others 1);
//   2. first-order motion: some twist of A keeps every kept EC (zero normal velocity) and
//      breaks every other one (positive normal velocity). By Gordan's theorem this holds
//      exactly when the origin is outside the convex hull of the broken ECs' wrenches
//      projected onto the twists the kept ECs allow; Gilbert's minimum-norm-point iteration
//      decides it and gives the twist as a certificate.
// Every hypothesis satisfies contact::IsLessConstrainedNeighbour(a, b, CF_i, CF_j).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cfverify/common/pose.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/contact/contact_types.h"

namespace cfverify::graph {

// The element itself and its boundary elements: a face, the edges and vertices of its loops; an
// edge, its two vertices; a vertex, itself. Sorted by ElementRef::Key().
std::vector<contact::ElementRef> ClosureOf(const contact::ContactGeometry& g,
                                           contact::ElementRef e);

// The type of a contact between element a of A and element b of B at X_BA: edge-edge is
// parallel by contact::EdgesParallel (the contact detector's rule), crossing otherwise.
contact::PcType PcTypeAt(const contact::ContactGeometry& a, const contact::ContactGeometry& b,
                         contact::ElementRef ea, contact::ElementRef eb, const Pose& X_BA,
                         double tolerance);

// The boundary PCs of `pc`: every (a', b') with a' in the closure of pc.a and b' in the closure
// of pc.b, other than (pc.a, pc.b), typed at X_BA. Vertex-vertex pairs are left out (a point
// contact between two corners: degenerate, no motion keeps it without keeping a larger one).
std::vector<contact::PrincipalContact> BoundaryPcs(const contact::ContactGeometry& a,
                                                   const contact::ContactGeometry& b,
                                                   const contact::PrincipalContact& pc,
                                                   const Pose& X_BA, double tolerance);

// The first-order test (rule 2 above). `ecs` in B's frame (W = B), `kept[k]` whether EC k is
// kept, p_BC the reference point of A, `length` the scale of the torque rows (A's radius).
// Returns a twist [v_C; w] (in B's frame) that keeps the kept ECs and breaks the others to first
// order, or nothing. Fails when nothing is broken.
std::optional<Eigen::Matrix<double, 6, 1>> RelaxingTwist(
    const std::vector<contact::ElementaryContact>& ecs, const std::vector<bool>& kept,
    const Eigen::Vector3d& p_BC, double length);

struct NeighbourHypothesis {
  contact::ContactFormation to;  // CF_j, canonical
  std::vector<bool> kept;        // per EC of the configuration: kept by CF_j
  Eigen::Matrix<double, 6, 1> twist = Eigen::Matrix<double, 6, 1>::Zero();  // certificate
};

struct HypothesisStats {
  int combinations = 0;     // PC choices combined (CF_j candidates before pruning)
  int pruned_ec_count = 0;  // rejected by rule 1
  int pruned_motion = 0;    // rejected by rule 2
};

// The hypotheses for CF_i = at.cf at X_BA (`at`: the contact result there, in B's frame, i.e.
// X_WB = identity), sorted by CfLess of `to`. The empty CF is always among the candidates.
// Throws Error(kInvalidArgument) when CF_i is empty or has more than max_combinations
// combinations of PC choices.
std::vector<NeighbourHypothesis> HypothesizeNeighbours(
    const contact::ContactGeometry& a, const contact::ContactGeometry& b,
    const contact::ContactResult& at, const Pose& X_BA, const Eigen::Vector3d& p_AC, double length,
    HypothesisStats* stats = nullptr, std::int64_t max_combinations = 1000000);

// A canonical, total order of CFs (by number of PCs, then lexicographically by PC key and
// type): the order in which hypotheses are tried and merged.
bool CfLess(const contact::ContactFormation& x, const contact::ContactFormation& y);

}  // namespace cfverify::graph
