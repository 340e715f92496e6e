// libFuzzer target: the JSON-lines reader of `lookat ik` and `lookat fk`.
// Whatever the bytes, the reader answers or names the bad line; it never
// crashes, hangs or leaves an answer that is not finite.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli/json_lines.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  lookat::ik::Settings settings;
  settings.max_evaluations = 50;  // keep each solve short; correctness is the unit tests' job
  for (const bool ik : {true, false}) {
    std::istringstream in(text);
    std::ostringstream out, err;
    const int code = ik ? lookat::cli::run_ik_lines(in, out, err, settings) : lookat::cli::run_fk_lines(in, out, err);
    if (code != 0 && code != 1) std::abort();
    if (code == 1 && err.str().find("line ") == std::string::npos) std::abort();  // the error names its line
    std::istringstream answers(out.str());
    for (std::string line; std::getline(answers, line);) {
      const nlohmann::json a = nlohmann::json::parse(line);  // every answer is valid JSON
      if (a.contains("q")) {
        for (const auto& v : a.at("q")) {
          if (!std::isfinite(v.get<double>())) std::abort();
        }
      }
    }
  }
  return 0;
}
