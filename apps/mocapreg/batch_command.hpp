#pragma once
// `mocapreg batch`: every row of a manifest (trial, mesh, priors, ...) registered into one folder,
// resumable, with shards for a scheduler (Slurm array jobs, GNU parallel) to spread.

#include <string>

#include "registration/job.hpp"

namespace mocapreg {

struct BatchArgs {
  std::string manifest, output;
  std::string shard = "0/1";                  // I/N: rows I, I+N, I+2N, ... (0-based)
  int jobs = 1;                               // rows registered at once
  registration::RegistrationRequest request;  // the method and its options for every row
  bool quiet = false;
};

// Returns 0 when every row of the shard is done or skipped, 1 when some failed (each one logged
// with its error); throws pgm::Error for a bad manifest or shard.
int run_batch(const BatchArgs& args);

}  // namespace mocapreg
