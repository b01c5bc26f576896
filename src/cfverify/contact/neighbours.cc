#include "cfverify/contact/neighbours.h"

#include "cfverify/common/format.h"

namespace cfverify::contact {

std::string WhyNotLessConstrainedNeighbour(const ContactGeometry& a, const ContactGeometry& b,
                                           const ContactFormation& from,
                                           const ContactFormation& to) {
  if (from == to) return StrCat("it is the same CF ", to.ToString());
  for (const PrincipalContact& pc : to.pcs) {
    if (!PairInClosure(a, b, pc.a, pc.b, from)) {
      ContactFormation one;
      one.pcs.push_back(pc);
      return StrCat("its PC ", one.ToString(), " is neither a PC of ", from.ToString(),
                    " nor one with an element replaced by a boundary element");
    }
  }
  return {};
}

}  // namespace cfverify::contact
