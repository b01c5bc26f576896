// Proves that a controller step allocates no memory once BeginMotion has sized the workspace:
// for a free A and for A held by the Kuka 361 (contact query, unintended-EC refreshes, FK and
// Jacobian, eigenvalues, damped least squares, collision query, integration). This executable
// replaces malloc & co. (glibc forwards to __libc_malloc & co.) and counts the calls made while
// a flag is up, so allocations anywhere, Eigen, KDL and FCL included, are seen. Under
// AddressSanitizer (which owns malloc) it is skipped.

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cfverify/control/controller.h"
#include "cfverify/control/test_cases.h"
#include "cfverify/control/test_util.h"

#if defined(__SANITIZE_ADDRESS__)
#define CFVERIFY_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CFVERIFY_COUNT_MALLOC 0
#endif
#endif
#ifndef CFVERIFY_COUNT_MALLOC
#define CFVERIFY_COUNT_MALLOC 1
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

#if CFVERIFY_COUNT_MALLOC
extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* p, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void __libc_free(void* p);

static void Count() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
void* malloc(size_t size) {
  Count();
  return __libc_malloc(size);
}
void* calloc(size_t count, size_t size) {
  Count();
  return __libc_calloc(count, size);
}
void* realloc(void* p, size_t size) {
  Count();
  return __libc_realloc(p, size);
}
void* memalign(size_t alignment, size_t size) {
  Count();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) {
  Count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  Count();
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : ENOMEM;
}
void free(void* p) { __libc_free(p); }
}
#endif

namespace cfverify::control {
namespace {

template <typename F>
long CountAllocations(F&& body) {
  g_allocations = 0;
  g_counting = true;
  body();
  g_counting = false;
  return g_allocations.load();
}

std::vector<double>* g_escape = nullptr;  // keeps the compiler from eliding the allocation

TEST(NoAllocation, CounterSeesAllocations) {
  if (!CFVERIFY_COUNT_MALLOC) GTEST_SKIP() << "malloc is owned by the sanitizer";
  const long n = CountAllocations([] { g_escape = new std::vector<double>(100); });
  delete g_escape;
  EXPECT_GE(n, 2);
}

// Runs `steps` steps of `task` from `state` (restarting from the start when the motion ends),
// counting allocations after a BeginMotion. Returns the number of steps that moved A.
int CountSteps(const ControllerModel& m, const MotionTask& task, const MotionState& start,
               int steps, long* allocations) {
  ControllerWorkspace ws(m);
  MotionState state = start;
  BeginMotion(m, ws, task, state);
  StepCommand command;
  command.random_force_W = Eigen::Vector3d(0.3, -0.2, 0.0);  // exercise every term
  int moved = 0;
  bool failed = false;
  *allocations = CountAllocations([&] {
    for (int i = 0; i < steps; ++i) {
      const StepOutcome o = Step(m, ws, task, command, state);
      if (o.status == StepStatus::kContinue) {
        ++moved;
      } else {
        failed = failed || o.status == StepStatus::kFailed;
        state.X_WA = start.X_WA;  // restart (the vectors keep their size: no allocation)
        state.q = start.q;
        state.twist.setZero();
      }
    }
  });
  EXPECT_FALSE(failed);
  return moved;
}

TEST(NoAllocation, FreeStep) {
  if (!CFVERIFY_COUNT_MALLOC) GTEST_SKIP() << "malloc is owned by the sanitizer";
  const testing::PegInHole peg;
  const ControllerModel m = peg.FreeModel();
  const MotionTask task = peg.Task(m);
  MotionState start;
  start.X_WA = peg.start;
  long n = 0;
  const int moved = CountSteps(m, task, start, 300, &n);
  EXPECT_EQ(n, 0) << "allocations in 300 free steps";
  EXPECT_GT(moved, 250);
}

TEST(NoAllocation, HeldStepWithTheKuka361) {
  if (!CFVERIFY_COUNT_MALLOC) GTEST_SKIP() << "malloc is owned by the sanitizer";
  const testing::PegInHole peg;
  const ControllerModel m = peg.Model();
  const MotionTask task = peg.Task(m);
  MotionState start;
  start.q = peg.StartQ();
  start.X_WA = m.PoseOfA(*ControllerWorkspace(m).robot_ws, start.q);
  long n = 0;
  const int moved = CountSteps(m, task, start, 300, &n);
  EXPECT_EQ(n, 0) << "allocations in 300 held steps (contact, refreshes, FK + Jacobian, "
                     "eigenvalues, damped least squares, collision query, integration)";
  EXPECT_GT(moved, 250);
}

TEST(NoAllocation, HeldStepNearJointLimitsAndWithAJointGoal) {
  // The torsion-spring paths: a joint goal, and the start within the joint-limit margin of
  // joint 4 (its limits narrowed around the start by URDF).
  if (!CFVERIFY_COUNT_MALLOC) GTEST_SKIP() << "malloc is owned by the sanitizer";
  const testing::PegInHole peg;
  const Eigen::VectorXd q0 = peg.StartQ();
  const robot::RobotModel robot = testing::Kuka361WithLimits(3, q0[3] - 0.05, q0[3] + 1.0);
  HeldSetup held{MakeHeldScene(robot, *peg.peg, *peg.block, peg.X_tip_A, peg.X_WB), peg.X_tip_A};
  const ControllerModel m(peg.peg, peg.block, peg.X_WB, std::move(held));
  MotionTask task = peg.Task(m);
  task.goal_point_springs = false;
  task.q_goal = testing::SolveHeld(robot, peg.goal, peg.X_tip_A, q0);
  MotionState start;
  start.q = q0;
  start.X_WA = m.PoseOfA(*ControllerWorkspace(m).robot_ws, start.q);
  long n = 0;
  const int moved = CountSteps(m, task, start, 200, &n);
  EXPECT_EQ(n, 0) << "allocations in 200 held steps with torsion springs";
  EXPECT_GT(moved, 150);
}

}  // namespace
}  // namespace cfverify::control
