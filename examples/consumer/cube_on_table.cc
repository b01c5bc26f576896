// A 10 cm cube resting on a slab, through the installed library: the contact query finds one
// face-face principal contact with four vertex-face elementary contacts, and the graph layer's
// nominal degrees of freedom of that CF are 3. Exits non-zero when either differs.
#include <iostream>

#include "cfverify/contact/contact_detector.h"
#include "cfverify/geometry/polyhedron.h"
#include "cfverify/geometry/triangle_mesh.h"
#include "cfverify/graph/contact_state_graph.h"

int main() {
  using namespace cfverify;
  using geometry::MakeBoxMesh;
  const contact::ContactGeometry cube(geometry::Polyhedron::FromMesh(MakeBoxMesh({0.1, 0.1, 0.1})));
  const contact::ContactGeometry slab(geometry::Polyhedron::FromMesh(MakeBoxMesh({1.0, 1.0, 0.1})));
  // Both boxes are centred on their frames: the cube's bottom face on the slab's top face.
  Pose X_BA = Pose::Identity();
  X_BA.translation() = Eigen::Vector3d(0.0, 0.0, 0.1);
  const contact::ContactResult r = contact::DetectContacts(cube, slab, X_BA, Pose::Identity());
  const int dof = graph::NominalDegreesOfFreedom(r.cf);
  std::cout << r.cf.ToString() << ": " << r.ecs.size() << " ECs, " << dof << " DOF\n";
  const bool ok = r.cf.pcs.size() == 1 && r.cf.pcs[0].type == contact::PcType::kFaceFace &&
                  r.ecs.size() == 4 && dof == 3;
  return ok ? 0 : 1;
}
