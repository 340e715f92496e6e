// libFuzzer target: the YAML loaders of policy presets and study configs and
// their key=value overrides. Any input is either accepted (and then valid and
// printable) or refused with std::invalid_argument naming the problem; no
// other exception, crash or hang.
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "policy/config.h"
#include "study/config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 4) {
      case 0: {
        const lookat::policy::PolicyConfig c = lookat::policy::parse_config(text, "fuzz");
        lookat::policy::validate(lookat::policy::parse_config(lookat::policy::to_yaml(c), "round trip"));
        break;
      }
      case 1: {
        lookat::policy::PolicyConfig c = lookat::policy::load_config("tiny");
        lookat::policy::apply_override(c, text);
        lookat::policy::validate(c);
        break;
      }
      case 2: {
        const lookat::study::StudyConfig c = lookat::study::parse_study_config(text, "fuzz");
        lookat::study::parse_study_config(lookat::study::to_yaml(c), "round trip");
        break;
      }
      default: {
        lookat::study::StudyConfig c = lookat::study::load_study_config("smoke");
        lookat::study::apply_study_override(c, text);
        break;
      }
    }
  } catch (const std::invalid_argument&) {
    // refused with a message: what users get
  }
  return 0;
}
