cfverify_add_library(geometry
  SOURCES triangle_mesh.cc polyhedron.cc polyhedron_json.cc primitives.cc
  PUBLIC_DEPS cfverify::common Eigen3::Eigen
  PRIVATE_DEPS assimp::assimp)

cfverify_add_test(cfverify_geometry_test
  SOURCES triangle_mesh_test.cc polyhedron_test.cc primitives_test.cc aabb_tree_test.cc
  DEPS cfverify::geometry)
