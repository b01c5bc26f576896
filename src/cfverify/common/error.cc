#include "cfverify/common/error.h"

namespace cfverify {

std::string_view ErrorCodeName(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return "invalid_argument";
    case ErrorCode::kFileNotFound:
      return "file_not_found";
    case ErrorCode::kUnknownFormat:
      return "unknown_format";
    case ErrorCode::kParseError:
      return "parse_error";
    case ErrorCode::kEmptyMesh:
      return "empty_mesh";
    case ErrorCode::kInvalidMesh:
      return "invalid_mesh";
    case ErrorCode::kInvalidRobot:
      return "invalid_robot";
    case ErrorCode::kInvalidScenario:
      return "invalid_scenario";
    case ErrorCode::kInvalidGraph:
      return "invalid_graph";
    case ErrorCode::kLimitExceeded:
      return "limit_exceeded";
    case ErrorCode::kIoError:
      return "io_error";
    case ErrorCode::kNoPlan:
      return "no_plan";
    case ErrorCode::kInternal:
      return "internal";
  }
  return "internal";
}

int ErrorExitCode(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return 2;
    case ErrorCode::kFileNotFound:
      return 3;
    case ErrorCode::kUnknownFormat:
      return 4;
    case ErrorCode::kParseError:
      return 4;
    case ErrorCode::kEmptyMesh:
      return 5;
    case ErrorCode::kInvalidMesh:
      return 5;
    case ErrorCode::kInvalidRobot:
      return 6;
    case ErrorCode::kInvalidScenario:
      return 8;
    case ErrorCode::kInvalidGraph:
      return 9;
    case ErrorCode::kLimitExceeded:
      return 10;
    case ErrorCode::kIoError:
      return 7;
    case ErrorCode::kNoPlan:
      return 11;
    case ErrorCode::kInternal:
      return 70;
  }
  return 70;
}

}  // namespace cfverify
