// A fixed number of contact queries, cycling through a scene's poses, for instruction counts
// that do not move with the machine's load (docs/benchmarks.md):
//   valgrind --tool=callgrind build/bench/count_contact_queries peg 1000
// minus the same run with 0 queries, divided by 1000, is the cost of one query.
#include <cstdlib>
#include <iostream>
#include <string>

#include "contact_scenes.h"

int main(int argc, char** argv) {
  if (argc != 3 || (std::string(argv[1]) != "peg" && std::string(argv[1]) != "cube")) {
    std::cerr << "usage: count_contact_queries peg|cube N\n";
    return 2;
  }
  cfverify::bench::Scene& s = std::string(argv[1]) == "peg" ? cfverify::bench::PegInHole()
                                                            : cfverify::bench::CubeVsHoleBlock();
  const long n = std::atol(argv[2]);
  cfverify::contact::ContactWorkspace ws;
  cfverify::contact::ContactResult result;
  long ecs = 0;
  for (long i = 0; i < n; ++i) {
    cfverify::contact::DetectContacts(*s.a, *s.b, s.poses[i % s.poses.size()],
                                      cfverify::Pose::Identity(), {}, ws, result);
    ecs += static_cast<long>(result.ecs.size());
  }
  std::cout << n << " queries, " << ecs << " elementary contacts\n";
  return 0;
}
