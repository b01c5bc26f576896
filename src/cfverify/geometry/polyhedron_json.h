#pragma once

#include <nlohmann/json.hpp>

#include "cfverify/geometry/polyhedron.h"

namespace cfverify::geometry {

// The B-rep as one JSON document (docs/brep.md, "JSON form"); the `cfverify mesh --json`
// output. Coordinates in metres in the part frame P, full double precision; elements are
// named vN, eN, fN by their canonical index:
//   {"name", "counts": {"vertices", "edges", "faces", "holes", "genus"}, "volume",
//    "bounds": {"min": [x, y, z], "max": [x, y, z]},
//    "vertices": [{"id": "v0", "p": [x, y, z], "pseudo_normal": [..]}],
//    "edges": [{"id": "e0", "v": [i, j], "faces": [left, right], "convex": bool, "length": l}],
//    "faces": [{"id": "f0", "normal": [..], "offset": d, "area": a, "loops": [["v0", ...]]}],
//    "repairs": [{"kind", "count", "detail"}]}
// Edge "v" holds the integer vertex indices v0 < v1; "faces" is [face_left, face_right] by id,
// face_left being the face whose loop runs v0 -> v1. A face's loops[0] is its outer loop
// (counter-clockwise about the normal), the others are holes.
nlohmann::json PolyhedronToJson(const Polyhedron& polyhedron);

}  // namespace cfverify::geometry
