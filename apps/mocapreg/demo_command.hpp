#pragma once
// `mocapreg demo`: generates bodies with ground truth, registers their frames through the same
// files and code path as `mocapreg register`, and prints the accuracy per pose and body part.

#include <string>

#include "registration/job.hpp"

namespace mocapreg {

struct DemoArgs {
  registration::RegistrationRequest request;  // what every case shares: method and marker set
  std::string keep;                           // write the cases here instead of a temporary folder
  std::string report;    // an HTML page of the first body's walk, with each marker's error
  bool skeleton = true;  // register with the generated skeleton's motion
  int vertices = 24000;
  unsigned seed = 1;
  bool quiet = false;
};

int run_demo(const DemoArgs& args);

}  // namespace mocapreg
