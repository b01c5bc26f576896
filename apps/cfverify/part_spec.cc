#include "part_spec.h"

#include <vector>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/parse.h"
#include "cfverify/geometry/triangle_mesh.h"

namespace cfverify::cli {

geometry::Polyhedron LoadPartPolyhedron(const std::string& spec, double scale,
                                        std::string_view option) {
  constexpr std::string_view kBox = "box:";
  if (spec.rfind(kBox, 0) == 0) {
    const std::vector<double> sizes = ParseNumbers(spec.substr(kBox.size()), option);
    if (sizes.size() != 3) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat(option, ": expected box:SX,SY,SZ with three lengths, got '", spec, "'"));
    }
    const Eigen::Vector3d size(sizes[0], sizes[1], sizes[2]);
    return geometry::Polyhedron::FromMesh(geometry::MakeBoxMesh(size * scale));
  }
  return geometry::Polyhedron::FromMesh(geometry::LoadTriangleMesh(spec, scale));
}

}  // namespace cfverify::cli
