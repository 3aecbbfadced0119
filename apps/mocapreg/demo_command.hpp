#pragma once
// `mocapreg demo`: generates bodies with ground truth, registers their frames through the same
// files and code path as `mocapreg register`, and prints the accuracy per pose and body part.

#include <string>

namespace mocapreg {

struct DemoArgs {
  std::string method = "articulated",
              keep;        // keep: write the cases here instead of a temporary folder
  std::string marker_set;  // a marker set file (default: the built-in CMU41)
  bool skeleton = true;    // register with the generated skeleton's motion
  int vertices = 24000;
  unsigned seed = 1;
  double delta_frac = 0.02, sigma_frac = 0.02;
  bool quiet = false;
};

int run_demo(const DemoArgs& args);

}  // namespace mocapreg
