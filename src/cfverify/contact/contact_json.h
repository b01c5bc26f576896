#pragma once

#include <nlohmann/json_fwd.hpp>

#include "cfverify/contact/contact_detector.h"

namespace cfverify::contact {

// The document of `cfverify contacts` (docs/contacts.md): penetrating, depth, distance,
// tolerance, cf, pcs [{type, a, b}], ecs [{type, a, b, pc, point, normal, point_a, point_b,
// distance, degenerate}], closest. Points and normals in the query frame W.
nlohmann::json ContactResultToJson(const ContactResult& result);

nlohmann::json ContactFormationToJson(const ContactFormation& cf);

}  // namespace cfverify::contact
