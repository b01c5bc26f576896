#pragma once

#include <sstream>
#include <string>

#include <Eigen/Core>

namespace cfverify {

// Concatenates its arguments with operator<<; doubles with 17 significant digits so that a
// message can be pasted back into a reproduction.
template <typename... Args>
std::string StrCat(const Args&... args) {
  std::ostringstream out;
  out.precision(17);
  (out << ... << args);
  return out.str();
}

// "(x, y, z)" with full precision.
template <typename Derived>
std::string FormatVector(const Eigen::MatrixBase<Derived>& v) {
  std::ostringstream out;
  out.precision(17);
  out << "(";
  for (Eigen::Index i = 0; i < v.size(); ++i) out << (i ? ", " : "") << v[i];
  out << ")";
  return out.str();
}

}  // namespace cfverify
