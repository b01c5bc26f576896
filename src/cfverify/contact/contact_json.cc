#include "cfverify/contact/contact_json.h"

#include <cmath>

#include <nlohmann/json.hpp>

namespace cfverify::contact {
namespace {

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

nlohmann::json ContactFormationToJson(const ContactFormation& cf) {
  nlohmann::json pcs = nlohmann::json::array();
  for (const auto& pc : cf.pcs) {
    pcs.push_back({{"type", PcTypeName(pc.type)}, {"a", pc.a.Name()}, {"b", pc.b.Name()}});
  }
  return pcs;
}

nlohmann::json ContactResultToJson(const ContactResult& r) {
  nlohmann::json doc;
  doc["penetrating"] = r.penetrating;
  doc["depth"] = r.depth;
  // JSON has no infinity: an uncomputed distance is null.
  doc["distance"] = std::isfinite(r.distance) ? nlohmann::json(r.distance) : nlohmann::json();
  doc["tolerance"] = r.tolerance;
  doc["cf"] = r.cf.ToString();
  doc["pcs"] = ContactFormationToJson(r.cf);
  nlohmann::json ecs = nlohmann::json::array();
  for (const auto& ec : r.ecs) {
    ecs.push_back({{"type", EcTypeName(ec.type)},
                   {"a", ec.a.Name()},
                   {"b", ec.b.Name()},
                   {"pc", ec.pc},
                   {"point", Vec(ec.point_W())},
                   {"normal", Vec(ec.nhat_BA_W)},
                   {"point_a", Vec(ec.p_A_W)},
                   {"point_b", Vec(ec.p_B_W)},
                   {"distance", ec.distance},
                   {"degenerate", ec.degenerate}});
  }
  doc["ecs"] = ecs;
  if (r.closest_a.index >= 0 && r.closest_b.index >= 0) {
    doc["closest"] = {{"a", r.closest_a.Name()}, {"b", r.closest_b.Name()}};
    if (!r.penetrating) {
      doc["closest"]["point_a"] = Vec(r.closest_p_A_W);
      doc["closest"]["point_b"] = Vec(r.closest_p_B_W);
    }
  }
  return doc;
}

}  // namespace cfverify::contact
