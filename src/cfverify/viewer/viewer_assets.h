#pragma once

// The page assets built from viewer/ (viewer/build.mjs) and compiled into the library by
// src/cfverify/viewer/CMakeLists.txt (embed_assets.cmake generates their definitions).

#include <string>
#include <string_view>

namespace cfverify::viewer::internal {

// viewer/src/template.html, with the markers <!--CFVERIFY_DATA--> and <!--CFVERIFY_SCRIPT-->.
std::string_view ViewerTemplate();

// The bundled script: three.js and the viewer's own code, one classic (non-module) script.
std::string ViewerScript();

}  // namespace cfverify::viewer::internal
