// A fixed number of contact queries, cycling through a scene's poses, for instruction counts
// that do not move with the machine's load (docs/benchmarks.md):
//   valgrind --tool=callgrind build/bench/count_contact_queries peg 1000 [POSE]
// minus the same run with 0 queries, divided by 1000, is the cost of one query (of one pose,
// given its index, else of the scene's poses in turn).
#include <cstdlib>
#include <iostream>
#include <string>

#include "contact_scenes.h"

int main(int argc, char** argv) {
  if ((argc != 3 && argc != 4) ||
      (std::string(argv[1]) != "peg" && std::string(argv[1]) != "cube")) {
    std::cerr << "usage: count_contact_queries peg|cube N [POSE]\n";
    return 2;
  }
  cfverify::bench::Scene& s = std::string(argv[1]) == "peg" ? cfverify::bench::PegInHole()
                                                            : cfverify::bench::CubeVsHoleBlock();
  const long n = std::atol(argv[2]);
  const long pose = argc == 4 ? std::atol(argv[3]) : -1;
  if (pose >= static_cast<long>(s.poses.size())) {
    std::cerr << "count_contact_queries: pose " << pose << " out of range (the scene has "
              << s.poses.size() << ")\n";
    return 2;
  }
  cfverify::contact::ContactWorkspace ws;
  cfverify::contact::ContactResult result;
  long ecs = 0;
  for (long i = 0; i < n; ++i) {
    cfverify::contact::DetectContacts(*s.a, *s.b, s.poses[pose >= 0 ? pose : i % s.poses.size()],
                                      cfverify::Pose::Identity(), {}, ws, result);
    ecs += static_cast<long>(result.ecs.size());
  }
  std::cout << n << " queries, " << ecs << " elementary contacts\n";
  return 0;
}
