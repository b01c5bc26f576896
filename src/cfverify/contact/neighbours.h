#pragma once

// The topological rule for less constrained neighbours (docs/design.md, section 2;
// docs/graph.md, "Neighbour rules"): CF_j is a candidate less constrained neighbour of CF_i when
// CF_j != CF_i and each PC of CF_j is a PC of CF_i or one with an element replaced by one of
// its boundary elements (an element in the closure of the PC's element). The empty CF (no
// contact) is a neighbour of every CF. Graph files are validated with it, the relaxation motion
// checks its request with it, and the generator only hypothesizes CFs that satisfy it.

#include <string>

#include "cfverify/contact/contact_detector.h"
#include "cfverify/contact/contact_types.h"

namespace cfverify::contact {

// Empty when `to` is a less constrained neighbour of `from`; otherwise why not, e.g.
// "its PC edge-face(e2,f0) is neither a PC of {face-face(f1,f0)} nor one with an element
// replaced by a boundary element", or "it is the same CF".
std::string WhyNotLessConstrainedNeighbour(const ContactGeometry& a, const ContactGeometry& b,
                                           const ContactFormation& from,
                                           const ContactFormation& to);

inline bool IsLessConstrainedNeighbour(const ContactGeometry& a, const ContactGeometry& b,
                                       const ContactFormation& from, const ContactFormation& to) {
  return WhyNotLessConstrainedNeighbour(a, b, from, to).empty();
}

}  // namespace cfverify::contact
