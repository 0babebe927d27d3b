#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "io/program.h"

namespace bodyspace::io {

// Stäubli VAL3 applications (controller software s7) from a bodyspace.program/1: one
// application per arm, a folder <App>/ with <App>.pjx (the project), start.pgx, stop.pgx,
// setStep.pgx, waitPeer.pgx (programs, code in CDATA) and <App>.dtx (data: jointRx in degrees,
// the motion descriptor, the tool, the digital I/O). VAL3 is the one place that is not SI:
// joints in degrees, lengths in millimetres (facts.md, "Robot programs").
//
// Synchronisation: two controllers share nothing, so every arm publishes a monotonic counter,
// "steps ended", as a binary number on `counter_bits` digital outputs, after waitEndMove() (an
// output write is not synchronised with queued motion). A program wait "until step k of arm B
// has ended" becomes `call waitPeer(<B>, k + 1)`, which polls B's counter wired to this
// controller's inputs. Monotonic counters cannot miss an edge, and the planner's waits form no
// cycle, so the handshake cannot deadlock.
struct Val3Options {
  int counter_bits = 16;  // outputs per counter: up to 65535 steps
  // Physical I/O names (controller-specific; adapt to the cell's wiring). %1 is the bit index.
  std::string gripper_output = "BasicIO-1\\%O0";
  std::string counter_output = "BasicIO-2\\%O%1";  // this arm's counter, bit %1
  // Counter of the peer arm number %2 (0-based among the others), bit %1.
  std::string peer_input = "BasicIO-2\\%I%2%1";
  // mdesc vel / accel / decel in % of the nominal joint speeds and accelerations: the plan's
  // speed override, so that the controller keeps to the limits the plan was timed with (run
  // at a monitor speed of 100 %).
  double speed_percent = 30.0;
  bool IsValid(std::string* error) const;
};

// A valid VAL3 identifier: [A-Za-z][A-Za-z0-9_]*, at most `max_length` characters; application
// names are stricter ([A-Za-z][A-Za-z0-9]*).
bool IsValidVal3Name(const std::string& name, int max_length = 15);
bool IsValidVal3ApplicationName(const std::string& name);
// "rx130b" -> "bsRx130b": letters and digits only, starting with a letter.
std::string Val3ApplicationName(const std::string& arm);

// The files of one arm's application: file name -> content.
std::map<std::string, std::string> Val3Application(const Program& program, const std::string& arm,
                                                   const Val3Options& options = {});
// Writes every arm's application into `dir`/<App>/ (each file atomically). Returns the folders.
std::vector<std::filesystem::path> WriteVal3Applications(const std::filesystem::path& dir,
                                                         const Program& program,
                                                         const Val3Options& options = {});

}  // namespace bodyspace::io
