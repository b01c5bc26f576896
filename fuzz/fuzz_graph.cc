// Fuzz target: the graph loader (JSON, structure checks) and the validation against the parts
// (contact detection at every node's configuration, the neighbour rule on every arc), with a
// 10 cm cube on a 1 m table as A and B. Bad input must end in cfverify::Error.
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/geometry/polyhedron.h"
#include "cfverify/geometry/triangle_mesh.h"
#include "cfverify/graph/contact_state_graph.h"

namespace {

using cfverify::contact::ContactGeometry;

// The parts, built once for the whole run.
const ContactGeometry& Part(const Eigen::Vector3d& size) {
  static const ContactGeometry cube(
      cfverify::geometry::Polyhedron::FromMesh(cfverify::geometry::MakeBoxMesh({0.1, 0.1, 0.1})));
  static const ContactGeometry table(
      cfverify::geometry::Polyhedron::FromMesh(cfverify::geometry::MakeBoxMesh({1.0, 1.0, 0.1})));
  return size.x() < 0.5 ? cube : table;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json doc = nlohmann::json::parse(data, data + size, nullptr, false);
  if (doc.is_discarded()) return 0;  // not JSON: the JSON parser's business
  try {
    const cfverify::graph::ContactStateGraph g = cfverify::graph::GraphFromJson(doc, "fuzz.json");
    (void)cfverify::graph::ValidateGraph(g, Part({0.1, 0.1, 0.1}), Part({1.0, 1.0, 0.1}));
  } catch (const cfverify::Error&) {
  }
  return 0;
}
