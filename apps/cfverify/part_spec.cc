#include "part_spec.h"

#include <cmath>
#include <string>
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

namespace {

// A finite number >= 0. (CLI11's NonNegativeNumber lets NaN through: its range test is false
// for NaN both ways.)
const CLI::Validator kFiniteNonNegative(
    [](std::string& input) -> std::string {
      double value = 0.0;
      if (!CLI::detail::lexical_cast(input, value) || !std::isfinite(value) || value < 0.0) {
        return StrCat("expected a finite number >= 0, got '", input, "'");
      }
      return {};
    },
    "FINITE>=0");

}  // namespace

void AddPartPairOptions(CLI::App& command, PartPairArgs& args, bool required,
                        std::string_view what_for) {
  CLI::Option* a = command.add_option(
      "--a", args.a, StrCat("Part A: mesh file (STL, OBJ, PLY, OFF) or box:SX,SY,SZ", what_for));
  CLI::Option* b = command.add_option("--b", args.b, "Part B: mesh file or box:SX,SY,SZ");
  CLI::Option* scale_a =
      command.add_option("--scale-a", args.scale_a, "Scale applied to A's mesh (0.001 for mm)");
  CLI::Option* scale_b = command.add_option("--scale-b", args.scale_b, "Scale applied to B's mesh");
  CLI::Option* tolerance =
      command
          .add_option("--tolerance", args.tolerance,
                      "Contact tolerance in metres; default 1e-4 x the smaller part's size")
          ->check(kFiniteNonNegative);
  if (required) {
    a->required();
    b->required();
  } else {
    a->needs(b);
    b->needs(a);
    scale_a->needs(a);
    scale_b->needs(b);
    tolerance->needs(a);
  }
}

}  // namespace cfverify::cli
