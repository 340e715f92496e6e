// Which rank of a data-parallel training this process is, from the launcher's
// environment: torchrun's names, Slurm's, or lookat train --nproc's (which sets
// torchrun's). Free of libtorch, so the command line can read it.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

namespace lookat::policy {

struct Ranks {
  int rank = 0;        ///< this process, in [0, world_size)
  int world_size = 1;  ///< processes that train the one model
  int local_rank = 0;  ///< this process among those on its machine (picks its GPU)
  std::string master_addr = "127.0.0.1";  ///< where rank 0 serves the rendezvous store
  std::uint16_t master_port = 29500;
  bool distributed() const { return world_size > 1; }
};

/// \brief The ranks a launcher gave this process: RANK, WORLD_SIZE, LOCAL_RANK,
/// MASTER_ADDR, MASTER_PORT (torchrun, lookat train --nproc), else SLURM_PROCID,
/// SLURM_NTASKS, SLURM_LOCALID (srun; MASTER_ADDR and MASTER_PORT still
/// needed when there are several tasks), else one process. Throws
/// std::invalid_argument naming the variable that is missing or out of range.
Ranks ranks_from_environment(const std::function<const char*(const char*)>& getenv);
Ranks ranks_from_environment();

}  // namespace lookat::policy
