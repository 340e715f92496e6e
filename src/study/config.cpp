// The study's settings: embedded configs, YAML, overrides and their checks (config.h).
#include "study/config.h"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "policy/config.h"
#include "policy/yaml_settings.h"
#include "robot/mjcf.h"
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

// The one list of a study config's keys, in the order files show them; each
// key's type decides how it is read, written and described.
template <class Config, class Visit>
void for_each_key(Config& c, Visit&& visit) {
  visit("tasks", c.tasks);
  visit("spaces", c.spaces);
  visit("cells", c.cells);
  visit("demos", c.demos);
  visit("datasets", c.datasets);
  visit("collect_seed", c.collect_seed);
  visit("image_size", c.image_size);
  visit("preset", c.preset);
  visit("overrides", c.overrides);
  visit("epochs", c.epochs);
  visit("eval_every", c.eval_every);
  visit("rollouts", c.rollouts);
  visit("eval_seed", c.eval_seed);
  visit("validation_rollouts", c.validation_rollouts);
  visit("validation_seed", c.validation_seed);
  visit("videos", c.videos);
  visit("workers", c.workers);
  visit("training_seeds", c.training_seeds);
  visit("seeded_spaces", c.seeded_spaces);
  visit("viewpoint_ablation", c.viewpoint_ablation);
  visit("ablations", c.ablations);
  visit("run_order", c.run_order);
}

void read_value(const StudyConfig& c, std::map<std::string, int>& field, const YAML::Node& v, const std::string& at) {
  field = per_task(c, v, at, "number");
}
void read_value(const StudyConfig&, std::map<std::string, std::string>& field, const YAML::Node& v,
                const std::string& at) {
  field = as<std::map<std::string, std::string>>(v, at, "a map task: dataset file");
}
void read_value(const StudyConfig&, std::vector<std::string>& field, const YAML::Node& v, const std::string& at) {
  field = as<std::vector<std::string>>(v, at, "a list of names");
}
void read_value(const StudyConfig&, std::vector<Cell>& field, const YAML::Node& v, const std::string& at) {
  const std::string expected =
      "a list of {task, space, camera, rotation_frame} maps (camera defaults to ego, rotation_frame to arm_mount)";
  if (!v.IsSequence()) throw std::invalid_argument(at + " must be " + expected);
  field.clear();
  for (const YAML::Node& item : v) {
    if (!item.IsMap()) throw std::invalid_argument(at + " must be " + expected + ", got '" + YAML::Dump(item) + "'");
    Cell cell;
    for (const auto& kv : item) {
      const std::string key = as<std::string>(kv.first, at, expected);
      std::string* target = key == "task"             ? &cell.task
                            : key == "space"          ? &cell.space
                            : key == "camera"         ? &cell.camera
                            : key == "rotation_frame" ? &cell.rotation_frame
                                                      : nullptr;
      if (!target) {
        throw std::invalid_argument(at + ": a cell has an unknown key '" + key +
                                    "'; keys are task, space, camera, rotation_frame");
      }
      *target = as<std::string>(kv.second, at + "." + key, "a name");
    }
    if (cell.task.empty() || cell.space.empty()) throw std::invalid_argument(at + ": every cell needs a task and a space");
    field.push_back(cell);
  }
}
void read_value(const StudyConfig&, std::string& field, const YAML::Node& v, const std::string& at) {
  field = as<std::string>(v, at, "a name");
}
void read_value(const StudyConfig&, bool& field, const YAML::Node& v, const std::string& at) {
  field = as<bool>(v, at, "true or false");
}
template <class Integer>
void read_value(const StudyConfig&, Integer& field, const YAML::Node& v, const std::string& at) {
  field = as<Integer>(v, at, "an integer");
}

void set_value(StudyConfig& c, const std::string& key, const YAML::Node& v, const std::string& where) {
  bool known = false;
  std::string keys;
  for_each_key(c, [&](const char* name, auto& field) {
    keys += (keys.empty() ? "" : ", ") + std::string(name);
    if (key != name) return;
    known = true;
    read_value(c, field, v, where + ": " + key);
  });
  if (!known) throw std::invalid_argument(where + ": unknown key '" + key + "'; keys are " + keys);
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
  for (const auto& [task, file] : c.datasets) {
    require(std::find(c.tasks.begin(), c.tasks.end(), task) != c.tasks.end(),
            at + "datasets: task '" + task + "' is not in tasks");
    require(!file.empty(), at + "datasets: the file for " + task + " is empty");
  }
  require(!c.spaces.empty(), at + "spaces must not be empty");
  for (const auto& s : c.spaces) {
    try {
      spaces::by_name(s);
    } catch (const std::exception& e) {
      throw std::invalid_argument(at + e.what());
    }
  }
  for (const Cell& cell : c.cells) {
    const std::string name = "cell {" + cell.task + ", " + cell.space + ", " + cell.camera + "}";
    require(std::find(c.tasks.begin(), c.tasks.end(), cell.task) != c.tasks.end(),
            at + name + ": its task is not in tasks");
    try {
      spaces::by_name(cell.space);
      sim::parse_view(cell.camera);
      spaces::parse_rotation_frame(cell.rotation_frame);
    } catch (const std::exception& e) {
      throw std::invalid_argument(at + name + ": " + e.what());
    }
    require(std::count(c.cells.begin(), c.cells.end(), cell) == 1, at + name + " is listed twice");
  }
  require(c.run_order == kFirstRunsOrder || c.run_order == kCellByCellOrder,
          at + "run_order must be " + kFirstRunsOrder + " or " + kCellByCellOrder + ", got '" + c.run_order + "'");
  require(c.image_size >= 16 && c.image_size <= 1024, at + "image_size must be in [16, 1024]");
  require(c.eval_every >= 1, at + "eval_every must be at least 1");
  require(c.rollouts >= 1, at + "rollouts must be at least 1");
  require(c.eval_seed >= 0 && static_cast<std::uint64_t>(c.eval_seed) + c.rollouts <= sim::kMaxSeed,
          at + "eval_seed must be in [0, " + std::to_string(sim::kMaxSeed) + "] (with rollouts)");
  require(c.videos >= 0 && c.videos <= c.rollouts, at + "videos must be in [0, rollouts]");
  require(c.validation_rollouts >= 0, at + "validation_rollouts must be at least 0 (0: no validation seeds)");
  if (c.validated()) {
    require(c.validation_seed >= 0 &&
                static_cast<std::uint64_t>(c.validation_seed) + c.validation_rollouts <= sim::kMaxSeed,
            at + "validation_seed must be in [0, " + std::to_string(sim::kMaxSeed) + "] (with validation_rollouts)");
    // The seeds that choose must not be the seeds that report; an evaluation
    // refuses the collection's seeds on its own (eval::actor_of).
    const bool apart = c.validation_seed + c.validation_rollouts <= c.eval_seed ||
                       c.eval_seed + c.rollouts <= c.validation_seed;
    require(apart, at + "the validation seeds [" + std::to_string(c.validation_seed) + ", " +
                       std::to_string(c.validation_seed + c.validation_rollouts) + ") overlap the test seeds [" +
                       std::to_string(c.eval_seed) + ", " + std::to_string(c.eval_seed + c.rollouts) +
                       "); move validation_seed or eval_seed");
  }
  require(c.workers >= 1, at + "workers must be at least 1");
  require(c.training_seeds >= 1, at + "training_seeds must be at least 1");
  for (const std::string& s : c.seeded_spaces) {
    if (s == kBestSpace) {
      require(c.validated(), at + "seeded_spaces: 'best' is chosen on the validation seeds; set validation_rollouts");
      continue;
    }
    const bool in_study = c.cells.empty() ? std::find(c.spaces.begin(), c.spaces.end(), s) != c.spaces.end()
                                          : std::any_of(c.cells.begin(), c.cells.end(), [&](const Cell& x) { return x.space == s; });
    require(in_study, at + "seeded_spaces: '" + s + "' is not a space of this study's cells (or 'best')");
  }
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
  for (const std::string& name : c.ablations) {
    eval::Ablation a;
    try {
      a = study_ablation(name);
    } catch (const std::exception& e) {
      throw std::invalid_argument(at + "ablations: " + e.what());
    }
    require(a.image == eval::ImageContent::seen || observation::uses_image(p.obs),
            at + "ablations: " + name + " changes the policy's image, and this study's policies observe " +
                policy::to_string(p.obs) + ": drop it or use obs=image");
    require(a.viewpoint.mode == eval::ViewpointMode::follow || policy::through_camera(p.obs),
            at + "ablations: " + name + " moves the camera, and this study's policies do not see through it: drop it");
    require(std::count(c.ablations.begin(), c.ablations.end(), name) == 1, at + "ablations: " + name + " is listed twice");
  }
}

}  // namespace

eval::Ablation study_ablation(const std::string& name) {
  std::string names;
  for (const auto& [known, ablation] : kStudyAblations) {
    if (name == known) return ablation;
    names += (names.empty() ? "" : ", ") + std::string(known);
  }
  throw std::invalid_argument("'" + name + "' is not an ablation; the ablations are " + names);
}

std::string study_ablation_name(const eval::Ablation& ablation) {
  for (const auto& [name, known] : kStudyAblations) {
    if (ablation == known) return name;
  }
  return eval::eval_folder_name("", ablation).substr(1);  // the held viewpoint: "hold-after-Ts"
}

policy::PolicyConfig StudyConfig::policy_config() const {
  policy::PolicyConfig p = policy::load_config(preset);
  for (const auto& o : overrides) policy::apply_override(p, o);
  return p;
}

std::vector<Cell> StudyConfig::cell_list() const {
  std::vector<Cell> out = cells;
  if (out.empty()) {
    for (const auto& t : tasks) {
      for (const auto& s : spaces) out.push_back({t, s, std::string(robot::mjcf::kEgoCamera)});
    }
  }
  const auto seeded = [&](const Cell& c) {
    return std::find(seeded_spaces.begin(), seeded_spaces.end(), c.space) != seeded_spaces.end();
  };
  if (run_order == kCellByCellOrder) {
    std::vector<Cell> ordered;
    for (const Cell& first : out) {
      ordered.push_back(first);
      if (!seeded(first)) continue;
      for (const Cell& further : further_runs(first)) ordered.push_back(further);
    }
    return ordered;
  }
  const size_t first_runs = out.size();
  for (size_t i = 0; i < first_runs; ++i) {
    if (!seeded(out[i])) continue;
    for (const Cell& further : further_runs(out[i])) out.push_back(further);
  }
  return out;
}

std::vector<Cell> StudyConfig::further_runs(const Cell& first) const {
  std::vector<Cell> out;
  for (int k = 1; k < training_seeds; ++k) {
    Cell c = first;
    c.training_seed = k;
    out.push_back(c);
  }
  return out;
}

bool StudyConfig::seeds_best() const {
  return std::find(seeded_spaces.begin(), seeded_spaces.end(), kBestSpace) != seeded_spaces.end();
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
  for_each_key(c, [&](const char* name, const auto& field) {
    using Field = std::decay_t<decltype(field)>;
    if constexpr (std::is_same_v<Field, std::vector<Cell>>) {
      if (field.empty()) return;  // the task x space product: nothing to write
      out << YAML::Key << name << YAML::Value << YAML::BeginSeq;
      for (const Cell& cell : field) {
        out << YAML::Flow << YAML::BeginMap << YAML::Key << "task" << YAML::Value << cell.task << YAML::Key << "space"
            << YAML::Value << cell.space << YAML::Key << "camera" << YAML::Value << cell.camera;
        // Only where it is not the default: studies from before the key keep their files.
        if (cell.rotation_frame != spaces::kDefaultRotationFrameName) {
          out << YAML::Key << "rotation_frame" << YAML::Value << cell.rotation_frame;
        }
        out << YAML::EndMap;
      }
      out << YAML::EndSeq;
    } else if constexpr (std::is_same_v<Field, std::map<std::string, int>>) {
      out << YAML::Key << name << YAML::Value;
      // One number when every task has the same.
      const bool same = std::all_of(field.begin(), field.end(),
                                    [&](const auto& kv) { return kv.second == field.begin()->second; });
      if (same && !field.empty()) {
        out << field.begin()->second;
      } else {
        out << YAML::Flow << field;
      }
    } else if constexpr (std::is_same_v<Field, std::map<std::string, std::string>>) {
      if (field.empty()) return;  // the expert's demonstrations: nothing to write
      out << YAML::Key << name << YAML::Value << YAML::Flow << field;
    } else if constexpr (std::is_same_v<Field, std::vector<std::string>>) {
      out << YAML::Key << name << YAML::Value << YAML::Flow << field;
    } else if constexpr (std::is_same_v<Field, std::string>) {
      if (std::string_view(name) == "run_order" && field == kFirstRunsOrder) return;  // as studies before the key
      out << YAML::Key << name << YAML::Value << field;
    } else {
      out << YAML::Key << name << YAML::Value << field;
    }
  });
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string to_json(const StudyConfig& c) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for_each_key(c, [&](const char* name, const auto& field) {
    using Field = std::decay_t<decltype(field)>;
    if constexpr (std::is_same_v<Field, std::vector<Cell>>) {
      nlohmann::ordered_json cells = nlohmann::ordered_json::array();
      for (const Cell& cell : field) {
        nlohmann::ordered_json entry = {{"task", cell.task}, {"space", cell.space}, {"camera", cell.camera}};
        if (cell.rotation_frame != spaces::kDefaultRotationFrameName) entry["rotation_frame"] = cell.rotation_frame;
        cells.push_back(entry);
      }
      j[name] = cells;
    } else if constexpr (std::is_same_v<Field, std::string>) {
      if (std::string_view(name) != "run_order" || field != kFirstRunsOrder) j[name] = field;
    } else {
      j[name] = field;
    }
  });
  return j.dump();
}

}  // namespace lookat::study
