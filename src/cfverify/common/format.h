#pragma once

#include <charconv>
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

// Appends v in its shortest round-trip form ("0.1", "1e-05"), for CSV and journal files.
inline void AppendShortest(std::string& out, double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
}

}  // namespace cfverify
