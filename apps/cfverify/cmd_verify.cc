// `cfverify verify SCENARIO -o OUTDIR [--resume]` and `cfverify relax SCENARIO --from ID --to
// ID`: the verification layer on the command line (docs/verification.md). verify journals every
// finished check into OUTDIR/.cfverify-checkpoint.jsonl; --resume reuses that journal's results.
//   verify --json -> the document of result.json (plus "output": OUTDIR)
//   relax --json  -> {"from", "to", "status", "reason", "message", "steps", ..., "trajectory"}
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/control/controller.h"
#include "cfverify/control/params.h"
#include "cfverify/graph/contact_state_graph.h"
#include "cfverify/io/atomic_file.h"
#include "cfverify/scenario/scenario.h"
#include "cfverify/verify/checkpoint.h"
#include "cfverify/verify/scenario_problem.h"
#include "cfverify/verify/verify.h"
#include "cli.h"
#include "progress.h"
#include "viewer_output.h"

namespace cfverify::cli {
namespace {

namespace fs = std::filesystem;

// Scenario settings, then the command line's overrides.
struct VerifyArgs {
  std::string scenario;
  std::string out;
  std::optional<std::uint64_t> seed;
  std::optional<int> threads;
  std::optional<std::string> mode;
  std::optional<std::string> arc_check;
  std::optional<int> configurations;
  std::optional<int> start;
  std::optional<int> samples;
  bool resume = false;
};

verify::VerifyOptions Options(scenario::VerifySpec spec, const VerifyArgs& args) {
  if (args.mode) spec.mode = *args.mode;
  if (args.arc_check) spec.arc_check = *args.arc_check;
  spec.configurations = args.configurations.value_or(spec.configurations);
  if (args.start) spec.start = args.start;
  spec.samples = args.samples.value_or(spec.samples);
  spec.seed = args.seed.value_or(spec.seed);
  spec.threads = args.threads.value_or(spec.threads);
  return verify::VerifyOptionsOf(spec);
}

void AddCommonOptions(CLI::App& cmd, VerifyArgs& args) {
  cmd.add_option("scenario", args.scenario, "Scenario file (YAML, docs/scenario.md)")->required();
  cmd.add_option("--seed", args.seed, "Seed of every random choice (default: the scenario's)");
  AddThreadsOption(cmd, args.threads);
  cmd.add_option("--samples", args.samples,
                 "Further CF-compliant configurations tried per infeasible node (default: the "
                 "scenario's)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--start", args.start, "Start node id (default: docs/verification.md)");
  cmd.add_option("--arc-check", args.arc_check,
                 "relaxation (to some configuration of the other state) or strict (the paper's, "
                 "between the states' chosen configurations) (default: the scenario's)")
      ->check(CLI::IsMember({"relaxation", "strict"}));
  cmd.add_option("--configurations", args.configurations,
                 "Configurations a state keeps from its node check (default: the scenario's)")
      ->check(CLI::Range(1, std::numeric_limits<int>::max()));
}

// The bytes of the files the scenario reads (itself, the URDF, the meshes), each with its
// name: what the checkpoint's fingerprint binds besides the graph and the options.
std::string InputBytes(const scenario::Scenario& s) {
  std::vector<fs::path> files{s.file};
  if (s.robot) files.push_back(s.robot->urdf);
  for (const scenario::ShapeSpec* shape : {&s.part_a, &s.part_b}) {
    if (!shape->mesh.empty()) files.push_back(shape->mesh);
  }
  for (const scenario::ObstacleSpec& o : s.obstacles) {
    if (!o.shape.mesh.empty()) files.push_back(o.shape.mesh);
  }
  std::string bytes;
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::ostringstream content;
    content << in.rdbuf();
    const std::string c = std::move(content).str();
    bytes += StrCat(f.filename().string(), " ", c.size(), "\n", c);
  }
  return bytes;
}

// Holds an exclusive lock on the output folder for the whole run, so that two runs never
// write the same journal; removes what a killed earlier run left of its staging folders.
class OutputFolderLock {
 public:
  explicit OutputFolderLock(const fs::path& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) {
      throw Error(ErrorCode::kIoError,
                  StrCat(dir.string(), ": cannot create the folder: ", ec.message()));
    }
    fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd_ < 0) {
      throw Error(ErrorCode::kIoError,
                  StrCat(dir.string(), ": cannot open the folder: ", std::strerror(errno)));
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      ::close(fd_);
      throw Error(ErrorCode::kIoError,
                  err == EWOULDBLOCK
                      ? StrCat(dir.string(), ": another cfverify verify is writing this folder")
                      : StrCat(dir.string(), ": cannot lock the folder: ", std::strerror(err)));
    }
    // With the lock held, every staging folder (.tmp-PID-N) and temporary journal header is a
    // killed run's.
    const std::string journal_tmp = StrCat(".", verify::kCheckpointFileName, ".tmp-");
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      if ((e.is_directory(ec) && verify::IsStagingFolderName(name)) ||
          (e.is_regular_file(ec) && name.starts_with(journal_tmp))) {
        fs::remove_all(e.path(), ec);
      }
    }
  }
  ~OutputFolderLock() { ::close(fd_); }
  OutputFolderLock(const OutputFolderLock&) = delete;
  OutputFolderLock& operator=(const OutputFolderLock&) = delete;

 private:
  int fd_ = -1;
};

nlohmann::json JointsJson(const Eigen::VectorXd& q) {
  if (q.size() == 0) return nullptr;
  return std::vector<double>(q.data(), q.data() + q.size());
}

void RegisterVerify(CLI::App& app, CliContext& ctx) {
  auto args = std::make_shared<VerifyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "verify",
      "Verify a scenario's contact state graph under the robot's constraints and write the "
      "result directory (result.json, graph.dot, graph.svg, arcs/*.csv)");
  AddCommonOptions(*cmd, *args);
  cmd->add_option("-o,--output", args->out, "Output folder (created if missing)")->required();
  cmd->add_option("--mode", args->mode, "traversal or parallel (default: the scenario's)");
  cmd->add_flag("--resume", args->resume,
                "Continue an interrupted run: reuse the results journalled in "
                "OUTDIR/.cfverify-checkpoint.jsonl (same scenario, graph and options only)");
  AddJsonFlag(*cmd, ctx);
  cmd->callback([args, &ctx] {
    const auto t0 = std::chrono::steady_clock::now();
    verify::LoadedScenario l = verify::LoadScenarioForVerification(args->scenario, std::cerr);
    verify::VerifyOptions options = Options(l.scenario.verify, *args);

    // The checkpoint journal: continued with --resume, else started afresh.
    const fs::path out = args->out;
    const OutputFolderLock lock(out);
    const fs::path journal = out / verify::kCheckpointFileName;
    // The input files, and the controller parameters as resolved (defaults included), so that
    // a journal written under other defaults is not reused.
    std::string inputs = InputBytes(l.scenario);
    for (const auto* m : {l.models.held.get(), l.models.free.get()}) {
      if (m) inputs += control::ParamsToJson(m->params()).dump();
    }
    const std::string fingerprint = verify::InputFingerprint(inputs, l.graph, options);
    verify::CheckpointContents restored;
    std::unique_ptr<verify::CheckpointWriter> writer;
    if (args->resume && fs::exists(journal)) {
      restored = verify::ReadCheckpoint(journal, fingerprint);
      if (restored.ignored_bytes > 0) {
        std::cerr << "note: " << journal.string() << ": ignored " << restored.ignored_bytes
                  << " bytes from line " << restored.ignored_line
                  << " on (a record cut short by the interruption, or malformed)\n";
      }
      writer = verify::CheckpointWriter::Append(journal, restored.valid_bytes);
    } else {
      if (args->resume) {
        std::cerr << "note: no checkpoint in " << out.string() << ": starting from the beginning\n";
      }
      writer = verify::CheckpointWriter::Create(journal, fingerprint);
    }
    verify::AttachCheckpoint(options, *writer, restored);

    ProgressBar bar;
    options.progress = VerifyProgress(bar);
    const verify::VerifyResult result = verify::Verify(l.problem(), options);
    bar.Finish();
    if (args->resume) {
      std::cerr << "resumed " << result.nodes_restored << " node and " << result.arcs_restored
                << " arc results from " << journal.string() << "\n";
    }
    const std::vector<std::string> warnings =
        verify::WriteResultDirectory(args->out, l.graph, result);
    WriteViewer(l, result, args->out);
    writer->Remove();
    for (const std::string& w : warnings) std::cerr << "warning: " << w << "\n";
    std::cerr << verify::Summary(result);
    std::cerr << "total "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
              << " s (loading included); wrote " << args->out << "\n";
    if (ctx.json) {
      nlohmann::json doc = verify::ResultToJson(result);
      doc["output"] = args->out;
      PrintJson(doc);
    }
  });
}

void RegisterRelax(CLI::App& app, CliContext& ctx) {
  auto rargs = std::make_shared<VerifyArgs>();
  auto from = std::make_shared<int>(-1), to = std::make_shared<int>(-1);
  CLI::App* relax = app.add_subcommand(
      "relax",
      "Run one held compliant relaxation motion between two nodes of a scenario's graph (each "
      "node's joint vector found by the node check) and print its outcome");
  AddCommonOptions(*relax, *rargs);
  relax->add_option("--from", *from, "Node id of the more constrained end")->required();
  relax->add_option("--to", *to, "Node id of the less constrained end")->required();
  relax->add_option("-o,--output", rargs->out,
                    "CSV file of the trajectory (step,phase,q1..qn,cf), written atomically");
  AddJsonFlag(*relax, ctx);
  relax->callback([rargs, from, to, &ctx] {
    std::ostream& log = ctx.json ? std::cerr : std::cout;
    verify::LoadedScenario l = verify::LoadScenarioForVerification(rargs->scenario, std::cerr);
    const verify::VerifyOptions options = Options(l.scenario.verify, *rargs);
    const bool arc = std::find(l.graph.arcs.begin(), l.graph.arcs.end(),
                               graph::GraphArc{*from, *to}) != l.graph.arcs.end();
    if (!arc) {
      const bool reversed = std::find(l.graph.arcs.begin(), l.graph.arcs.end(),
                                      graph::GraphArc{*to, *from}) != l.graph.arcs.end();
      throw Error(
          ErrorCode::kInvalidArgument,
          reversed ? StrCat("the graph's arc is ", *to, " -> ", *from,
                            " (from the more constrained end): use --from ", *to, " --to ", *from)
                   : StrCat("the graph has no arc ", *from, " -> ", *to));
    }
    const verify::Problem problem = l.problem();
    std::optional<int> start;
    const std::vector<verify::NodeResult> nodes = verify::CheckNodes(problem, options, &start);
    const auto node = [&](int id) -> const verify::NodeResult& {
      return *std::find_if(nodes.begin(), nodes.end(),
                           [id](const verify::NodeResult& n) { return n.id == id; });
    };
    const verify::NodeResult &nf = node(*from), &nt = node(*to);
    control::ControllerWorkspace ws(*l.models.held);
    const verify::ArcResult r = verify::CheckArc(problem, ws, nf, nt, options);
    std::vector<std::string> joints;
    for (const auto& j : l.models.held->held()->robot().joints()) joints.push_back(j.name);
    if (!rargs->out.empty() && !r.trajectory.empty()) {
      io::WriteFileAtomically(rargs->out, verify::TrajectoryCsv(r.trajectory, joints));
    }
    nlohmann::json doc = {
        {"from", r.from},
        {"to", r.to},
        {"status", verify::ArcStatusName(r.status)},
        {"reason", verify::ArcReasonName(r)},
        {"message", r.message},
        {"steps", r.steps},
        {"phase_steps", r.phase_steps},
        {"failed_phase", r.failed_phase},
        {"escapes", r.escapes},
        {"phase2_unintended_springs", r.phase2_unintended_springs},
        {"arc_check", verify::ArcCheckName(options.arc_check)},
        {"attempts", r.attempts},
        {"start_configuration", r.start_configuration},
        {"target_configuration", r.target_configuration},
        // Where the motion starts, and the configuration it aims at (strict: ends at, within
        // the goal tolerance); a relaxation ends wherever CF_j holds: its last row.
        {"q_from", nf.feasible ? JointsJson(verify::ConfigurationQ(nf, r.start_configuration))
                               : nlohmann::json()},
        {"q_to", nt.feasible ? JointsJson(verify::ConfigurationQ(nt, r.target_configuration))
                             : nlohmann::json()},
        {"q_end", r.trajectory.empty() ? nlohmann::json() : JointsJson(r.trajectory.back().q)},
        {"rows", r.trajectory.size()},
        {"trajectory", !rargs->out.empty() && !r.trajectory.empty() ? nlohmann::json(rargs->out)
                                                                    : nlohmann::json()}};
    log << "arc " << r.from << " -> " << r.to << ": " << verify::ArcStatusName(r.status);
    if (r.reason != verify::ArcReason::kNone) log << " (" << verify::ArcReasonName(r) << ")";
    log << ", steps " << r.phase_steps[0] << " / " << r.phase_steps[1] << " / " << r.phase_steps[2]
        << ", escapes " << r.escapes << "\n";
    if (!r.message.empty()) log << "  " << r.message << "\n";
    if (!nf.feasible) log << "  node " << nf.id << ": " << nf.message << "\n";
    if (!nt.feasible) log << "  node " << nt.id << ": " << nt.message << "\n";
    if (doc["trajectory"].is_string()) {
      log << "wrote " << rargs->out << " (" << r.trajectory.size() << " rows)\n";
    }
    if (ctx.json) PrintJson(doc);
    // A motion that fails is an answer, not an error, but scripts can test for it.
    if (r.status != verify::ArcStatus::kFeasible) ctx.exit_code = 1;
  });
}

}  // namespace

void RegisterVerifyCommands(CLI::App& app, CliContext& ctx) {
  RegisterVerify(app, ctx);
  RegisterRelax(app, ctx);
}

}  // namespace cfverify::cli
