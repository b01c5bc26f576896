// cfverify contacts: the contact formation of two parts at given poses.
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/pose.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/contact/contact_json.h"
#include "cfverify/geometry/polyhedron.h"
#include "cli.h"
#include "part_spec.h"

namespace cfverify::cli {
namespace {

struct ContactsOptions {
  PartPairArgs parts;
  std::string pose_a, pose_b = "0 0 0 1 0 0 0";
};

void PrintText(const contact::ContactResult& r) {
  std::cout << "tolerance " << r.tolerance << " m\n";
  if (r.penetrating) {
    std::cout << "PENETRATING, depth " << r.depth << " m (" << r.closest_a.Name() << " in "
              << r.closest_b.Name() << ")\n";
    return;
  }
  if (!r.in_contact()) {
    std::cout << "apart, distance " << r.distance << " m, closest " << r.closest_a.Name() << " - "
              << r.closest_b.Name() << "\n";
    return;
  }
  std::cout << "contact formation " << r.cf.ToString() << "\n";
  for (const auto& ec : r.ecs) {
    std::cout << "  " << contact::EcTypeName(ec.type) << " " << ec.a.Name() << "-" << ec.b.Name()
              << " point " << FormatVector(ec.point_W()) << " normal " << FormatVector(ec.nhat_BA_W)
              << " distance " << ec.distance << (ec.degenerate ? " (degenerate)" : "") << "\n";
  }
}

}  // namespace

void RegisterContactsCommand(CLI::App& app, CliContext& ctx) {
  auto opt = std::make_shared<ContactsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "contacts", "Principal and elementary contacts between parts A and B at given poses");
  AddPartPairOptions(*cmd, opt->parts, /*required=*/true);
  cmd->add_option("--pose-a", opt->pose_a, "X_WA as \"x y z qw qx qy qz\" (m, unit quaternion)")
      ->required();
  cmd->add_option("--pose-b", opt->pose_b, "X_WB as \"x y z qw qx qy qz\"; default identity");
  AddJsonFlag(*cmd, ctx);
  cmd->callback([opt, &ctx] {
    const Pose X_WA = ParsePose(opt->pose_a, "--pose-a");
    const Pose X_WB = ParsePose(opt->pose_b, "--pose-b");
    const contact::ContactGeometry a = opt->parts.A();
    const contact::ContactGeometry b = opt->parts.B();
    contact::ContactOptions options;
    options.tolerance = opt->parts.tolerance;
    const contact::ContactResult r = contact::DetectContacts(a, b, X_WA, X_WB, options);
    if (ctx.json) {
      PrintJson(contact::ContactResultToJson(r));
    } else {
      PrintText(r);
    }
  });
}

}  // namespace cfverify::cli
