#pragma once

#include <string_view>
#include <vector>

namespace cfverify {

// Parses a list of numbers separated by spaces or commas ("0.1 0 -2e-3", "1,2,3"). Throws
// Error(kInvalidArgument) naming `where` and the first token that is not a number.
std::vector<double> ParseNumbers(std::string_view text, std::string_view where);

}  // namespace cfverify
