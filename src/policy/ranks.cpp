#include "policy/ranks.h"

#include <charconv>
#include <cstdlib>
#include <stdexcept>

namespace lookat::policy {
namespace {

long parse_integer(const char* name, const char* text, long low, long high) {
  long value = 0;
  const char* end = text + std::char_traits<char>::length(text);
  const auto [stop, error] = std::from_chars(text, end, value);
  if (error != std::errc() || stop != end || value < low || value > high) {
    throw std::invalid_argument(std::string("the environment variable ") + name + "=" + text +
                                " must be an integer in [" + std::to_string(low) + ", " + std::to_string(high) + "]");
  }
  return value;
}

}  // namespace

Ranks ranks_from_environment(const std::function<const char*(const char*)>& getenv) {
  Ranks r;
  // torchrun's names win over Slurm's: a launcher inside a Slurm job sets them.
  const bool torchrun = getenv("WORLD_SIZE") != nullptr;
  const char* world_name = torchrun ? "WORLD_SIZE" : "SLURM_NTASKS";
  const char* rank_name = torchrun ? "RANK" : "SLURM_PROCID";
  const char* local_name = torchrun ? "LOCAL_RANK" : "SLURM_LOCALID";
  const char* world = getenv(world_name);
  if (!world) return r;
  r.world_size = static_cast<int>(parse_integer(world_name, world, 1, 1 << 16));
  if (!r.distributed()) return r;
  const char* rank = getenv(rank_name);
  if (!rank) throw std::invalid_argument(std::string(world_name) + " is set but " + rank_name + " is not");
  r.rank = static_cast<int>(parse_integer(rank_name, rank, 0, r.world_size - 1));
  const char* local = getenv(local_name);
  r.local_rank = local ? static_cast<int>(parse_integer(local_name, local, 0, r.world_size - 1)) : r.rank;
  const char* addr = getenv("MASTER_ADDR");
  const char* port = getenv("MASTER_PORT");
  if (!addr || !port || !*addr) {
    throw std::invalid_argument(std::string("a training of ") + std::to_string(r.world_size) +
                                " ranks needs MASTER_ADDR and MASTER_PORT (the host and a free port of rank 0), "
                                "e.g. export MASTER_ADDR=$(scontrol show hostnames \"$SLURM_JOB_NODELIST\" | head -n1) "
                                "MASTER_PORT=29500");
  }
  r.master_addr = addr;
  r.master_port = static_cast<std::uint16_t>(parse_integer("MASTER_PORT", port, 1, 65535));
  return r;
}

Ranks ranks_from_environment() {
  return ranks_from_environment([](const char* name) -> const char* { return std::getenv(name); });
}

}  // namespace lookat::policy
