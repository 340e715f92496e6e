// The CPU a result was measured or produced on: machines of one kind differ
// in it (AVX-512 with BF16 on one, AVX2 only on another), so benchmarks and
// runs name it, and code paths are chosen at run time. Header only: the
// policy-only GPU build (LOOKAT_POLICY_ONLY), which has no data library, uses it.
#pragma once

#include <algorithm>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace lookat::base {

struct CpuDescription {
  std::string model = "unknown";      ///< /proc/cpuinfo's model name
  int cores = 0;                      ///< hardware threads this process may use
  std::vector<std::string> features;  ///< those of kCpuFeatures it has
};

/// The features that choose code paths or explain a figure.
inline constexpr const char* kCpuFeatures[] = {"avx2", "avx512f", "avx512_bf16", "avx512_vnni", "amx_tile", "amx_bf16"};

/// \brief This machine's CPU, read once from /proc/cpuinfo.
inline const CpuDescription& this_cpu() {
  static const CpuDescription cpu = [] {
    CpuDescription d;
    d.cores = static_cast<int>(std::thread::hardware_concurrency());
    std::ifstream in("/proc/cpuinfo");
    std::string line, flags;
    while ((d.model == "unknown" || flags.empty()) && std::getline(in, line)) {
      const auto colon = line.find(':');
      if (colon == std::string::npos || colon == 0) continue;
      const std::string key = line.substr(0, line.find_last_not_of(" \t", colon - 1) + 1);
      const std::string value = colon + 2 <= line.size() ? line.substr(colon + 2) : "";
      if (key == "model name" && d.model == "unknown") d.model = value;
      if (key == "flags" && flags.empty()) flags = " " + value + " ";
    }
    for (const char* f : kCpuFeatures) {
      if (flags.find(std::string(" ") + f + " ") != std::string::npos) d.features.emplace_back(f);
    }
    return d;
  }();
  return cpu;
}

/// \brief Whether this machine's CPU has a feature (a name of kCpuFeatures).
inline bool cpu_has(const std::string& feature) {
  const std::vector<std::string>& f = this_cpu().features;
  return std::find(f.begin(), f.end(), feature) != f.end();
}

}  // namespace lookat::base
