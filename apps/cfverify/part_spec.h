#pragma once

#include <string>
#include <string_view>

#include "cfverify/geometry/polyhedron.h"

namespace cfverify::cli {

// A part given on the command line: a mesh file, or "box:SX,SY,SZ" (full side lengths in
// metres, centred on the part's frame). `option` names the flag in error messages.
geometry::Polyhedron LoadPartPolyhedron(const std::string& spec, double scale,
                                        std::string_view option);

}  // namespace cfverify::cli
