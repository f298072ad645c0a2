// Comm over MPI's world communicator, for `mpirun -np N ppo-train ...`; linked only into ppo-train.
#pragma once
#include <memory>

#include "core/comm.hpp"

namespace wh::mpi {

// True when this process was started by an MPI launcher (mpirun sets its rank in the environment): a plain
// `ppo-train` never initialises MPI.
bool launched_by_mpi();
// Initialises MPI (once) and returns the world communicator; MPI is finalised when it is destroyed.
std::unique_ptr<Comm> world(int* argc, char*** argv);

}  // namespace wh::mpi
