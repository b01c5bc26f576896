#include "cfverify/verify/checkpoint.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/control/test_cases.h"
#include "cfverify/control/test_util.h"
#include "cfverify/verify/test_graphs.h"

namespace cfverify::verify {
namespace {

namespace fs = std::filesystem;
using contact::ContactFormation;
using contact::PcType;
using control::ControllerModel;
using Eigen::Vector3d;
using Eigen::VectorXd;
using ::testing::HasSubstr;
using namespace control::testing;
using namespace verify::testing;

// ---- The hand-made graph (test_graphs.h), with the fence beside the cube's -y face that
// blocks node 2's own configuration (sampling finds another one) ----
const ControllerModel& FencedModel() {
  static const ControllerModel m = HeldWith(Table().scene, {Fence()});
  return m;
}

const ControllerModel& FreeModel() {
  static const ControllerModel m = Free(Table().scene);
  return m;
}

Problem TheProblem() { return {&FencedModel(), &FreeModel(), &Table().graph}; }

VerifyOptions BaseOptions(Mode mode = Mode::kTraversal) {
  VerifyOptions o;
  o.mode = mode;
  o.samples = 20;
  o.seed = 3;
  o.threads = 2;
  return o;
}

// A temporary folder, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() /
           ("cfverify_checkpoint_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void AppendBytes(const fs::path& p, std::string_view bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::app);
  out << bytes;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void ExpectSameBits(const VectorXd& a, const VectorXd& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(SameBits(a[i], b[i])) << what << "[" << i << "]: " << a[i] << " vs " << b[i];
  }
}

void ExpectSameBits(const Pose& a, const Pose& b, const std::string& what) {
  for (int i = 0; i < 16; ++i) {
    EXPECT_TRUE(SameBits(a.matrix().data()[i], b.matrix().data()[i])) << what << " entry " << i;
  }
}

void ExpectSameNode(const NodeResult& a, const NodeResult& b) {
  const std::string what = "node " + std::to_string(a.id);
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.cf, b.cf) << what;
  EXPECT_EQ(a.feasible, b.feasible) << what;
  EXPECT_EQ(a.reason, b.reason) << what;
  EXPECT_EQ(a.message, b.message) << what;
  ExpectSameBits(a.q, b.q, what + " q");
  ExpectSameBits(a.X_BA, b.X_BA, what + " X_BA");
  EXPECT_EQ(a.sample, b.sample) << what;
  EXPECT_EQ(a.samples_tried, b.samples_tried) << what;
  EXPECT_EQ(a.tolerance_only, b.tolerance_only) << what;
  EXPECT_EQ(a.closed_cf, b.closed_cf) << what;
  EXPECT_EQ(a.closed_penetrating, b.closed_penetrating) << what;
  EXPECT_EQ(a.ik_solutions, b.ik_solutions) << what;
  ASSERT_EQ(a.candidates.size(), b.candidates.size()) << what;
  for (size_t i = 0; i < a.candidates.size(); ++i) {
    ExpectSameBits(a.candidates[i], b.candidates[i], what + " candidate " + std::to_string(i));
  }
  EXPECT_TRUE(SameBits(a.seconds, b.seconds)) << what;
}

// `seconds` is compared when `timings` (a record read back), not between two runs.
void ExpectSameArc(const ArcResult& a, const ArcResult& b, bool timings = true) {
  const std::string what = "arc " + std::to_string(a.from) + "->" + std::to_string(a.to);
  EXPECT_EQ(a.from, b.from);
  EXPECT_EQ(a.to, b.to);
  EXPECT_EQ(a.status, b.status) << what;
  EXPECT_EQ(a.reason, b.reason) << what;
  EXPECT_EQ(a.motion, b.motion) << what;
  EXPECT_EQ(a.message, b.message) << what;
  EXPECT_EQ(a.failed_phase, b.failed_phase) << what;
  EXPECT_EQ(a.phase_steps, b.phase_steps) << what;
  EXPECT_EQ(a.steps, b.steps) << what;
  EXPECT_EQ(a.escapes, b.escapes) << what;
  EXPECT_EQ(a.phase2_unintended_springs, b.phase2_unintended_springs) << what;
  if (timings) {
    EXPECT_TRUE(SameBits(a.seconds, b.seconds)) << what;
  }
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size()) << what;
  for (size_t i = 0; i < a.trajectory.size(); ++i) {
    const control::TrajectoryPoint &p = a.trajectory[i], &r = b.trajectory[i];
    const std::string row = what + " row " + std::to_string(i);
    ASSERT_EQ(p.phase, r.phase) << row;
    ASSERT_EQ(p.cf, r.cf) << row;
    ExpectSameBits(p.q, r.q, row + " q");
    ExpectSameBits(p.X_WA, r.X_WA, row + " X_WA");
    if (::testing::Test::HasFailure()) return;
  }
}

// A fresh run of the fenced table case, journalled; computed once.
struct JournalledRun {
  VerifyResult result;
  std::vector<NodeResult> node_records;  // as the hooks saw them
  std::vector<ArcResult> arc_records;
};

const JournalledRun& FreshRun(Mode mode) {
  static std::map<Mode, JournalledRun> runs;
  auto it = runs.find(mode);
  if (it != runs.end()) return it->second;
  JournalledRun run;
  VerifyOptions o = BaseOptions(mode);
  o.on_node_done = [&](const NodeResult& n) { run.node_records.push_back(n); };
  o.on_arc_done = [&](const ArcResult& a) { run.arc_records.push_back(a); };
  run.result = Verify(TheProblem(), o);
  std::printf("[ verify ] %s", Summary(run.result).c_str());
  return runs.emplace(mode, std::move(run)).first->second;
}

TEST(Checkpoint, NodeAndArcRecordsRoundTripBitForBit) {
  TempDir dir;
  const fs::path journal = dir.path / std::string(kCheckpointFileName);
  const JournalledRun& run = FreshRun(Mode::kTraversal);
  ASSERT_EQ(run.node_records.size(), 5u);
  ASSERT_GE(run.arc_records.size(), 3u);
  // Node 2 is feasible at a sample: its X_BA is a computed pose, not the graph's.
  EXPECT_GT(run.node_records.size(), 2u);

  // Awkward values too: non-finite, negative zero, subnormal, extremes, a non-affine last row.
  NodeResult odd;
  odd.id = 17;
  odd.cf = Cf(
      {{PcType::kEdgeEdgeCross, contact::ParseElementRef("e3"), contact::ParseElementRef("e11")}});
  odd.message = "quotes \" and \\ backslashes\n and a tab\t, unicode: \u00e9";
  odd.q = VectorXd(7);
  odd.q << std::numbers::pi, -0.0, std::numeric_limits<double>::denorm_min(),
      std::numeric_limits<double>::max(), std::numeric_limits<double>::quiet_NaN(),
      std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity();
  odd.X_BA = RotatedAbout(At({0.1, 1.0 / 3.0, -2e-17}), {0.3, 0.2, 0.1},
                          Vector3d(1, 2, 3).normalized(), 0.7);
  odd.X_BA.matrix()(3, 1) = 1e-300;
  odd.candidates = {odd.q.head(3), VectorXd(0)};
  odd.seconds = 0.1 + 0.2;
  odd.tolerance_only = true;  // the crossing becomes a vertex's contact once closed
  odd.closed_cf =
      Cf({{PcType::kEdgeVertex, contact::ParseElementRef("e3"), contact::ParseElementRef("v8")}});
  odd.closed_penetrating = true;
  // An arc whose witness needed phase 2's second try (none of the table's does).
  ArcResult odd_arc = run.arc_records[0];
  odd_arc.from = 17;
  odd_arc.phase2_unintended_springs = true;

  {
    auto writer = CheckpointWriter::Create(journal, "0123456789abcdef");
    for (const NodeResult& n : run.node_records) writer->Add(n);
    for (const ArcResult& a : run.arc_records) writer->Add(a);
    writer->Add(odd);
    writer->Add(odd_arc);
    EXPECT_EQ(writer->records_written(),
              static_cast<int>(run.node_records.size() + run.arc_records.size() + 2));
  }
  const CheckpointContents c = ReadCheckpoint(journal, "0123456789abcdef");
  EXPECT_EQ(c.ignored_bytes, 0u);
  EXPECT_EQ(c.ignored_line, 0);
  EXPECT_EQ(c.valid_bytes, fs::file_size(journal));
  ASSERT_EQ(c.nodes.size(), run.node_records.size() + 1);
  ASSERT_EQ(c.arcs.size(), run.arc_records.size() + 1);
  for (const NodeResult& n : run.node_records) ExpectSameNode(n, c.nodes.at(n.id));
  for (const ArcResult& a : run.arc_records) ExpectSameArc(a, c.arcs.at({a.from, a.to}));
  ExpectSameArc(odd_arc, c.arcs.at({17, odd_arc.to}));
  EXPECT_TRUE(c.arcs.at({17, odd_arc.to}).phase2_unintended_springs);
  const NodeResult& o = c.nodes.at(17);
  EXPECT_EQ(o.message, odd.message);
  EXPECT_EQ(o.cf, odd.cf);
  ASSERT_EQ(o.q.size(), 7);
  for (int i : {0, 1, 2, 3, 5, 6}) EXPECT_TRUE(SameBits(o.q[i], odd.q[i])) << i;
  EXPECT_TRUE(std::signbit(o.q[1]));
  EXPECT_TRUE(std::isnan(o.q[4]));
  ExpectSameBits(o.X_BA, odd.X_BA, "odd X_BA");
  ASSERT_EQ(o.candidates.size(), 2u);
  EXPECT_EQ(o.candidates[1].size(), 0);
  EXPECT_TRUE(SameBits(o.seconds, odd.seconds));
  // Each record is one line.
  const std::string text = Slurp(journal);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'),
            static_cast<long>(1 + run.node_records.size() + run.arc_records.size() + 2));
}

TEST(Checkpoint, APartialLastLineIsIgnoredAndCutOffBeforeAppending) {
  TempDir dir;
  const fs::path journal = dir.path / std::string(kCheckpointFileName);
  const JournalledRun& run = FreshRun(Mode::kTraversal);
  {
    auto writer = CheckpointWriter::Create(journal, "fp");
    writer->Add(run.node_records[0]);
    writer->Add(run.arc_records[0]);
  }
  const std::uintmax_t complete = fs::file_size(journal);
  // A kill in the middle of the next record's write.
  const std::string next = ArcRecordLine(run.arc_records[1]);
  AppendBytes(journal, next.substr(0, next.size() / 2));
  CheckpointContents c = ReadCheckpoint(journal, "fp");
  EXPECT_EQ(c.nodes.size(), 1u);
  EXPECT_EQ(c.arcs.size(), 1u);
  EXPECT_EQ(c.valid_bytes, complete);
  EXPECT_EQ(c.ignored_bytes, next.size() / 2);
  EXPECT_EQ(c.ignored_line, 4);
  // Only the '\n' missing: still partial.
  {
    auto writer = CheckpointWriter::Append(journal, c.valid_bytes);
    EXPECT_EQ(fs::file_size(journal), complete);
  }
  AppendBytes(journal, next.substr(0, next.size() - 1));
  c = ReadCheckpoint(journal, "fp");
  EXPECT_EQ(c.arcs.size(), 1u);
  EXPECT_EQ(c.valid_bytes, complete);
  // Appending cuts the partial line off first.
  {
    auto writer = CheckpointWriter::Append(journal, c.valid_bytes);
    writer->Add(run.arc_records[1]);
  }
  c = ReadCheckpoint(journal, "fp");
  EXPECT_EQ(c.arcs.size(), 2u);
  EXPECT_EQ(c.ignored_bytes, 0u);
  EXPECT_EQ(Slurp(journal).substr(complete), next);
  // A garbled complete line ends the usable part too (with everything after it).
  AppendBytes(journal, "{\"type\":\"arc\",\"from\":1}\n");
  AppendBytes(journal, NodeRecordLine(run.node_records[1]));
  c = ReadCheckpoint(journal, "fp");
  EXPECT_EQ(c.nodes.size(), 1u);
  EXPECT_EQ(c.arcs.size(), 2u);
  EXPECT_EQ(c.ignored_line, 5);
  EXPECT_EQ(c.valid_bytes, complete + next.size());
}

TEST(Checkpoint, AFingerprintMismatchIsDetected) {
  TempDir dir;
  const fs::path journal = dir.path / std::string(kCheckpointFileName);
  const graph::ContactStateGraph& g = Table().graph;
  const VerifyOptions o = BaseOptions();
  const std::string fp = InputFingerprint("scenario bytes", g, o);
  EXPECT_EQ(fp.size(), 16u);
  EXPECT_EQ(fp, InputFingerprint("scenario bytes", g, o));
  // The thread count and the callbacks do not change results, so not the fingerprint.
  VerifyOptions same = o;
  same.threads = 1;
  same.progress = [](int, int, int, int) {};
  EXPECT_EQ(fp, InputFingerprint("scenario bytes", g, same));
  // Everything else that changes results does.
  std::vector<VerifyOptions> other(14, o);
  other[0].mode = Mode::kParallel;
  other[1].seed = 4;
  other[2].samples = 3;
  other[3].start = 0;
  other[4].q_reference = VectorXd::Zero(6);
  other[5].sample_rotation = 0.3;
  other[6].sample_max_steps = 100;
  other[7].arc_check = ArcCheck::kStrict;
  other[8].configurations = 2;
  other[9].arc_attempts = 2;
  other[10].arc_max_steps = 100;
  other[11].free_clearance = 0.01;
  other[12].spread_max_steps = 100;
  other[13].sample_translation = 0.02;
  for (size_t i = 0; i < other.size(); ++i) {
    EXPECT_NE(fp, InputFingerprint("scenario bytes", g, other[i])) << i;
  }
  EXPECT_NE(fp, InputFingerprint("scenario byteS", g, o));
  graph::ContactStateGraph g2 = g;
  g2.arcs.pop_back();
  EXPECT_NE(fp, InputFingerprint("scenario bytes", g2, o));

  CheckpointWriter::Create(journal, fp);
  EXPECT_NO_THROW(ReadCheckpoint(journal, fp));
  try {
    ReadCheckpoint(journal, InputFingerprint("scenario bytes", g, other[1]));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_EQ(std::string(e.what()),
              journal.string() +
                  " was written for other inputs (scenario, graph or options changed); remove "
                  "it or drop --resume");
  }
  // Not a checkpoint at all.
  std::ofstream(journal, std::ios::trunc) << "hello\n";
  EXPECT_THAT([&] { ReadCheckpoint(journal, fp); },
              ::testing::ThrowsMessage<Error>(HasSubstr("not a cfverify checkpoint header")));
  // Creating replaces an old journal.
  auto writer = CheckpointWriter::Create(journal, fp);
  EXPECT_TRUE(ReadCheckpoint(journal, fp).nodes.empty());
  writer->Remove();
  EXPECT_FALSE(fs::exists(journal));
}

// The heart of resuming: a run given some results restored gives exactly the result of a
// fresh run, and computes (and journals) only the others.
void ExpectResumedRunIsIdentical(Mode mode, const std::set<int>& node_ids, int arc_stride) {
  const JournalledRun& fresh = FreshRun(mode);
  CheckpointContents restored;
  for (const NodeResult& n : fresh.node_records) {
    if (node_ids.count(n.id)) restored.nodes[n.id] = n;
  }
  // Only with every node restored can the arc results be (a journal never has an arc without
  // both its nodes, since the arc checks follow the node checks).
  if (node_ids.size() == fresh.node_records.size()) {
    for (size_t k = 0; k < fresh.arc_records.size(); k += arc_stride) {
      const ArcResult& a = fresh.arc_records[k];
      restored.arcs[{a.from, a.to}] = a;
    }
  }
  TempDir dir;
  const fs::path journal = dir.path / std::string(kCheckpointFileName);
  auto writer = CheckpointWriter::Create(journal, "fp");
  VerifyOptions o = BaseOptions(mode);
  AttachCheckpoint(o, *writer, restored);
  const VerifyResult r = Verify(TheProblem(), o);
  EXPECT_EQ(ResultToJson(r).dump(2), ResultToJson(fresh.result).dump(2));
  EXPECT_EQ(r.nodes_restored, static_cast<int>(restored.nodes.size()));
  EXPECT_EQ(r.arcs_restored, static_cast<int>(restored.arcs.size()));
  ASSERT_EQ(r.arcs.size(), fresh.result.arcs.size());
  for (size_t k = 0; k < r.arcs.size(); ++k) {
    ExpectSameArc(r.arcs[k], fresh.result.arcs[k], /*timings=*/false);
  }
  for (size_t i = 0; i < r.nodes.size(); ++i) {
    ExpectSameBits(r.nodes[i].q, fresh.result.nodes[i].q, "q of node " + std::to_string(i));
  }
  // Only what was not restored was journalled.
  const CheckpointContents j = ReadCheckpoint(journal, "fp");
  EXPECT_EQ(j.nodes.size() + restored.nodes.size(), fresh.node_records.size());
  EXPECT_EQ(j.arcs.size() + restored.arcs.size(), fresh.arc_records.size());
  for (const auto& [id, n] : j.nodes) EXPECT_EQ(restored.nodes.count(id), 0u) << id;
}

TEST(Resume, HalfTheArcsRestoredGiveTheFreshResult) {
  ExpectResumedRunIsIdentical(Mode::kTraversal, {0, 1, 2, 3, 4}, 2);
}

TEST(Resume, EverythingRestoredGivesTheFreshResult) {
  ExpectResumedRunIsIdentical(Mode::kTraversal, {0, 1, 2, 3, 4}, 1);
}

// The branch of every node is chosen nearest the start node's: restoring the start node (4,
// the free state) but not the others, or the others but not it, changes no choice.
TEST(Resume, SomeNodesRestoredGiveTheFreshResult) {
  ExpectResumedRunIsIdentical(Mode::kTraversal, {4}, 1);
  ExpectResumedRunIsIdentical(Mode::kTraversal, {0, 1, 2, 3}, 1);
  ExpectResumedRunIsIdentical(Mode::kTraversal, {}, 1);
}

TEST(Resume, TheParallelModeResumesToo) {
  ExpectResumedRunIsIdentical(Mode::kParallel, {0, 1, 2, 3, 4}, 2);
}

// Restored entries that do not belong to the graph's nodes are not used.
TEST(Resume, ForeignRestoredResultsAreIgnored) {
  const JournalledRun& fresh = FreshRun(Mode::kTraversal);
  std::map<int, NodeResult> nodes;
  NodeResult wrong = fresh.node_records[0];
  wrong.cf = ContactFormation{};  // not node wrong.id's CF
  wrong.feasible = false;
  nodes[wrong.id] = wrong;
  std::map<std::pair<int, int>, ArcResult> arcs;
  ArcResult unchecked;
  unchecked.from = 0;
  unchecked.to = 1;
  arcs[{0, 1}] = unchecked;
  VerifyOptions o = BaseOptions();
  o.restored_nodes = &nodes;
  o.restored_arcs = &arcs;
  const VerifyResult r = Verify(TheProblem(), o);
  EXPECT_EQ(r.nodes_restored, 0);
  EXPECT_EQ(r.arcs_restored, 0);
  EXPECT_EQ(ResultToJson(r).dump(2), ResultToJson(fresh.result).dump(2));
}

}  // namespace
}  // namespace cfverify::verify
