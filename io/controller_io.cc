#include "io/controller_io.h"

#include <algorithm>
#include <regex>
#include <set>

#include "io/error.h"
#include "io/json_fields.h"

namespace bodyspace::io {
namespace {

const std::regex& BoardRe() {
  static const std::regex re(R"([A-Za-z][A-Za-z0-9_-]*)");
  return re;
}

bool IsLink(const std::string& link, char kind) {
  static const std::regex out(R"([A-Za-z][A-Za-z0-9_-]*\\%Q(0|[1-9][0-9]*))");
  static const std::regex in(R"([A-Za-z][A-Za-z0-9_-]*\\%I(0|[1-9][0-9]*))");
  return std::regex_match(link, kind == 'Q' ? out : in);
}

IoBlock BlockFromJson(const JsonFields& f) {
  IoBlock b;
  b.board = f.String("board");
  if (!std::regex_match(b.board, BoardRe())) {
    f.Fail("board", "\"" + b.board + "\" is not a board name (e.g. BasicIO-2)");
  }
  b.first = f.Int("first");
  if (b.first < 0 || b.first > 4095) f.Fail("first", "must be in [0, 4095]");
  return b;
}

}  // namespace

bool IsCs8OutputLink(const std::string& link) { return IsLink(link, 'Q'); }
bool IsCs8InputLink(const std::string& link) { return IsLink(link, 'I'); }

std::string BlockLink(const IoBlock& block, int bit, bool output) {
  return block.board + "\\%" + (output ? "Q" : "I") + std::to_string(block.first + bit);
}

ControllerIo DefaultControllerIo(const std::vector<std::string>& cell_arms, const std::string& arm,
                                 int bits) {
  ControllerIo io;
  io.gripper_output = "BasicIO-1\\%Q0";
  io.part_present_input = "BasicIO-1\\%I0";
  io.step_outputs = {"BasicIO-2", 0};
  int k = 0;
  for (const std::string& other : cell_arms) {
    if (other == arm) continue;
    io.peer_inputs[other] = {"BasicIO-2", bits * k++};
  }
  return io;
}

bool CheckControllerIo(const ControllerIo& io, const std::vector<std::string>& cell_arms,
                       const std::string& arm, int bits, std::string* error) {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = arm + ": " + what;
    return false;
  };
  if (!IsCs8OutputLink(io.gripper_output)) {
    return fail("gripper_output \"" + io.gripper_output + "\" is no CS8 output (<board>\\%Q<n>)");
  }
  if (!IsCs8InputLink(io.part_present_input)) {
    return fail("part_present_input \"" + io.part_present_input +
                "\" is no CS8 input (<board>\\%I<n>)");
  }
  if (!std::regex_match(io.step_outputs.board, BoardRe()) || io.step_outputs.first < 0) {
    return fail("step_outputs: a board name and a first index >= 0");
  }
  std::set<std::string> outputs = {io.gripper_output}, inputs = {io.part_present_input};
  for (int b = 0; b < bits; ++b) {
    if (!outputs.insert(BlockLink(io.step_outputs, b, true)).second) {
      return fail("step output " + BlockLink(io.step_outputs, b, true) +
                  " is also the gripper's output");
    }
  }
  for (const std::string& other : cell_arms) {
    if (other != arm && !io.peer_inputs.count(other)) {
      return fail("peer_inputs: no inputs for " + other + "'s step counter");
    }
  }
  for (const auto& [peer, block] : io.peer_inputs) {
    if (peer == arm) return fail("peer_inputs: names the arm itself");
    if (std::find(cell_arms.begin(), cell_arms.end(), peer) == cell_arms.end()) {
      return fail("peer_inputs: " + peer + " is not an arm of the cell");
    }
    if (!std::regex_match(block.board, BoardRe()) || block.first < 0) {
      return fail("peer_inputs." + peer + ": a board name and a first index >= 0");
    }
    for (int b = 0; b < bits; ++b) {
      if (!inputs.insert(BlockLink(block, b, false)).second) {
        return fail("peer_inputs." + peer + ": input " + BlockLink(block, b, false) +
                    " is used twice");
      }
    }
  }
  return true;
}

ControllerIo ControllerIoFromJson(const nlohmann::json& j, const ControllerIo& defaults,
                                  const std::string& source, const std::string& path) {
  const JsonFields f(j, source, path);
  if (!j.is_object()) f.Fail("", "expected an object");
  for (const auto& [key, value] : j.items()) {
    static const std::set<std::string> known = {"gripper_output", "part_present_input",
                                                "step_outputs", "peer_inputs"};
    if (!known.count(key)) f.Fail(key, "unknown field (a misspelt link is a miswired cell)");
  }
  ControllerIo io = defaults;
  if (f.Has("gripper_output")) {
    io.gripper_output = f.String("gripper_output");
    if (!IsCs8OutputLink(io.gripper_output)) {
      f.Fail("gripper_output", "\"" + io.gripper_output + "\" is no CS8 output (<board>\\%Q<n>)");
    }
  }
  if (f.Has("part_present_input")) {
    io.part_present_input = f.String("part_present_input");
    if (!IsCs8InputLink(io.part_present_input)) {
      f.Fail("part_present_input",
             "\"" + io.part_present_input + "\" is no CS8 input (<board>\\%I<n>)");
    }
  }
  if (f.Has("step_outputs")) io.step_outputs = BlockFromJson(f.Child("step_outputs"));
  if (f.Has("peer_inputs")) {
    const JsonFields peers = f.Child("peer_inputs");
    for (const auto& [peer, value] : j.at("peer_inputs").items()) {
      io.peer_inputs[peer] = BlockFromJson(peers.Child(peer));
    }
  }
  return io;
}

nlohmann::json ControllerIoToJson(const ControllerIo& io) {
  nlohmann::json peers = nlohmann::json::object();
  for (const auto& [peer, b] : io.peer_inputs)
    peers[peer] = {{"board", b.board}, {"first", b.first}};
  return {{"gripper_output", io.gripper_output},
          {"part_present_input", io.part_present_input},
          {"step_outputs", {{"board", io.step_outputs.board}, {"first", io.step_outputs.first}}},
          {"peer_inputs", peers}};
}

std::optional<IoBlock> ParseIoBlock(const std::string& text) {
  static const std::regex re(R"(([A-Za-z][A-Za-z0-9_-]*):(0|[1-9][0-9]{0,3}))");
  std::smatch m;
  if (!std::regex_match(text, m, re)) return std::nullopt;
  return IoBlock{m[1], std::stoi(m[2])};
}

}  // namespace bodyspace::io
