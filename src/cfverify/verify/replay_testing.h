#pragma once

// Independent replay of joint motions of the held A, for the tests: each state is posed again
// by forward kinematics and checked afresh (joint limits, link collisions, contacts detected
// anew, no penetration), consecutive states are close in joint space, and each state's CF is
// one the motion may pass through.

#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cfverify/contact/contact_detector.h"
#include "cfverify/contact/neighbours.h"
#include "cfverify/control/controller.h"
#include "cfverify/robot/collision.h"
#include "cfverify/robot/kinematics.h"

namespace cfverify::verify::testing {

// One state of a replayed motion: a joint vector and the CF it claims (as text).
struct ReplayRow {
  Eigen::VectorXd q;
  std::string cf;
};

inline std::vector<ReplayRow> RowsOf(const std::vector<control::TrajectoryPoint>& t) {
  std::vector<ReplayRow> rows;
  for (const control::TrajectoryPoint& p : t) rows.push_back({p.q, p.cf.ToString()});
  return rows;
}

// Success when every row replays (see above), each step moves no joint by max_joint_step or
// more, and `cf_allowed` accepts each row's detected CF.
inline ::testing::AssertionResult Replays(
    const control::ControllerModel& m, const std::vector<ReplayRow>& rows,
    const std::function<bool(const contact::ContactFormation&)>& cf_allowed,
    double max_joint_step = 1e-3) {
  robot::RobotWorkspace rws(m.held()->robot());
  robot::CollisionWorkspace cws(m.held()->scene());
  const double tol = m.params().contact_tolerance;
  if (rows.empty()) return ::testing::AssertionFailure() << "no rows";
  for (size_t i = 0; i < rows.size(); ++i) {
    const Eigen::VectorXd& q = rows[i].q;
    if (!m.held()->robot().IsWithinLimits(q)) {
      return ::testing::AssertionFailure() << "row " << i << " is beyond the joint limits";
    }
    if (auto hit = robot::FindFirstCollision(m.held()->scene(), cws, q)) {
      return ::testing::AssertionFailure() << "row " << i << ": '" << hit->first_name
                                           << "' collides with '" << hit->second_name << "'";
    }
    const contact::ContactResult c =
        contact::DetectContacts(m.a(), m.b(), m.held()->PoseOfA(rws, q), m.X_WB(), {tol, false});
    if (c.penetrating) {
      return ::testing::AssertionFailure() << "row " << i << " penetrates by " << c.depth;
    }
    if (c.cf.ToString() != rows[i].cf) {
      return ::testing::AssertionFailure()
             << "row " << i << " claims " << rows[i].cf << ", detected " << c.cf.ToString();
    }
    if (!cf_allowed(c.cf)) {
      return ::testing::AssertionFailure() << "row " << i << ": CF " << c.cf.ToString()
                                           << " is not one the motion may pass through";
    }
    if (i > 0) {
      const double step = (q - rows[i - 1].q).cwiseAbs().maxCoeff();
      if (step >= max_joint_step) {
        return ::testing::AssertionFailure()
               << "row " << i << ": a joint step of " << step << " rad";
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// The CFs a relaxation CF_i -> CF_j may pass through: CF_i, the CFs in its closure (one of its
// elements replaced by a boundary element), CF_j.
inline std::function<bool(const contact::ContactFormation&)> RelaxationCfs(
    const control::ControllerModel& m, const contact::ContactFormation& from,
    const contact::ContactFormation& to) {
  return [&m, from, to](const contact::ContactFormation& cf) {
    return cf == from || cf == to || contact::IsLessConstrainedNeighbour(m.a(), m.b(), from, cf);
  };
}

}  // namespace cfverify::verify::testing
