#include "policy/yaml_settings.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace lookat::policy {

std::string read_settings_file(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read " + what + " " + path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

YAML::Node parse_settings(const std::string& yaml, const std::string& where) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    throw std::invalid_argument(where + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) + ": " +
                                e.msg);
  }
  if (root.IsNull()) return root;
  if (!root.IsMap()) throw std::invalid_argument(where + ": expected 'key: value' lines");
  for (const auto& item : root) {
    if (!item.first.IsScalar()) {
      throw std::invalid_argument(where + ": keys must be plain names, got '" + YAML::Dump(item.first) + "'");
    }
  }
  return root;
}

Assignment parse_assignment(const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw std::invalid_argument("override '" + assignment + "' must look like key=value");
  }
  Assignment a{assignment.substr(0, eq), {}, "override " + assignment};
  try {
    a.value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::ParserException& e) {
    throw std::invalid_argument(a.where + ": " + e.msg);
  }
  return a;
}

}  // namespace lookat::policy
