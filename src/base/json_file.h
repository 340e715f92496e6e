// Reading the JSON files lookat writes (run.json, summary.json, hfc.json,
// timings.json): a missing or damaged file is an error that names it and says
// what to do, never the JSON library's bare message.
#pragma once

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

namespace lookat::base {

/// \brief A file's text; throws std::runtime_error naming it when it cannot be read.
inline std::string read_text_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// \brief Parses a JSON file; `remedy` ends the error for a damaged one
/// (e.g. "train the run again").
template <typename Json = nlohmann::json>
Json read_json_file(const std::filesystem::path& path, const std::string& remedy) {
  const std::string text = read_text_file(path);
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path.string() + " is damaged (" + e.what() + "); " + remedy);
  }
}

}  // namespace lookat::base
