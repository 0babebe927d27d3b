#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace bodyspace::io {

// How one arm's Stäubli CS8 controller is wired: the links its VAL3 application's
// dio data name. CS8 physical I/O are "<board>\%Q<n>" (outputs) and "<board>\%I<n>" (inputs),
// e.g. "BasicIO-1\%Q0". Optional in the cell file, per arm:
//
//   "controller_io": {"gripper_output": "BasicIO-1\\%Q0",
//                     "part_present_input": "BasicIO-1\\%I0",
//                     "step_outputs": {"board": "BasicIO-2", "first": 0},
//                     "peer_inputs": {"tx90l": {"board": "BasicIO-2", "first": 0}}}
//
// The step counter occupies `bits` consecutive outputs from `first` (Gray coded, see
// io/val3_writer.h); the counter of each peer comes in on `bits` consecutive inputs.
// Absent fields take DefaultControllerIo's.
struct IoBlock {
  std::string board;  // "BasicIO-2"
  int first = 0;      // first physical index on it
  bool operator==(const IoBlock&) const = default;
};

struct ControllerIo {
  std::string gripper_output;      // the tool's valve: VAL3 open() sets it, close() clears it
  std::string part_present_input;  // true while a part is between the jaws
  IoBlock step_outputs;            // this arm's step counter
  std::map<std::string, IoBlock> peer_inputs;  // peer arm -> where its counter comes in
  bool operator==(const ControllerIo&) const = default;
};

// "<board>\%Q<n>" / "<board>\%I<n>": a board name [A-Za-z][A-Za-z0-9_-]* and n >= 0.
bool IsCs8OutputLink(const std::string& link);
bool IsCs8InputLink(const std::string& link);
// The link of bit `bit` of a block: "<board>\%Q<first + bit>" (output) or "\%I" (input).
std::string BlockLink(const IoBlock& block, int bit, bool output);

// The wiring an old cell file (without controller_io) gets: gripper BasicIO-1\%Q0,
// part-present BasicIO-1\%I0, the step counter on BasicIO-2\%Q0.., the k-th other arm of the
// cell (cell order) on BasicIO-2\%I<k * bits>..
ControllerIo DefaultControllerIo(const std::vector<std::string>& cell_arms, const std::string& arm,
                                 int bits = 16);

// Checks link syntax, that the peers are the cell's other arms (every one of them), and that no
// two inputs or outputs share a physical link with `bits` per counter; `error` says which.
bool CheckControllerIo(const ControllerIo& io, const std::vector<std::string>& cell_arms,
                       const std::string& arm, int bits, std::string* error);

// Reads the cell file's "controller_io" object over `defaults` (fields it lacks stay);
// throws Error("<source>: <path>: <problem>").
ControllerIo ControllerIoFromJson(const nlohmann::json& j, const ControllerIo& defaults,
                                  const std::string& source, const std::string& path);
nlohmann::json ControllerIoToJson(const ControllerIo& io);

// "BOARD:FIRST" (a deploy flag's value) -> IoBlock; nullopt when malformed.
std::optional<IoBlock> ParseIoBlock(const std::string& text);

}  // namespace bodyspace::io
