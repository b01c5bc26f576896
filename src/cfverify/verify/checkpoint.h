#pragma once

// Checkpoints of a verification (docs/verification.md, "Checkpoints and --resume"): a journal
// file, one JSON document per line. The first line is a header with the format tag and a
// fingerprint of the inputs; each further line is one finished node check or arc check, holding
// everything Verify needs to reuse it bit for bit. Each record is appended with one write(2),
// so a killed run leaves complete records and at most one partial last line, which reading
// ignores and appending cuts off.

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cfverify/graph/contact_state_graph.h"
#include "cfverify/verify/verify.h"

namespace cfverify::verify {

inline constexpr std::string_view kCheckpointFormat = "cfverify.checkpoint/3";
// The journal's name inside the output folder.
inline constexpr std::string_view kCheckpointFileName = ".cfverify-checkpoint.jsonl";

// 16 hex digits: a stable 64-bit hash (FNV-1a) of `inputs` (the bytes of the input files, as
// the caller chooses them), of the graph's canonical JSON (graph::GraphToJson) and of every
// field of the request but threads. Not of the callbacks (VerifyOptions beyond the request).
std::string InputFingerprint(std::string_view inputs, const graph::ContactStateGraph& graph,
                             const VerifyRequest& request);

// One journal line (JSON, '\n'-terminated) of a node result as the node check returns it, or of
// an arc result as Verify keeps it. Doubles are written in shortest round-trip form (non-finite
// ones as the strings "nan", "inf", "-inf"), so that parsing gives the same bits. `seconds` is
// kept too.
std::string NodeRecordLine(const NodeResult& node);
std::string ArcRecordLine(const ArcResult& arc);

// What a journal holds.
struct CheckpointContents {
  std::map<int, NodeResult> nodes;                // by node id
  std::map<std::pair<int, int>, ArcResult> arcs;  // by (from, to)
  std::uintmax_t valid_bytes = 0;                 // the header and the complete records
  std::uintmax_t ignored_bytes = 0;               // a partial or malformed tail
  int ignored_line = 0;                           // its first line (1-based); 0: none
};

// Reads the journal at `path`. A line that is not a complete, well-formed record (a last line
// without its '\n', cut by a kill; or anything that does not parse) ends the usable part: it and
// everything after it are ignored (ignored_bytes, ignored_line). Throws
// Error(kInvalidArgument) when the header's format or fingerprint differs ("PATH was written
// for other inputs (scenario, graph or options changed); remove it or drop --resume"),
// Error(kParseError) when the first line is not a checkpoint header, Error(kIoError) when the
// file cannot be read.
CheckpointContents ReadCheckpoint(const std::filesystem::path& path, std::string_view fingerprint);

// Appends records to a journal. Add is safe to call from several threads (each record is one
// write(2) under a mutex). No fsync: a killed process loses nothing it wrote (the bytes are in
// the kernel), and the reader discards a tail a system crash might have cut or garbled.
class CheckpointWriter {
 public:
  // A fresh journal at `path` holding only the header (written to a temporary file and renamed
  // over any old journal). Throws Error(kIoError).
  static std::unique_ptr<CheckpointWriter> Create(const std::filesystem::path& path,
                                                  std::string_view fingerprint);
  // Continues the journal at `path`: cuts it to its first `valid_bytes` (ReadCheckpoint's) and
  // appends after them. Throws Error(kIoError).
  static std::unique_ptr<CheckpointWriter> Append(const std::filesystem::path& path,
                                                  std::uintmax_t valid_bytes);
  ~CheckpointWriter();
  CheckpointWriter(const CheckpointWriter&) = delete;
  CheckpointWriter& operator=(const CheckpointWriter&) = delete;

  void Add(const NodeResult& node);  // throws Error(kIoError)
  void Add(const ArcResult& arc);
  int records_written() const { return records_; }
  // Closes and deletes the journal (after the result directory is written).
  void Remove();

  const std::filesystem::path& path() const { return path_; }

 private:
  CheckpointWriter(std::filesystem::path path, int fd) : path_(std::move(path)), fd_(fd) {}
  void WriteLine(const std::string& line);

  std::filesystem::path path_;
  int fd_ = -1;
  int records_ = 0;
  std::mutex mutex_;
};

// Makes `options` journal every result it computes into `writer` and reuse `restored`'s (both
// must outlive the Verify call).
void AttachCheckpoint(VerifyOptions& options, CheckpointWriter& writer,
                      const CheckpointContents& restored);

}  // namespace cfverify::verify
