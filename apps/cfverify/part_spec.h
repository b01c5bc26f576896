#pragma once

#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "cfverify/contact/contact_detector.h"
#include "cfverify/geometry/polyhedron.h"

namespace cfverify::cli {

// A part given on the command line: a mesh file, or "box:SX,SY,SZ" (full side lengths in
// metres, centred on the part's frame). `option` names the flag in error messages.
geometry::Polyhedron LoadPartPolyhedron(const std::string& spec, double scale,
                                        std::string_view option);

// The two parts of a contact query on the command line: --a, --b, --scale-a, --scale-b and
// --tolerance (one option group, so that every command that takes parts takes them alike).
struct PartPairArgs {
  std::string a, b;
  double scale_a = 1.0, scale_b = 1.0;
  double tolerance = 0.0;  // m; 0: contact::DefaultTolerance of the parts

  bool given() const { return !a.empty(); }
  contact::ContactGeometry A() const {
    return contact::ContactGeometry(LoadPartPolyhedron(a, scale_a, "--a"));
  }
  contact::ContactGeometry B() const {
    return contact::ContactGeometry(LoadPartPolyhedron(b, scale_b, "--b"));
  }
};

// Adds the group to `command`: required, or optional as a whole (--a and --b need each other,
// and the scales and the tolerance need them). `what_for` ends --a's help ("" for none).
void AddPartPairOptions(CLI::App& command, PartPairArgs& args, bool required,
                        std::string_view what_for = "");

}  // namespace cfverify::cli
