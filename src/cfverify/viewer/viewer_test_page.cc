// Writes the browser test's page: viewer.html (and viewer.json, its data) of the test scene
// (test_scene.h: the Kuka 361, a cube on a box, a hand-made graph) into the given folder.
//   cfverify_viewer_test_page OUTDIR

#include <exception>
#include <filesystem>
#include <iostream>

#include "cfverify/io/atomic_file.h"
#include "cfverify/viewer/test_scene.h"
#include "cfverify/viewer/viewer_data.h"

int main(int argc, char** argv) {
  using namespace cfverify;
  if (argc != 2) {
    std::cerr << "usage: cfverify_viewer_test_page OUTDIR\n";
    return 2;
  }
  try {
    const std::filesystem::path out = argv[1];
    std::filesystem::create_directories(out);
    const auto t = viewer::testing::MakeTestScene();
    const nlohmann::json data = viewer::BuildViewerData(t->scene, t->graph, t->states, t->motions);
    io::WriteFileAtomically(out / "viewer.json", data.dump(1));
    viewer::WriteViewerHtml(out / "viewer.html", data);
    for (const auto& n : t->graph.nodes) std::cout << "node " << n.id << ": " << n.cf << "\n";
    std::cout << (out / "viewer.html").string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "cfverify_viewer_test_page: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
