// `cfverify mesh --in FILE [--scale S] [--json]`: loads a mesh (or box:SX,SY,SZ), builds its
// B-rep and prints it (docs/brep.md, "The mesh command").
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cfverify/geometry/polyhedron.h"
#include "cfverify/geometry/polyhedron_json.h"
#include "cli.h"
#include "part_spec.h"

namespace cfverify::cli {
namespace {

struct MeshArgs {
  std::string in;
  double scale = 1.0;
};

// Ten significant digits: readable, and enough to tell vertices apart. --json has all 17.
std::string Num(double x) {
  std::ostringstream out;
  out.precision(10);
  out << x;
  return out.str();
}

std::string Point(const Eigen::Vector3d& p) {
  return "(" + Num(p.x()) + ", " + Num(p.y()) + ", " + Num(p.z()) + ")";
}

void PrintSummary(const geometry::Polyhedron& poly, const MeshArgs& args, std::ostream& out) {
  int holes = 0;
  for (const auto& face : poly.faces()) holes += static_cast<int>(face.loops.size()) - 1;
  int concave = 0;
  for (const auto& edge : poly.edges()) concave += edge.convex ? 0 : 1;
  out << "B-rep of " << poly.name() << " (scale " << Num(args.scale) << ", metres)\n";
  out << "  " << poly.vertices().size() << " vertices, " << poly.edges().size() << " edges ("
      << concave << " concave), " << poly.faces().size() << " faces, " << holes
      << " hole loops, genus " << poly.genus() << "\n";
  out << "  volume " << Num(poly.volume()) << " m^3, bounds " << Point(poly.bounds_P().min())
      << " to " << Point(poly.bounds_P().max()) << "\n";
  out << "  triangle mesh after repair: " << poly.mesh().vertices_P.size() << " vertices, "
      << poly.mesh().triangles.size() << " triangles\n";

  out << "vertices:\n";
  for (size_t i = 0; i < poly.vertices().size(); ++i) {
    out << "  v" << i << "  " << Point(poly.vertices()[i].p_P) << "\n";
  }
  out << "faces (loops[0] outer, counter-clockwise about the normal; holes clockwise):\n";
  for (size_t i = 0; i < poly.faces().size(); ++i) {
    const auto& face = poly.faces()[i];
    out << "  f" << i << "  normal " << Point(face.normal_P) << "  area " << Num(face.area) << "\n";
    for (size_t k = 0; k < face.loops.size(); ++k) {
      out << "      " << (k == 0 ? "outer:" : "hole: ");
      for (int v : face.loops[k].vertices) out << " v" << v;
      out << "\n";
    }
  }
  out << "edges (v0 -> v1 with face_left | face_right):\n";
  for (size_t i = 0; i < poly.edges().size(); ++i) {
    const auto& edge = poly.edges()[i];
    out << "  e" << i << "  v" << edge.v0 << " -> v" << edge.v1 << "  f" << edge.face_left << " | f"
        << edge.face_right << "  " << (edge.convex ? "convex" : "concave") << "  length "
        << Num(edge.length) << "\n";
  }
  out << "repairs:";
  if (poly.repairs().empty()) out << " none";
  out << "\n";
  for (const auto& repair : poly.repairs()) {
    out << "  " << repair.kind << " (" << repair.count << "): " << repair.detail << "\n";
  }
}

}  // namespace

void RegisterMeshCommand(CLI::App& app, CliContext& ctx) {
  auto args = std::make_shared<MeshArgs>();
  CLI::App* cmd = app.add_subcommand(
      "mesh",
      "Build the B-rep of a mesh (weld, repair, merge coplanar triangles) and print its "
      "vertices, faces with their loops, edges with their faces and convexity, and repairs");
  // No CLI11 existence check: a missing file must come out as file_not_found like elsewhere.
  cmd->add_option("--in", args->in,
                  "Mesh file (STL ASCII or binary, OBJ, PLY, OFF, DAE) or box:SX,SY,SZ")
      ->required();
  cmd->add_option("--scale", args->scale,
                  "Factor applied to every coordinate to get metres (0.001 for millimetres)")
      ->capture_default_str();
  AddJsonFlag(*cmd, ctx);
  cmd->callback([args, &ctx] {
    const geometry::Polyhedron poly = LoadPartPolyhedron(args->in, args->scale, "--in");
    if (ctx.json) {
      nlohmann::json doc = geometry::PolyhedronToJson(poly);
      doc["scale"] = args->scale;
      PrintJson(doc);
    } else {
      PrintSummary(poly, *args, std::cout);
    }
  });
}

}  // namespace cfverify::cli
