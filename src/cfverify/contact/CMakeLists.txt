cfverify_add_library(contact
  SOURCES contact_types.cc contact_geometry.cc contact_detector.cc contact_touching.cc
          contact_ecs.cc contact_penetration.cc contact_distance.cc contact_json.cc neighbours.cc
          closing.cc
  PUBLIC_DEPS cfverify::geometry cfverify::common Eigen3::Eigen nlohmann_json::nlohmann_json)

cfverify_add_test(cfverify_contact_test
  SOURCES contact_types_test.cc contact_detector_test.cc closing_test.cc
  DEPS cfverify::contact)

# Properties on seeded random poses, and agreement with FCL's distances.
cfverify_add_test(cfverify_contact_property_test
  SOURCES contact_property_test.cc
  DEPS cfverify::contact fcl)

# The query against its brute-force reference on seeded random poses near contact.
cfverify_add_test(cfverify_contact_equivalence_test
  SOURCES contact_equivalence_test.cc
  DEPS cfverify::contact)
