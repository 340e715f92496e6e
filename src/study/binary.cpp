// One binary per study (binary.h).
#include "study/binary.h"

#include <fstream>
#include <string_view>
#include <set>
#include <stdexcept>

#include "base/atomic_file.h"
#include "base/cpu.h"
#include "base/fnv1a.h"
#include "base/json_file.h"
#include "data/provenance.h"
#include "study/child_process.h"

namespace lookat::study {
namespace fs = std::filesystem;

namespace {

constexpr const char* kIdentityFile = "binary.json";

std::string file_hash(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  base::Fnv1a hash;
  std::vector<char> buffer(1 << 20);
  while (in.read(buffer.data(), static_cast<std::streamsize>(buffer.size())) || in.gcount() > 0) {
    hash.mix(std::string_view(buffer.data(), static_cast<size_t>(in.gcount())));
  }
  return hash.text();
}

void write_identities(const fs::path& dir, const std::vector<BinaryIdentity>& ids) {
  nlohmann::ordered_json j;
  j["binary"] = ids.front().to_json();
  j["history"] = nlohmann::ordered_json::array();
  for (const BinaryIdentity& id : ids) j["history"].push_back(id.to_json());
  base::write_file_atomically(dir / kIdentityFile, j.dump(2) + "\n", true);
}

}  // namespace

nlohmann::ordered_json BinaryIdentity::to_json() const {
  return {{"commit", commit}, {"hash", hash}, {"cpu_model", cpu_model}, {"cpu_features", cpu_features}};
}

BinaryIdentity BinaryIdentity::from_json(const nlohmann::json& j) {
  return {j.at("commit").get<std::string>(), j.at("hash").get<std::string>(), j.at("cpu_model").get<std::string>(),
          j.at("cpu_features").get<std::vector<std::string>>()};
}

BinaryIdentity identify(const fs::path& program) {
  return {data::lookat_commit(), file_hash(program), base::this_cpu().model, base::this_cpu().features};
}

std::string difference(const BinaryIdentity& frozen, const BinaryIdentity& now) {
  if (frozen.hash != now.hash) {
    return "another lookat binary (commit " + now.commit + ", hash " + now.hash + ") than the one it started with " +
           "(commit " + frozen.commit + ", hash " + frozen.hash + ")";
  }
  if (frozen.cpu_features != now.cpu_features) {
    const auto list = [](const std::vector<std::string>& f) {
      std::string s;
      for (const auto& x : f) s += (s.empty() ? "" : " ") + x;
      return s.empty() ? std::string("none") : s;
    };
    return "a CPU with other features (" + list(now.cpu_features) + ") than the one it started on (" +
           list(frozen.cpu_features) + ")";
  }
  return "";
}

std::vector<BinaryIdentity> frozen_binaries(const fs::path& out) {
  std::vector<BinaryIdentity> ids;
  if (!fs::exists(out / kIdentityFile)) return ids;
  const auto j = base::read_json_file<nlohmann::json>(out / kIdentityFile, "start the study again with --force");
  for (const auto& h : j.at("history")) ids.push_back(BinaryIdentity::from_json(h));
  return ids;
}

std::string provenance_summary(const fs::path& out) {
  const auto read = [&out](const char* name) {
    return fs::exists(out / name) ? base::read_json_file<nlohmann::ordered_json>(out / name, "delete it")
                                  : nlohmann::ordered_json::object();
  };
  const nlohmann::ordered_json stamps = read("stages.json"), timings = read("timings.json");
  const std::vector<BinaryIdentity> ids = frozen_binaries(out);
  if (ids.empty()) {
    if (timings.empty()) return "";
    // A study from before binary.json: say so, with the commits its runs and
    // evaluations name, rather than say nothing.
    std::set<std::string> commits;
    for (const char* folder : {"runs", "retrain"}) {
      if (!fs::is_directory(out / folder)) continue;
      for (const auto& f : fs::recursive_directory_iterator(out / folder)) {
        const std::string name = f.path().filename().string();
        if (name != "run.json" && name != "summary.json") continue;
        const auto j = base::read_json_file<nlohmann::json>(f.path(), "delete it");
        if (j.contains("commit") && j.at("commit").is_string()) commits.insert(j.at("commit").get<std::string>());
      }
    }
    std::string text = "No binary was recorded: this study's " + std::to_string(timings.size()) +
                       " stages were made before lookat froze one binary per study.";
    if (!commits.empty()) {
      text += " Its runs and evaluations name " + std::to_string(commits.size()) +
              (commits.size() == 1 ? " commit:" : " commits:");
      for (const auto& c : commits) text += " " + c;
      text += ".";
    }
    return text;
  }
  const auto describe = [](const BinaryIdentity& id) {
    std::string features;
    for (const auto& f : id.cpu_features) features += (features.empty() ? "" : ", ") + f;
    return "commit " + id.commit + " (hash " + id.hash + ") on " + id.cpu_model + " (" +
           (features.empty() ? std::string("none") : features) + ")";
  };
  const BinaryIdentity& first = ids.front();
  std::string text = "The study's binary (binary.json; its copy: bin/lookat): " + describe(first) + ".";
  // One pass over the stamps: the stages made by another binary, the
  // precisions, and the threads a cell had (they set its training's bits: a
  // study resumed with other workers mixes them).
  std::vector<std::string> other, unrecorded;
  std::set<std::string> precisions;
  std::set<int> threads;
  for (const auto& [stage, stamp] : stamps.items()) {
    const BinaryIdentity id = BinaryIdentity::from_json(stamp);
    if (!difference(first, id).empty()) other.push_back(stage + ": " + describe(id));
    precisions.insert(stamp.value("precision", "fp32"));
    if (stamp.contains("threads")) threads.insert(stamp.at("threads").get<int>());
  }
  for (const auto& [stage, seconds] : timings.items()) {
    if (!stamps.contains(stage)) unrecorded.push_back(stage);
  }
  const auto joined = [](const auto& values, const auto& text_of) {
    std::string list;
    for (const auto& v : values) list += (list.empty() ? "" : " and ") + text_of(v);
    return list;
  };
  if (!precisions.empty()) text += " Precision: " + joined(precisions, [](const std::string& p) { return p; }) + ".";
  if (!threads.empty()) {
    text += " libtorch threads per cell: " + joined(threads, [](int t) { return std::to_string(t); }) +
            (threads.size() > 1 ? " (resumed with other workers)." : ".");
  }
  if (other.empty() && unrecorded.empty()) return text + " Every stage was made by it.";
  if (!other.empty()) {
    text += " " + std::to_string(other.size()) + " stages were made otherwise (--allow-binary-change):";
    for (const auto& s : other) text += "\n- " + s;
  }
  if (!unrecorded.empty()) {
    text += "\n\n" + std::to_string(unrecorded.size()) + " stages were made before binaries were recorded:";
    for (const auto& s : unrecorded) text += " " + s;
    text += ".";
  }
  return text;
}

std::pair<fs::path, BinaryIdentity> freeze_binary(const fs::path& program, const fs::path& out, bool allow_change,
                                                  const std::string& resume_command) {
  const fs::path copy = out / "bin" / "lookat";
  std::vector<BinaryIdentity> ids = frozen_binaries(out);
  const BinaryIdentity now = identify(program);
  if (ids.empty()) {  // a new study (or one from before binary.json)
    freeze_program(program, copy);
    write_identities(out, {now});
    return {copy, now};
  }
  const std::string why = difference(ids.back(), now);
  if (why.empty()) {
    if (!fs::exists(copy)) freeze_program(program, copy);  // a fresh clone of a committed study, the same binary
    return {copy, ids.back()};
  }
  if (!allow_change) {
    const std::string with = fs::exists(copy) ? "its frozen binary (" + copy.string() + " " + resume_command + ")"
                                              : "a build of commit " + ids.back().commit + " (its frozen copy is not here)";
    throw std::runtime_error("this study is run by " + why + "; resume it with " + with +
                             " on a CPU with the same features, or pass --allow-binary-change to go on with this one "
                             "(the report then marks the stages it makes)");
  }
  freeze_program(program, copy);
  ids.push_back(now);
  write_identities(out, ids);
  return {copy, now};
}

}  // namespace lookat::study
