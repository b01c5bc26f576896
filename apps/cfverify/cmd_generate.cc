// `cfverify generate SCENARIO -o GRAPH.json [--seed S] [--threads T] [--json]`: generates the
// contact state graph of the scenario's free A and fixed B from the seeds its
// `graph: {generate: {seeds, auto_seeds}}` gives, and writes the graph file (docs/generation.md).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/graph/contact_state_graph.h"
#include "cfverify/graph/generation.h"
#include "cfverify/scenario/scenario.h"
#include "cfverify/verify/scenario_problem.h"
#include "cli.h"
#include "progress.h"

namespace cfverify::cli {
namespace {

struct GenerateArgs {
  std::string scenario;
  std::string out;
  std::optional<std::uint64_t> seed;
  std::optional<int> threads;
};

}  // namespace

void RegisterGenerateCommand(CLI::App& app, CliContext& ctx) {
  auto args = std::make_shared<GenerateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "generate",
      "Generate the contact state graph of a scenario's free A and fixed B from its seeds and "
      "write it as a graph file");
  cmd->add_option("scenario", args->scenario, "Scenario file (YAML, docs/scenario.md)")->required();
  cmd->add_option("-o,--output", args->out, "Graph file to write (JSON, docs/graph.md)")
      ->required();
  cmd->add_option("--seed", args->seed,
                  "Seed of every random choice (default: the scenario's verify.seed)");
  AddThreadsOption(*cmd, args->threads);
  AddJsonFlag(*cmd, ctx);
  cmd->callback([args, &ctx] {
    const scenario::Scenario s = scenario::LoadScenario(args->scenario);
    if (!s.graph.generate) {
      throw Error(ErrorCode::kInvalidScenario,
                  StrCat(s.file.string(),
                         ": graph.generate: expected the scenario to say how to generate the "
                         "graph (graph: {generate: {seeds: [...], auto_seeds: N}}), it names a "
                         "graph file instead"));
    }
    const scenario::ScenarioModels models = scenario::BuildScenarioModels(s, /*with_robot=*/false);
    graph::GenerationOptions options = verify::GenerationOptionsOf(s);
    options.seed = args->seed.value_or(options.seed);
    options.threads = args->threads.value_or(options.threads);
    ProgressBar bar;
    if (bar.enabled()) {
      options.progress = [&bar](int done, int total) {
        bar.Update(done, total, StrCat("relaxations ", done, "/", total));
      };
    }
    graph::GenerationStats stats;
    const graph::ContactStateGraph g = graph::GenerateGraph(*models.free, options, &stats);
    bar.Finish();
    graph::SaveGraphFile(args->out, g);
    const bool has_free = g.FreeNodeId().has_value();
    if (ctx.json) {
      PrintJson({{"output", args->out},
                 {"nodes", g.nodes.size()},
                 {"arcs", g.arcs.size()},
                 {"free_node", has_free ? nlohmann::json(*g.FreeNodeId()) : nullptr},
                 {"seeds", options.seeds_X_BA.size()},
                 {"auto_seeds", options.auto_seeds},
                 {"seeds_settled", stats.seeds_settled},
                 {"hypotheses", stats.hypotheses},
                 {"confirmed_arcs", stats.confirmed_arcs},
                 {"relaxation_steps", stats.relaxation_steps},
                 {"settle_steps", stats.settle_steps},
                 {"settle_seconds", stats.settle_seconds},
                 {"seconds", stats.seconds},
                 {"relaxation_seconds", stats.relaxation_seconds},
                 {"seed", options.seed},
                 {"threads", options.threads}});
    } else {
      std::cout << "wrote " << args->out << ": " << g.nodes.size() << " nodes, " << g.arcs.size()
                << " arcs\n"
                << "seeds settled " << stats.seeds_settled << " of "
                << options.seeds_X_BA.size() + static_cast<std::size_t>(options.auto_seeds)
                << ", hypotheses " << stats.hypotheses << ", confirmed arcs "
                << stats.confirmed_arcs << ", relaxation steps " << stats.relaxation_steps << "\n"
                << "time " << stats.seconds << " s (relaxations " << stats.relaxation_seconds
                << " s over all threads)\n";
    }
  });
}

}  // namespace cfverify::cli
