// The bundled scenarios the demo runs (data/scenarios): verified, written as a result
// directory, and every witness CSV read back and replayed: forward kinematics of each row's
// joint vector puts A in the row's CF (never penetrating, within the joint limits), consecutive
// rows are close in joint space, the first row is the from-node's joint vector and the last
// puts A at the to-node's configuration (within the goal tolerance).
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cfverify/common/data_dir.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/contact/neighbours.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/verify/scenario_problem.h"
#include "cfverify/verify/verify.h"

namespace cfverify::verify {
namespace {

namespace fs = std::filesystem;

struct CsvRow {
  int step = 0, phase = 0;
  Eigen::VectorXd q;
  std::string cf;
};

// Reads a witness CSV: header step,phase,<joints>,cf; the CF is the last, quoted field.
std::vector<CsvRow> ReadCsv(const fs::path& path, int joints) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("step,phase,", 0), 0u) << path;
  std::vector<CsvRow> rows;
  while (std::getline(in, line)) {
    CsvRow row;
    const size_t quote = line.find('"');
    row.cf = quote == std::string::npos ? line.substr(line.rfind(',') + 1)
                                        : line.substr(quote + 1, line.rfind('"') - quote - 1);
    std::istringstream fields(line.substr(0, quote == std::string::npos ? line.rfind(',') : quote));
    std::string f;
    std::getline(fields, f, ',');
    row.step = std::stoi(f);
    std::getline(fields, f, ',');
    row.phase = std::stoi(f);
    row.q.resize(joints);
    for (int j = 0; j < joints; ++j) {
      std::getline(fields, f, ',');
      row.q[j] = std::stod(f);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string CfText(const contact::ContactFormation& cf) { return cf.ToString(); }

class BundledScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(BundledScenario, EveryWitnessCsvReplays) {
  const fs::path file = RepositoryDataDir() / "scenarios" / (GetParam() + ".yaml");
  std::ostringstream log;
  const LoadedScenario l = LoadScenarioForVerification(file, log);
  VerifyOptions options = VerifyOptionsOf(l.scenario.verify);
  const VerifyResult r = Verify(l.problem(), options);
  const fs::path out = fs::temp_directory_path() / ("cfverify_bundled_" + GetParam());
  fs::remove_all(out);
  WriteResultDirectory(out, l.graph, r);

  const control::ControllerModel& m = *l.models.held;
  robot::RobotWorkspace rws(m.robot());
  const double tol = m.params().contact_tolerance;
  const nlohmann::json doc = nlohmann::json::parse(std::ifstream(out / "result.json"));
  int replayed = 0;
  for (const auto& arc : doc.at("arcs")) {
    if (arc.at("status") != "feasible") continue;
    SCOPED_TRACE(::testing::Message() << "arc " << arc.at("from") << "->" << arc.at("to"));
    const auto node = [&](int id) -> const NodeResult& {
      for (const NodeResult& n : r.nodes) {
        if (n.id == id) return n;
      }
      throw std::runtime_error("no node");
    };
    const NodeResult &from = node(arc.at("from")), &to = node(arc.at("to"));
    const std::vector<CsvRow> rows =
        ReadCsv(out / arc.at("trajectory").get<std::string>(), m.robot().num_joints());
    ASSERT_GE(rows.size(), 2u);
    // The CSV's numbers are exact (shortest round trip): the first row is the from-node's q.
    EXPECT_EQ(rows.front().q, from.q);
    double largest_step = 0.0;
    for (size_t i = 0; i < rows.size(); ++i) {
      const contact::ContactResult c =
          contact::DetectContacts(m.a(), m.b(), m.PoseOfA(rws, rows[i].q), m.X_WB(), {tol, false});
      ASSERT_FALSE(c.penetrating) << "row " << i;
      ASSERT_EQ(CfText(c.cf), rows[i].cf) << "row " << i;
      // Between CF_i and CF_j the motion may pass through boundary states of CF_i (a face
      // leaving a face edge first: face-edge on the way from face-face to no contact), never
      // through a CF outside CF_i's closure.
      ASSERT_TRUE(c.cf == from.cf ||
                  contact::IsLessConstrainedNeighbour(m.a(), m.b(), from.cf, c.cf))
          << "row " << i << " phase " << rows[i].phase << ": " << rows[i].cf << " is outside "
          << CfText(from.cf);
      ASSERT_TRUE(m.robot().IsWithinLimits(rows[i].q)) << "row " << i;
      if (i > 0) {
        largest_step = std::max(largest_step, (rows[i].q - rows[i - 1].q).cwiseAbs().maxCoeff());
      }
    }
    EXPECT_LT(largest_step, 1e-3);  // rad
    // The last row puts A within the goal tolerance of the to-node's configuration.
    const Pose X_end = m.PoseOfA(rws, rows.back().q), X_to = m.PoseOfA(rws, to.q);
    double d = 0.0;
    for (const Eigen::Vector3d& p : m.anchors_A()) d = std::max(d, (X_end * p - X_to * p).norm());
    EXPECT_LE(d, m.params().goal_tolerance * (1 + 1e-9));
    ++replayed;
  }
  EXPECT_GT(replayed, 0);
  fs::remove_all(out);
}

INSTANTIATE_TEST_SUITE_P(Demo, BundledScenario, ::testing::Values("peg_in_hole", "cube_in_corner"));

}  // namespace
}  // namespace cfverify::verify
