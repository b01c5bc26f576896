#include "cfverify/common/parse.h"

#include <cstdlib>
#include <sstream>
#include <string>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"

namespace cfverify {

std::vector<double> ParseNumbers(std::string_view text, std::string_view where) {
  std::string cleaned(text);
  for (char& c : cleaned) {
    if (c == ',') c = ' ';
  }
  std::istringstream in(cleaned);
  std::vector<double> values;
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0') {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat(where, ": '", token, "' is not a number in \"", text, "\""));
    }
    values.push_back(v);
  }
  return values;
}

}  // namespace cfverify
