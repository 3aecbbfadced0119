#pragma once
// `mocapreg suite`: the evaluation on subjects the project did not make (subjects.hpp), as a
// table per case: the default method against the paper's.

#include <string>

#include "registration/job.hpp"

namespace mocapreg {

struct SuiteArgs {
  std::string data = "../shared/data";  // the shared data folder
  std::string half = "test";            // "dev" or "test"
  int trial_frames = 10;
  bool real = true;              // also the real CMU trials
  bool compare = true;           // also --method paper
  bool per_case = false;         // a row per case too
  std::string priors = "rough";  // rough, proposed (from the mesh) or truth (a ceiling)
  registration::RegistrationRequest
      request;  // the method and its options (the marker set is CMU41)
  bool quiet = false;
};

int run_suite(const SuiteArgs& args);

}  // namespace mocapreg
