#include "study/config.h"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "policy/config.h"
#include "policy/yaml_settings.h"
#include "sim/world.h"
#include "spaces/spaces.h"
#include "study/configs.h"  // generated: kStudyConfigs {name, yaml}

namespace lookat::study {
namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

template <typename T>
T as(const YAML::Node& node, const std::string& where, const std::string& expected) {
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    throw std::invalid_argument(where + " must be " + expected + ", got '" + YAML::Dump(node) + "'");
  }
}

// A number for every task, or a map task: number (demos, epochs).
std::map<std::string, int> per_task(const StudyConfig& c, const YAML::Node& v, const std::string& at,
                                    const std::string& what) {
  const std::string expected = "an integer or a map task: " + what;
  if (!v.IsScalar()) return as<std::map<std::string, int>>(v, at, expected);
  std::map<std::string, int> out;
  for (const auto& t : c.tasks) out[t] = as<int>(v, at, expected);
  return out;
}

void set_value(StudyConfig& c, const std::string& key, const YAML::Node& v, const std::string& where) {
  const std::string at = where + ": " + key;
  if (key == "tasks") c.tasks = as<std::vector<std::string>>(v, at, "a list of task names");
  else if (key == "spaces") c.spaces = as<std::vector<std::string>>(v, at, "a list of space names");
  else if (key == "demos") c.demos = per_task(c, v, at, "demonstrations");
  else if (key == "collect_seed") c.collect_seed = as<std::int64_t>(v, at, "an integer");
  else if (key == "image_size") c.image_size = as<int>(v, at, "an integer");
  else if (key == "preset") c.preset = as<std::string>(v, at, "a preset name");
  else if (key == "overrides") c.overrides = as<std::vector<std::string>>(v, at, "a list of key=value strings");
  else if (key == "epochs") c.epochs = per_task(c, v, at, "epochs");
  else if (key == "eval_every") c.eval_every = as<int>(v, at, "an integer");
  else if (key == "rollouts") c.rollouts = as<int>(v, at, "an integer");
  else if (key == "eval_seed") c.eval_seed = as<std::int64_t>(v, at, "an integer");
  else if (key == "videos") c.videos = as<int>(v, at, "an integer");
  else if (key == "workers") c.workers = as<int>(v, at, "an integer");
  else if (key == "viewpoint_ablation") c.viewpoint_ablation = as<bool>(v, at, "true or false");
  else {
    throw std::invalid_argument(where + ": unknown key '" + key +
                                "'; keys are tasks, spaces, demos, collect_seed, image_size, preset, overrides, "
                                "epochs, eval_every, rollouts, eval_seed, videos, workers, viewpoint_ablation");
  }
}

void validate(const StudyConfig& c, const std::string& where) {
  const std::string at = where + ": ";
  require(!c.tasks.empty(), at + "tasks must not be empty");
  for (const auto& t : c.tasks) {
    const auto names = sim::task_names();
    require(std::find(names.begin(), names.end(), t) != names.end(), at + "unknown task '" + t + "'");
    require(c.epochs.count(t) == 1, at + "epochs has no entry for task " + t);
    require(c.epochs.at(t) >= 1, at + "epochs for " + t + " must be at least 1");
    require(c.demos.count(t) == 1, at + "demos has no entry for task " + t);
    require(c.demos.at(t) >= 1, at + "demos for " + t + " must be at least 1");
    require(c.collect_seed >= 0 && static_cast<std::uint64_t>(c.collect_seed) + c.demos.at(t) <= sim::kMaxSeed,
            at + "collect_seed must be in [0, " + std::to_string(sim::kMaxSeed) + "] (with demos)");
  }
  require(!c.spaces.empty(), at + "spaces must not be empty");
  for (const auto& s : c.spaces) {
    try {
      spaces::by_name(s);
    } catch (const std::exception& e) {
      throw std::invalid_argument(at + e.what());
    }
  }
  require(c.image_size >= 16 && c.image_size <= 1024, at + "image_size must be in [16, 1024]");
  require(c.eval_every >= 1, at + "eval_every must be at least 1");
  require(c.rollouts >= 1, at + "rollouts must be at least 1");
  require(c.eval_seed >= 0 && static_cast<std::uint64_t>(c.eval_seed) + c.rollouts <= sim::kMaxSeed,
          at + "eval_seed must be in [0, " + std::to_string(sim::kMaxSeed) + "] (with rollouts)");
  require(c.videos >= 0 && c.videos <= c.rollouts, at + "videos must be in [0, rollouts]");
  require(c.workers >= 1, at + "workers must be at least 1");
  policy::PolicyConfig p = policy::load_config(c.preset);  // names the presets there are
  for (const auto& o : c.overrides) {
    try {
      policy::apply_override(p, o);
    } catch (const std::exception& e) {
      throw std::invalid_argument(at + "overrides: " + e.what());
    }
    require(o.rfind("epochs=", 0) != 0 && o.rfind("checkpoint_every=", 0) != 0 && o.rfind("threads=", 0) != 0,
            at + "overrides: set epochs, eval_every and workers as study keys, not '" + o + "'");
  }
}

}  // namespace

policy::PolicyConfig StudyConfig::policy_config() const {
  policy::PolicyConfig p = policy::load_config(preset);
  for (const auto& o : overrides) policy::apply_override(p, o);
  return p;
}

std::vector<int> StudyConfig::eval_epochs(const std::string& task) const {
  std::vector<int> out;
  const int last = epochs_for(task);
  for (int e = eval_every; e < last; e += eval_every) out.push_back(e);
  out.push_back(last);
  return out;
}

std::vector<std::string> study_config_names() {
  std::vector<std::string> names;
  for (const auto& c : kStudyConfigs) names.emplace_back(c.name);
  return names;
}

StudyConfig parse_study_config(const std::string& yaml, const std::string& where) {
  const YAML::Node root = policy::parse_settings(yaml, where);
  StudyConfig c;
  // tasks first, so that `epochs: N` applies to the tasks given.
  if (root["tasks"]) set_value(c, "tasks", root["tasks"], where);
  for (const auto& item : root) {
    const std::string key = item.first.as<std::string>();
    if (key != "tasks") set_value(c, key, item.second, where);
  }
  validate(c, where);
  return c;
}

StudyConfig load_study_config(const std::string& name_or_path) {
  const std::filesystem::path path(name_or_path);
  if (path.extension() == ".yaml" || path.extension() == ".yml") {
    return parse_study_config(policy::read_settings_file(name_or_path, "study config"), name_or_path);
  }
  for (const auto& c : kStudyConfigs) {
    if (name_or_path == c.name) return parse_study_config(c.yaml, std::string("study config ") + c.name);
  }
  std::string names;
  for (const auto& n : study_config_names()) names += (names.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown study config '" + name_or_path + "'; choose one of " + names +
                              " or give a .yaml file");
}

void apply_study_override(StudyConfig& config, const std::string& assignment) {
  const policy::Assignment a = policy::parse_assignment(assignment);
  StudyConfig changed = config;  // on a bad value the configuration stays as it was
  set_value(changed, a.key, a.value, a.where);
  validate(changed, a.where);
  config = changed;
}

std::string to_yaml(const StudyConfig& c) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "tasks" << YAML::Value << YAML::Flow << c.tasks;
  out << YAML::Key << "spaces" << YAML::Value << YAML::Flow << c.spaces;
  const auto per_task_value = [&](const std::map<std::string, int>& m) {  // one number when all agree
    const bool same = std::all_of(m.begin(), m.end(), [&](const auto& kv) { return kv.second == m.begin()->second; });
    if (same && !m.empty()) {
      out << m.begin()->second;
    } else {
      out << YAML::Flow << m;
    }
  };
  out << YAML::Key << "demos" << YAML::Value;
  per_task_value(c.demos);
  out << YAML::Key << "collect_seed" << YAML::Value << c.collect_seed;
  out << YAML::Key << "image_size" << YAML::Value << c.image_size;
  out << YAML::Key << "preset" << YAML::Value << c.preset;
  out << YAML::Key << "overrides" << YAML::Value << YAML::Flow << c.overrides;
  out << YAML::Key << "epochs" << YAML::Value << YAML::Flow << c.epochs;
  out << YAML::Key << "eval_every" << YAML::Value << c.eval_every;
  out << YAML::Key << "rollouts" << YAML::Value << c.rollouts;
  out << YAML::Key << "eval_seed" << YAML::Value << c.eval_seed;
  out << YAML::Key << "videos" << YAML::Value << c.videos;
  out << YAML::Key << "workers" << YAML::Value << c.workers;
  out << YAML::Key << "viewpoint_ablation" << YAML::Value << c.viewpoint_ablation;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string to_json(const StudyConfig& c) {
  const nlohmann::ordered_json j = {{"tasks", c.tasks},           {"spaces", c.spaces},
                                    {"demos", c.demos},           {"collect_seed", c.collect_seed},
                                    {"image_size", c.image_size}, {"preset", c.preset},
                                    {"overrides", c.overrides},   {"epochs", c.epochs},
                                    {"eval_every", c.eval_every}, {"rollouts", c.rollouts},
                                    {"eval_seed", c.eval_seed},   {"videos", c.videos},
                                    {"workers", c.workers},       {"viewpoint_ablation", c.viewpoint_ablation}};
  return j.dump();
}

}  // namespace lookat::study
