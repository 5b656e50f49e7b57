// Running another program to its end from a bench: kiln itself (whole-process
// figures) and the peers (Blender's Cycles, Open Image Denoise's network).
#pragma once

#include <string>
#include <vector>

namespace kiln::cli {

struct ChildRun {
  double seconds = 0;    // wall time of the whole process
  double peakBytes = 0;  // its peak resident memory
  std::string output;    // stdout and stderr
  int status = -1;       // exit status (-1: did not start, or killed by a signal)
};

// Runs `program ARGS` (searched on PATH unless the name holds a slash) to its
// end, its stdout and stderr captured together.
ChildRun runProgram(const std::string& program, const std::vector<std::string>& args);

// The number in `output` right after `label` ("denoise" in "denoise 0.41"):
// how a peer reports the seconds of its own part. Throws naming the program
// when there is none.
double numberAfter(const std::string& output, const std::string& label, const std::string& program);

}  // namespace kiln::cli
