// Fuzz target: mesh import (assimp, through cfverify's loader) and the B-rep builder. The first
// byte picks the format; the rest is the file. Bad input must end in cfverify::Error, never in
// a crash, a hang or another exception.
#include <array>
#include <cstdint>
#include <string>

#include "cfverify/common/error.h"
#include "cfverify/geometry/polyhedron.h"
#include "cfverify/geometry/triangle_mesh.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static constexpr std::array<const char*, 5> kExtensions = {"stl", "obj", "ply", "off", "dae"};
  const std::string name = std::string("input.") + kExtensions[data[0] % kExtensions.size()];
  const auto path = cfverify::fuzz::WriteScratch(name, data + 1, size - 1);
  try {
    const cfverify::geometry::TriangleMesh mesh = cfverify::geometry::LoadTriangleMesh(path, 1.0);
    (void)cfverify::geometry::Polyhedron::FromMesh(mesh);
  } catch (const cfverify::Error&) {
  }
  return 0;
}
