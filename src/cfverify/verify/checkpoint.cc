#include "cfverify/verify/checkpoint.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>

#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/hash.h"
#include "cfverify/io/atomic_file.h"

namespace cfverify::verify {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// ---- Fingerprint ----

// FNV-1a of length-prefixed fields ("5:hello"), so that no two inputs run together.
class Fingerprint {
 public:
  void Add(std::string_view bytes) {
    h_.AddBytes(std::to_string(bytes.size()));
    h_.AddByte(':');
    h_.AddBytes(bytes);
  }
  std::string Hex() const {
    char buf[17];
    static constexpr char kDigits[] = "0123456789abcdef";
    for (int i = 0; i < 16; ++i) buf[i] = kDigits[(h_.value() >> (60 - 4 * i)) & 0xf];
    buf[16] = '\0';
    return buf;
  }

 private:
  Fnv1aHash h_;
};

// ---- Writing: a small JSON writer whose doubles round-trip exactly ----

class Line {
 public:
  Line& Raw(std::string_view s) {
    out_.append(s);
    return *this;
  }
  Line& Key(std::string_view k) {
    if (out_.back() != '{') out_ += ',';
    out_ += '"';
    out_.append(k);
    out_ += "\":";
    return *this;
  }
  Line& Int(long long v) {
    out_ += std::to_string(v);
    return *this;
  }
  Line& Bool(bool v) {
    out_ += v ? "true" : "false";
    return *this;
  }
  Line& Double(double v) {
    if (std::isnan(v)) {
      out_ += "\"nan\"";
    } else if (std::isinf(v)) {
      out_ += v > 0 ? "\"inf\"" : "\"-inf\"";
    } else {
      char buf[64];
      const auto res = std::to_chars(buf, buf + sizeof buf, v);
      out_.append(buf, res.ptr);
      // An integer-looking number ("3", "-0") gets ".0": JSON readers take "-0" for the
      // integer 0 and lose the sign.
      if (std::find_if(buf, res.ptr, [](char c) { return c == '.' || c == 'e'; }) == res.ptr) {
        out_ += ".0";
      }
    }
    return *this;
  }
  Line& String(const std::string& s) {
    out_ += json(s).dump(-1, ' ', false, json::error_handler_t::replace);
    return *this;
  }
  Line& Vector(const Eigen::VectorXd& v) {
    out_ += '[';
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      if (i) out_ += ',';
      Double(v[i]);
    }
    out_ += ']';
    return *this;
  }
  Line& Vectors(const std::vector<Eigen::VectorXd>& vs) {
    out_ += '[';
    for (size_t i = 0; i < vs.size(); ++i) {
      if (i) out_ += ',';
      Vector(vs[i]);
    }
    out_ += ']';
    return *this;
  }
  // A pose: its 4x4 matrix's top three rows, column-major (linear, then translation), or all 16
  // entries when the last row is not exactly (0, 0, 0, 1).
  Line& PoseValue(const Pose& X) {
    const auto& m = X.matrix();
    const bool affine = m(3, 0) == 0.0 && m(3, 1) == 0.0 && m(3, 2) == 0.0 && m(3, 3) == 1.0;
    out_ += '[';
    bool first = true;
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < (affine ? 3 : 4); ++r) {
        if (!first) out_ += ',';
        first = false;
        Double(m(r, c));
      }
    }
    out_ += ']';
    return *this;
  }
  Line& Cf(const contact::ContactFormation& cf) {
    out_ += '[';
    for (size_t i = 0; i < cf.pcs.size(); ++i) {
      const contact::PrincipalContact& pc = cf.pcs[i];
      if (i) out_ += ',';
      out_ += "[\"";
      out_.append(contact::PcTypeName(pc.type));
      out_ += "\",\"";
      out_ += pc.a.Name();
      out_ += "\",\"";
      out_ += pc.b.Name();
      out_ += "\"]";
    }
    out_ += ']';
    return *this;
  }
  std::string Finish() {
    out_ += "}\n";
    return std::move(out_);
  }

 private:
  std::string out_ = "{";
};

// ---- Reading ----

// A malformed record (ends the usable part of the journal).
struct BadRecord {};

const json& At(const json& j, const char* key) {
  if (!j.is_object()) throw BadRecord{};
  const auto it = j.find(key);
  if (it == j.end()) throw BadRecord{};
  return *it;
}

long long ReadInt(const json& j) {
  if (!j.is_number_integer()) throw BadRecord{};
  return j.get<long long>();
}

int ReadInt32(const json& j) {
  const long long v = ReadInt(j);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    throw BadRecord{};
  }
  return static_cast<int>(v);
}

double ReadDouble(const json& j) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const std::string& s = j.get_ref<const std::string&>();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
  }
  throw BadRecord{};
}

std::string ReadString(const json& j) {
  if (!j.is_string()) throw BadRecord{};
  return j.get<std::string>();
}

bool ReadBool(const json& j) {
  if (!j.is_boolean()) throw BadRecord{};
  return j.get<bool>();
}

Eigen::VectorXd ReadVector(const json& j) {
  if (!j.is_array()) throw BadRecord{};
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (size_t i = 0; i < j.size(); ++i) v[static_cast<Eigen::Index>(i)] = ReadDouble(j[i]);
  return v;
}

Pose ReadPose(const json& j) {
  if (!j.is_array() || (j.size() != 12 && j.size() != 16)) throw BadRecord{};
  const int rows = j.size() == 12 ? 3 : 4;
  Pose X = Pose::Identity();
  size_t k = 0;
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < rows; ++r) X.matrix()(r, c) = ReadDouble(j[k++]);
  }
  return X;
}

contact::ContactFormation ReadCf(const json& j) {
  if (!j.is_array()) throw BadRecord{};
  contact::ContactFormation cf;
  for (const json& p : j) {
    if (!p.is_array() || p.size() != 3) throw BadRecord{};
    contact::PrincipalContact pc;
    try {
      pc.type = contact::ParsePcType(ReadString(p[0]));
      pc.a = contact::ParseElementRef(ReadString(p[1]));
      pc.b = contact::ParseElementRef(ReadString(p[2]));
    } catch (const Error&) {
      throw BadRecord{};
    }
    cf.pcs.push_back(pc);  // in the order written: the result's own order
  }
  return cf;
}

NodeReason ReadNodeReason(const json& j) {
  const std::string name = ReadString(j);
  for (const NodeReason r :
       {NodeReason::kNone, NodeReason::kNotCfCompliant, NodeReason::kUnreachable,
        NodeReason::kJointLimits, NodeReason::kSingular, NodeReason::kLinkCollision}) {
    if (NodeReasonName(r) == name) return r;
  }
  throw BadRecord{};
}

ConfigOrigin ReadConfigOrigin(const json& j) {
  const std::string name = ReadString(j);
  for (const ConfigOrigin o :
       {ConfigOrigin::kOwn, ConfigOrigin::kSample, ConfigOrigin::kLifted, ConfigOrigin::kArc}) {
    if (ConfigOriginName(o) == name) return o;
  }
  throw BadRecord{};
}

ArcStatus ReadArcStatus(const json& j) {
  const std::string name = ReadString(j);
  for (const ArcStatus s : {ArcStatus::kUnchecked, ArcStatus::kFeasible, ArcStatus::kInfeasible}) {
    if (ArcStatusName(s) == name) return s;
  }
  throw BadRecord{};
}

NodeResult ReadNode(const json& j) {
  NodeResult n;
  n.id = ReadInt32(At(j, "id"));
  n.cf = ReadCf(At(j, "cf"));
  n.feasible = ReadBool(At(j, "feasible"));
  n.reason = ReadNodeReason(At(j, "reason"));
  n.message = ReadString(At(j, "message"));
  n.q = ReadVector(At(j, "q"));
  n.X_BA = ReadPose(At(j, "X_BA"));
  n.sample = ReadInt32(At(j, "sample"));
  n.lifted_source = ReadInt32(At(j, "lifted_source"));
  n.samples_tried = ReadInt32(At(j, "samples_tried"));
  n.tolerance_only = ReadBool(At(j, "tolerance_only"));
  n.closed_cf = ReadCf(At(j, "closed_cf"));
  n.closed_penetrating = ReadBool(At(j, "closed_penetrating"));
  n.ik_solutions = ReadInt32(At(j, "ik_solutions"));
  const json& candidates = At(j, "candidates");
  if (!candidates.is_array()) throw BadRecord{};
  for (const json& c : candidates) n.candidates.push_back(ReadVector(c));
  const json& further = At(j, "further");
  if (!further.is_array()) throw BadRecord{};
  for (const json& f : further) {
    StateConfiguration c;
    c.origin = ReadConfigOrigin(At(f, "origin"));
    c.sample = ReadInt32(At(f, "sample"));
    c.source = ReadInt32(At(f, "source"));
    c.X_BA = ReadPose(At(f, "X_BA"));
    const json& fc = At(f, "candidates");
    if (!fc.is_array() || fc.empty()) throw BadRecord{};
    for (const json& q : fc) c.candidates.push_back(ReadVector(q));
    n.further.push_back(std::move(c));
  }
  n.seconds = ReadDouble(At(j, "seconds"));
  return n;
}

ArcResult ReadArc(const json& j) {
  ArcResult a;
  a.from = ReadInt32(At(j, "from"));
  a.to = ReadInt32(At(j, "to"));
  a.status = ReadArcStatus(At(j, "status"));
  if (!ParseArcReason(ReadString(At(j, "reason")), a)) throw BadRecord{};
  a.message = ReadString(At(j, "message"));
  a.failed_phase = ReadInt32(At(j, "failed_phase"));
  const json& phase_steps = At(j, "phase_steps");
  if (!phase_steps.is_array() || phase_steps.size() != 3) throw BadRecord{};
  for (size_t i = 0; i < 3; ++i) a.phase_steps[i] = ReadInt32(phase_steps[i]);
  a.steps = ReadInt32(At(j, "steps"));
  a.escapes = ReadInt32(At(j, "escapes"));
  a.phase2_unintended_springs = ReadBool(At(j, "phase2_unintended_springs"));
  a.start_configuration = ReadInt32(At(j, "start_configuration"));
  a.target_configuration = ReadInt32(At(j, "target_configuration"));
  a.attempts = ReadInt32(At(j, "attempts"));
  a.seconds = ReadDouble(At(j, "seconds"));
  const json& cfs_json = At(j, "cfs");
  if (!cfs_json.is_array()) throw BadRecord{};
  std::vector<contact::ContactFormation> cfs;
  for (const json& c : cfs_json) cfs.push_back(ReadCf(c));
  const json& points = At(j, "trajectory");
  if (!points.is_array()) throw BadRecord{};
  a.trajectory.reserve(points.size());
  for (const json& p : points) {
    if (!p.is_array() || p.size() != 4) throw BadRecord{};
    control::TrajectoryPoint t;
    t.phase = ReadInt32(p[0]);
    const long long cf = ReadInt(p[1]);
    if (cf < 0 || cf >= static_cast<long long>(cfs.size())) throw BadRecord{};
    t.cf = cfs[static_cast<size_t>(cf)];
    t.q = ReadVector(p[2]);
    t.X_WA = ReadPose(p[3]);
    a.trajectory.push_back(std::move(t));
  }
  return a;
}

std::string MismatchMessage(const fs::path& path) {
  return StrCat(path.string(),
                " was written for other inputs (scenario, graph or options changed); remove it "
                "or drop --resume");
}

[[noreturn]] void IoFail(const fs::path& path, std::string_view what, int err) {
  throw Error(ErrorCode::kIoError, StrCat(path.string(), ": ", what, ": ", std::strerror(err)));
}

std::string HeaderLine(std::string_view fingerprint) {
  return json({{"format", kCheckpointFormat}, {"fingerprint", fingerprint}}).dump() + "\n";
}

}  // namespace

std::string InputFingerprint(std::string_view inputs, const graph::ContactStateGraph& graph,
                             const VerifyRequest& request) {
  Fingerprint h;
  h.Add(kCheckpointFormat);
  h.Add(inputs);
  h.Add(graph::GraphToJson(graph).dump());
  // Every field of the request: a field added to VerifyRequest stops this line compiling until
  // it is fingerprinted below (or, like threads, shown not to change results).
  const auto& [mode, arc_check, start, samples, configurations, arc_attempts, arc_max_steps,
               free_clearance, seed, threads, q_reference, sample_translation, sample_rotation,
               sample_max_steps, spread_max_steps] = request;
  (void)threads;  // never changes a result
  Line opts;
  opts.Key("mode").String(std::string(ModeName(mode)));
  opts.Key("arc_check").String(std::string(ArcCheckName(arc_check)));
  opts.Key("configurations").Int(configurations);
  opts.Key("arc_attempts").Int(arc_attempts);
  opts.Key("arc_max_steps").Int(arc_max_steps);
  opts.Key("free_clearance").Double(free_clearance);
  opts.Key("seed").Raw(std::to_string(seed));
  opts.Key("samples").Int(samples);
  opts.Key("start").Raw(start ? std::to_string(*start) : std::string("null"));
  opts.Key("q_reference");
  if (q_reference) {
    opts.Vector(*q_reference);
  } else {
    opts.Raw("null");
  }
  opts.Key("sample_translation").Double(sample_translation);
  opts.Key("sample_rotation").Double(sample_rotation);
  opts.Key("sample_max_steps").Int(sample_max_steps);
  opts.Key("spread_max_steps").Int(spread_max_steps);
  h.Add(opts.Finish());
  return h.Hex();
}

std::string NodeRecordLine(const NodeResult& n) {
  Line l;
  l.Key("type").Raw("\"node\"");
  l.Key("id").Int(n.id);
  l.Key("cf").Cf(n.cf);
  l.Key("feasible").Bool(n.feasible);
  l.Key("reason").String(std::string(NodeReasonName(n.reason)));
  l.Key("message").String(n.message);
  l.Key("q").Vector(n.q);
  l.Key("X_BA").PoseValue(n.X_BA);
  l.Key("sample").Int(n.sample);
  l.Key("lifted_source").Int(n.lifted_source);
  l.Key("samples_tried").Int(n.samples_tried);
  l.Key("tolerance_only").Bool(n.tolerance_only);
  l.Key("closed_cf").Cf(n.closed_cf);
  l.Key("closed_penetrating").Bool(n.closed_penetrating);
  l.Key("ik_solutions").Int(n.ik_solutions);
  l.Key("candidates").Vectors(n.candidates);
  l.Key("further").Raw("[");
  for (size_t i = 0; i < n.further.size(); ++i) {
    const StateConfiguration& c = n.further[i];
    if (i) l.Raw(",");
    l.Raw("{");
    l.Key("origin").String(std::string(ConfigOriginName(c.origin)));
    l.Key("sample").Int(c.sample);
    l.Key("source").Int(c.source);
    l.Key("X_BA").PoseValue(c.X_BA);
    l.Key("candidates").Vectors(c.candidates).Raw("}");
  }
  l.Raw("]");
  l.Key("seconds").Double(n.seconds);
  return l.Finish();
}

std::string ArcRecordLine(const ArcResult& a) {
  Line l;
  l.Key("type").Raw("\"arc\"");
  l.Key("from").Int(a.from);
  l.Key("to").Int(a.to);
  l.Key("status").String(std::string(ArcStatusName(a.status)));
  l.Key("reason").String(std::string(ArcReasonName(a)));
  l.Key("message").String(a.message);
  l.Key("failed_phase").Int(a.failed_phase);
  l.Key("phase_steps")
      .Raw("[")
      .Int(a.phase_steps[0])
      .Raw(",")
      .Int(a.phase_steps[1])
      .Raw(",")
      .Int(a.phase_steps[2])
      .Raw("]");
  l.Key("steps").Int(a.steps);
  l.Key("escapes").Int(a.escapes);
  l.Key("phase2_unintended_springs").Bool(a.phase2_unintended_springs);
  l.Key("start_configuration").Int(a.start_configuration);
  l.Key("target_configuration").Int(a.target_configuration);
  l.Key("attempts").Int(a.attempts);
  l.Key("seconds").Double(a.seconds);
  // The CFs along the trajectory, each once; every point names its CF by index.
  std::vector<const contact::ContactFormation*> cfs;
  std::vector<size_t> index(a.trajectory.size());
  for (size_t i = 0; i < a.trajectory.size(); ++i) {
    const contact::ContactFormation& cf = a.trajectory[i].cf;
    size_t k = 0;
    if (i > 0 && a.trajectory[i - 1].cf == cf) {
      k = index[i - 1];
    } else {
      while (k < cfs.size() && !(*cfs[k] == cf)) ++k;
      if (k == cfs.size()) cfs.push_back(&cf);
    }
    index[i] = k;
  }
  l.Key("cfs").Raw("[");
  for (size_t k = 0; k < cfs.size(); ++k) {
    if (k) l.Raw(",");
    l.Cf(*cfs[k]);
  }
  l.Raw("]");
  l.Key("trajectory").Raw("[");
  for (size_t i = 0; i < a.trajectory.size(); ++i) {
    const control::TrajectoryPoint& p = a.trajectory[i];
    if (i) l.Raw(",");
    l.Raw("[").Int(p.phase).Raw(",").Int(static_cast<long long>(index[i])).Raw(",");
    l.Vector(p.q).Raw(",").PoseValue(p.X_WA).Raw("]");
  }
  l.Raw("]");
  return l.Finish();
}

CheckpointContents ReadCheckpoint(const fs::path& path, std::string_view fingerprint) {
  std::ifstream in(path, std::ios::binary);
  if (!in) IoFail(path, "cannot read the checkpoint", errno);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) IoFail(path, "cannot read the checkpoint", errno);
  const std::string text = std::move(buffer).str();

  CheckpointContents out;
  size_t pos = 0;
  int line_no = 0;
  auto next_line = [&](std::string_view* line) {
    const size_t end = text.find('\n', pos);
    if (end == std::string::npos) return false;  // none, or a partial last line
    *line = std::string_view(text).substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    return true;
  };
  std::string_view line;
  if (!next_line(&line)) {
    throw Error(ErrorCode::kParseError,
                StrCat(path.string(), ": not a cfverify checkpoint (no header line)"));
  }
  const json header = json::parse(line, nullptr, false);
  if (header.is_discarded() || !header.is_object() || !header.contains("format") ||
      !header["format"].is_string()) {
    throw Error(ErrorCode::kParseError,
                StrCat(path.string(), ":1: not a cfverify checkpoint header"));
  }
  if (header["format"] != kCheckpointFormat || !header.contains("fingerprint") ||
      header["fingerprint"] != fingerprint) {
    throw Error(ErrorCode::kInvalidArgument, MismatchMessage(path));
  }
  out.valid_bytes = pos;
  while (true) {
    const size_t start = pos;
    const int start_line = line_no + 1;
    bool ok = next_line(&line);
    if (ok) {
      const json record = json::parse(line, nullptr, false);
      try {
        const std::string type = ReadString(At(record, "type"));
        if (type == "node") {
          NodeResult n = ReadNode(record);
          const int id = n.id;
          out.nodes.insert_or_assign(id, std::move(n));
        } else if (type == "arc") {
          ArcResult a = ReadArc(record);
          const std::pair<int, int> key{a.from, a.to};
          out.arcs.insert_or_assign(key, std::move(a));
        } else {
          ok = false;
        }
      } catch (const BadRecord&) {
        ok = false;
      } catch (const json::exception&) {
        ok = false;
      }
    }
    if (!ok) {
      if (start < text.size()) {
        out.ignored_bytes = text.size() - start;
        out.ignored_line = start_line;
      }
      break;
    }
    out.valid_bytes = pos;
  }
  return out;
}

// ---- CheckpointWriter ----

std::unique_ptr<CheckpointWriter> CheckpointWriter::Create(const fs::path& path,
                                                           std::string_view fingerprint) {
  const std::string header = HeaderLine(fingerprint);
  io::WriteFileAtomically(path, header);
  return Append(path, header.size());
}

std::unique_ptr<CheckpointWriter> CheckpointWriter::Append(const fs::path& path,
                                                           std::uintmax_t valid_bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) IoFail(path, "cannot open the checkpoint", errno);
  if (::ftruncate(fd, static_cast<off_t>(valid_bytes)) != 0 || ::lseek(fd, 0, SEEK_END) < 0) {
    const int err = errno;
    ::close(fd);
    IoFail(path, "cannot continue the checkpoint", err);
  }
  return std::unique_ptr<CheckpointWriter>(new CheckpointWriter(path, fd));
}

CheckpointWriter::~CheckpointWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void CheckpointWriter::WriteLine(const std::string& line) {
  std::lock_guard lock(mutex_);
  if (fd_ < 0) throw Error(ErrorCode::kInternal, StrCat(path_.string(), ": checkpoint closed"));
  size_t written = 0;
  while (written < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + written, line.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      IoFail(path_, "cannot write the checkpoint", errno);
    }
    written += static_cast<size_t>(n);
  }
  ++records_;
}

void CheckpointWriter::Add(const NodeResult& node) { WriteLine(NodeRecordLine(node)); }
void CheckpointWriter::Add(const ArcResult& arc) { WriteLine(ArcRecordLine(arc)); }

void CheckpointWriter::Remove() {
  std::lock_guard lock(mutex_);
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  std::error_code ec;
  fs::remove(path_, ec);
  if (ec) {
    throw Error(ErrorCode::kIoError,
                StrCat(path_.string(), ": cannot remove the checkpoint: ", ec.message()));
  }
}

void AttachCheckpoint(VerifyOptions& options, CheckpointWriter& writer,
                      const CheckpointContents& restored) {
  options.on_node_done = [&writer](const NodeResult& n) { writer.Add(n); };
  options.on_arc_done = [&writer](const ArcResult& a) { writer.Add(a); };
  options.restored_nodes = &restored.nodes;
  options.restored_arcs = &restored.arcs;
}

}  // namespace cfverify::verify
