// One binary per study: the lookat binary a study starts with is frozen in
// its folder (bin/lookat, not committed) with its identity (binary.json,
// committed with a study's light outputs: commit, a hash of its bytes, the
// CPU's model and features). A resumed study runs the frozen
// copy; run by another binary or on a CPU with other features it refuses,
// unless told to go on, and then records the new binary, so that the report
// can mark the stages produced otherwise (stages.json: which binary made each).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lookat::study {

struct BinaryIdentity {
  std::string commit;  ///< data::lookat_commit() of the binary that froze it
  std::string hash;    ///< FNV-1a-64 of the file's bytes (data/fnv1a.h), 16 hex digits
  std::string cpu_model;
  std::vector<std::string> cpu_features;  ///< base::this_cpu().features

  bool operator==(const BinaryIdentity&) const = default;
  nlohmann::ordered_json to_json() const;
  static BinaryIdentity from_json(const nlohmann::json& j);
};

/// \brief The identity of `program` run on this CPU (its commit: this binary's).
BinaryIdentity identify(const std::filesystem::path& program);

/// \brief Why two identities are not interchangeable ("" when they are): another
/// binary, or a CPU with other features (a CPU's model alone does not count).
std::string difference(const BinaryIdentity& frozen, const BinaryIdentity& now);

/// \brief Freezes `program` into out/bin/lookat with out/binary.json the first
/// time; later, checks that `program` and this CPU are the frozen ones: throws
/// std::runtime_error saying what differs and what to do, unless
/// allow_change, which freezes the new binary and appends it to binary.json's
/// history. Returns the frozen copy to run and its identity.
std::pair<std::filesystem::path, BinaryIdentity> freeze_binary(const std::filesystem::path& program,
                                                               const std::filesystem::path& out, bool allow_change,
                                                               const std::string& resume_command);

/// \brief For the report: the binary, CPU and precision of a study folder's stages
/// (binary.json, stages.json, timings.json), naming every stage made by
/// another binary than the study's first or before binaries were recorded;
/// for a study without binary.json, that none was recorded ("" when it has
/// run no stage either).
std::string provenance_summary(const std::filesystem::path& out);

/// \brief The identities binary.json holds, the first (the study's own) first.
std::vector<BinaryIdentity> frozen_binaries(const std::filesystem::path& out);

}  // namespace lookat::study
