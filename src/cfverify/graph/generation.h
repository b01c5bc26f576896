#pragma once

// Automatic generation of the contact state graph of a free A and a fixed B (docs/graph.md,
// "Generation"; after Xiao and Ji's goal-contact relaxation): from locally most constrained
// seed CFs, hypothesize the less constrained neighbours of each CF topologically from its PCs
// (graph/neighbour_rules.h), keep each one a free-A compliant relaxation motion confirms (the
// configuration the motion reached becomes the new node's representative), and recurse down to
// the state with no contact. The graphs of all seeds are merged, each CF once.

#include <cstdint>
#include <functional>
#include <vector>

#include "cfverify/common/pose.h"
#include "cfverify/control/controller.h"
#include "cfverify/graph/contact_state_graph.h"

namespace cfverify::graph {

struct GenerationOptions {
  // Seed configurations of A, X_BA. Each is settled first (A pressed into B with the free-A
  // controller until it rests in a locally most constrained CF).
  std::vector<Pose> seeds_X_BA;
  // Further seeds found automatically: this many poses of A sampled around B, each pressed into
  // B until it settles.
  int auto_seeds = 0;
  std::uint64_t seed = 1;  // of every random choice (sampling, escapes); see docs/graph.md
  int threads = 0;         // 0: every core. Never changes the result.
  int max_nodes = 100000;  // a limit, reported when hit (Error(kInvalidArgument))
  // Called after each confirmed or rejected hypothesis (done, hypothesized so far); may be
  // empty. Called from one thread at a time.
  std::function<void(int done, int total)> progress;
};

struct GenerationStats {
  int seeds_settled = 0;            // seeds that settled in a CF
  int hypotheses = 0;               // neighbour hypotheses tried
  int confirmed_arcs = 0;           // arcs a relaxation confirmed
  int relaxation_steps = 0;         // controller steps in all relaxations
  long long settle_steps = 0;       // controller steps settling the seeds
  double settle_seconds = 0.0;      // wall time settling the seeds
  double seconds = 0.0;             // wall time
  double relaxation_seconds = 0.0;  // summed over threads
};

// `model` must be a free-A model with X_WB = identity (then X_WA = X_BA). Deterministic: the
// same model, options.seeds_X_BA, auto_seeds and seed give the same graph (node ids included)
// whatever the thread count. Throws Error(kInvalidArgument) on a held model or bad options.
ContactStateGraph GenerateGraph(const control::ControllerModel& model,
                                const GenerationOptions& options, GenerationStats* stats = nullptr);

}  // namespace cfverify::graph
