#pragma once

// Closing a contact state's gaps (docs/contacts.md, "Closing the gaps"). Two elements touch when
// they are within the tolerance, so a query finds a CF at configurations whose contacts are
// open by up to the tolerance. Some CFs hold only there: an edge crossing another edge within a
// few tolerances of its end vertex is an edge-edge contact while the gap is open, and a contact
// of that vertex once it is closed. CloseContacts moves A until every EC of a query is closed,
// and says which CF holds there.

#include "cfverify/common/pose.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/contact/contact_types.h"

namespace cfverify::contact {

struct ClosedContacts {
  Pose X_WA = Pose::Identity();  // where A ends
  ContactResult result;          // the query there
  int moves = 0;                 // moves of A made (each followed by a query)
  // The largest gap left (metres, the absolute value) among the ECs of the last query whose
  // CF is the start's; infinite when no query kept it.
  double max_gap = 0.0;
  // True when the last query's CF is the start's and A does not penetrate B there.
  bool same_cf = true;
};

// From X_WA, where a query with `options` found `at` (not penetrating, with ECs), moves A by
// Gauss-Newton steps on the ECs' gaps: each step is the least-norm twist (about the ECs'
// centroid, its rotation scaled by their spread) that brings every EC's gap to zero to first
// order: the gap along the normal for an EC of a non-degenerate PC, the whole vector between
// its two points for a degenerate one. After each step a query; it stops when the CF differs
// from at.cf or A penetrates B, when every gap is below closed_gap, or after max_moves moves.
// The step is a few tolerances at most, so to first order it slides no contact along its
// elements. Throws Error(kInvalidArgument) when `at` is penetrating or has no ECs.
ClosedContacts CloseContacts(const ContactGeometry& a, const ContactGeometry& b, const Pose& X_WA,
                             const Pose& X_WB, const ContactResult& at,
                             const ContactOptions& options, double closed_gap, int max_moves = 3);

}  // namespace cfverify::contact
