#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace cfverify {

// What went wrong, as a stable code that scripts can match (docs/errors.md lists them all).
enum class ErrorCode {
  kInvalidArgument,  // a value given by the user is out of its domain (scale <= 0, NaN, ...)
  kFileNotFound,     // an input file does not exist or cannot be read
  kUnknownFormat,    // the file's extension or content is not a supported format
  kParseError,       // the file exists but its content could not be parsed
  kEmptyMesh,        // a mesh without triangles
  kInvalidMesh,      // a mesh that is not a closed, oriented 2-manifold solid
  kInvalidRobot,     // a URDF that does not describe a usable chain
  kInvalidScenario,  // a scenario file with an unknown key, a wrong type or a missing value
  kInvalidGraph,     // a graph file whose nodes, CFs or arcs are inconsistent
  kLimitExceeded,    // an input larger than a size limit (docs/reliability.md, "Limits")
  kIoError,          // an output could not be written
  kNoPlan,           // no plan to the goal: unreachable goal, home in collision, no approach
  kInternal,         // a broken invariant of cfverify itself: please report it
};

// Stable lower-case name of `code`, e.g. "invalid_mesh".
std::string_view ErrorCodeName(ErrorCode code);

// Exit code of the command line for `code` (docs/errors.md).
int ErrorExitCode(ErrorCode code);

// The one exception type cfverify throws for bad input and failed I/O. The message names the
// problem and where it is (file, element, value).
class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ErrorCode code() const { return code_; }

 private:
  ErrorCode code_;
};

}  // namespace cfverify
