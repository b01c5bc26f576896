#include "part_spec.h"

#include <sstream>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/geometry/triangle_mesh.h"

namespace cfverify::cli {

geometry::Polyhedron LoadPartPolyhedron(const std::string& spec, double scale,
                                        std::string_view option) {
  constexpr std::string_view kBox = "box:";
  if (spec.rfind(kBox, 0) == 0) {
    std::string sizes = spec.substr(kBox.size());
    for (char& c : sizes) c = c == ',' ? ' ' : c;
    std::istringstream in(sizes);
    Eigen::Vector3d size;
    std::string rest;
    if (!(in >> size.x() >> size.y() >> size.z()) || (in >> rest)) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat(option, ": expected box:SX,SY,SZ with three lengths, got '", spec, "'"));
    }
    return geometry::Polyhedron::FromMesh(geometry::MakeBoxMesh(size * scale));
  }
  return geometry::Polyhedron::FromMesh(geometry::LoadTriangleMesh(spec, scale));
}

}  // namespace cfverify::cli
