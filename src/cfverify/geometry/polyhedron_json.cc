#include "cfverify/geometry/polyhedron_json.h"

#include <string>

namespace cfverify::geometry {
namespace {

nlohmann::json Array3(const Eigen::Vector3d& p) {
  return nlohmann::json::array({p.x(), p.y(), p.z()});
}

std::string Id(char kind, int index) { return kind + std::to_string(index); }

}  // namespace

nlohmann::json PolyhedronToJson(const Polyhedron& polyhedron) {
  int holes = 0;
  for (const BrepFace& face : polyhedron.faces()) holes += static_cast<int>(face.loops.size()) - 1;

  nlohmann::json vertices = nlohmann::json::array();
  for (size_t i = 0; i < polyhedron.vertices().size(); ++i) {
    const BrepVertex& v = polyhedron.vertices()[i];
    vertices.push_back({{"id", Id('v', static_cast<int>(i))},
                        {"p", Array3(v.p_P)},
                        {"pseudo_normal", Array3(v.pseudo_normal_P)}});
  }
  nlohmann::json edges = nlohmann::json::array();
  for (size_t i = 0; i < polyhedron.edges().size(); ++i) {
    const BrepEdge& e = polyhedron.edges()[i];
    edges.push_back(
        {{"id", Id('e', static_cast<int>(i))},
         {"v", nlohmann::json::array({Id('v', e.v0), Id('v', e.v1)})},
         {"faces", nlohmann::json::array({Id('f', e.face_left), Id('f', e.face_right)})},
         {"convex", e.convex},
         {"length", e.length}});
  }
  nlohmann::json faces = nlohmann::json::array();
  for (size_t i = 0; i < polyhedron.faces().size(); ++i) {
    const BrepFace& f = polyhedron.faces()[i];
    nlohmann::json loops = nlohmann::json::array();
    for (const BrepLoop& loop : f.loops) {
      nlohmann::json ids = nlohmann::json::array();
      for (int v : loop.vertices) ids.push_back(Id('v', v));
      loops.push_back(std::move(ids));
    }
    faces.push_back({{"id", Id('f', static_cast<int>(i))},
                     {"normal", Array3(f.normal_P)},
                     {"offset", f.offset},
                     {"area", f.area},
                     {"loops", std::move(loops)}});
  }
  nlohmann::json repairs = nlohmann::json::array();
  for (const MeshRepair& r : polyhedron.repairs()) {
    repairs.push_back({{"kind", r.kind}, {"count", r.count}, {"detail", r.detail}});
  }
  return {{"name", polyhedron.name()},
          {"counts",
           {{"vertices", polyhedron.vertices().size()},
            {"edges", polyhedron.edges().size()},
            {"faces", polyhedron.faces().size()},
            {"holes", holes},
            {"genus", polyhedron.genus()}}},
          {"volume", polyhedron.volume()},
          {"bounds",
           {{"min", Array3(polyhedron.bounds_P().min())},
            {"max", Array3(polyhedron.bounds_P().max())}}},
          {"vertices", std::move(vertices)},
          {"edges", std::move(edges)},
          {"faces", std::move(faces)},
          {"repairs", std::move(repairs)}};
}

}  // namespace cfverify::geometry
