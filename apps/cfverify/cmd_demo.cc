// cfverify demo: runs a bundled scenario end to end with no other argument.
//
// What exists so far is the geometry and contact layers, so the demo analyses the contacts
// of the bundled scenes (data/scenes/contact_demo.json) and says so; it claims no
// verification under manipulator constraints.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/pose.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/contact/contact_json.h"
#include "cfverify/io/atomic_file.h"
#include "cli.h"
#include "part_spec.h"

namespace cfverify::cli {
namespace {

namespace fs = std::filesystem;

// The repository's data folder: $CFVERIFY_DATA_DIR, else the one the build was made from.
fs::path DataDir() {
  if (const char* env = std::getenv("CFVERIFY_DATA_DIR"); env && *env) return env;
  return CFVERIFY_DATA_DIR;
}

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorCode::kFileNotFound, StrCat(path.string(), ": no such file"));
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCode::kParseError, StrCat(path.string(), ": ", e.what()));
  }
}

// Resolves a part spec of the scene file: mesh paths are relative to the file's folder.
std::string ResolvePart(const std::string& spec, const fs::path& folder) {
  if (spec.rfind("box:", 0) == 0 || fs::path(spec).is_absolute()) return spec;
  return (folder / spec).lexically_normal().string();
}

}  // namespace

void RegisterDemoCommand(CLI::App& app, CliContext& ctx) {
  auto out_dir = std::make_shared<std::string>("cfverify-demo");
  CLI::App* cmd = app.add_subcommand("demo", "Run the bundled demo scenario end to end");
  cmd->add_option("-o,--output", *out_dir, "Output folder (created if missing)");
  AddJsonFlag(*cmd, ctx);
  cmd->callback([out_dir, &ctx] {
    const fs::path scene_file = DataDir() / "scenes" / "contact_demo.json";
    const nlohmann::json scenes = ReadJson(scene_file);
    const fs::path folder = scene_file.parent_path();

    nlohmann::json results = nlohmann::json::array();
    std::ostream& log = ctx.json ? std::cerr : std::cout;
    log << "cfverify demo: contact analysis of the bundled scenes in " << scene_file.string()
        << "\n(verification under manipulator constraints is not implemented yet: this demo "
           "only detects and classifies contacts)\n\n";
    for (const auto& scene : scenes.at("scenes")) {
      const std::string name = scene.at("name").get<std::string>();
      const contact::ContactGeometry a(LoadPartPolyhedron(
          ResolvePart(scene.at("a"), folder), scene.value("scale_a", 1.0), name + " a"));
      const contact::ContactGeometry b(LoadPartPolyhedron(
          ResolvePart(scene.at("b"), folder), scene.value("scale_b", 1.0), name + " b"));
      const Pose X_BA = PoseFromJson(scene.at("X_BA"), name + " X_BA");
      const contact::ContactResult r =
          contact::DetectContacts(a, b, X_BA, Pose::Identity(), contact::ContactOptions{});
      log << "  " << name << ": ";
      if (r.penetrating) {
        log << "penetrating, depth " << r.depth << " m\n";
      } else if (r.in_contact()) {
        log << r.cf.ToString() << ", " << r.ecs.size() << " ECs\n";
      } else {
        log << "apart, distance " << r.distance << " m\n";
      }
      nlohmann::json entry = contact::ContactResultToJson(r);
      entry["name"] = name;
      entry["X_BA"] = PoseToJson(X_BA);
      results.push_back(entry);
    }

    const fs::path out(*out_dir);
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec) {
      throw Error(ErrorCode::kIoError,
                  StrCat(out.string(), ": cannot create the folder: ", ec.message()));
    }
    const nlohmann::json doc = {{"format", "cfverify.contact-demo/1"},
                                {"scene_file", scene_file.string()},
                                {"scenes", results}};
    io::WriteFileAtomically(out / "contacts.json", doc.dump(2) + "\n");
    log << "\nwrote " << (out / "contacts.json").string() << "\n";
    if (ctx.json) PrintJson(doc);
  });
}

}  // namespace cfverify::cli
