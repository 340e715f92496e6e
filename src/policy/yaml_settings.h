// The parts of a YAML settings file that every config loader shares (policy
// presets here, study configs in study/): reading the text, checking it is
// `key: value` lines, and splitting a `key=value` override. Errors are
// std::invalid_argument naming where they are.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <utility>

namespace lookat::policy {

/// \brief The text of a settings file; `what` names it in the error ("config").
std::string read_settings_file(const std::string& path, const std::string& what);

/// \brief Parses YAML that must be empty or a map with plain (scalar) keys.
YAML::Node parse_settings(const std::string& yaml, const std::string& where);

struct Assignment {
  std::string key;
  YAML::Node value;
  std::string where;  ///< "override key=value", for errors
};

/// \brief Splits "key=value", the value in YAML syntax.
Assignment parse_assignment(const std::string& assignment);

}  // namespace lookat::policy
