#include "policy/corpus.h"

#include <sstream>
#include <stdexcept>

#include "data/dataset.h"
#include "observation/observation.h"

namespace lookat::policy {
namespace {

constexpr std::uint64_t kFnvOffset = 1469598103934665603ULL, kFnvPrime = 1099511628211ULL;

void mix(std::uint64_t& hash, double value) {  // FNV-1a over the bytes of the numbers
  const auto* bytes = reinterpret_cast<const unsigned char*>(&value);
  for (size_t i = 0; i < sizeof value; ++i) hash = (hash ^ bytes[i]) * kFnvPrime;
}

}  // namespace

std::string fingerprint_text(std::uint64_t fingerprint) {
  std::ostringstream text;
  text << std::hex << fingerprint;
  return text.str();
}

Corpus load_corpus(const std::filesystem::path& path, const spaces::Space& space, ObsMode mode,
                   const robot::RobotModel& model) {
  const data::DatasetReader reader(path);
  reader.check_finite();
  const data::DatasetInfo& info = reader.info();
  if (info.num_demos == 0) throw std::invalid_argument(path.string() + " has no demonstrations");
  const bool with_images = observation::uses_image(mode);
  if (with_images && info.image_width == 0) {
    throw std::invalid_argument(path.string() + " has no images; use obs=privileged or collect with --image");
  }
  if (observation::uses_visible(mode) && info.visible_labels.empty()) {
    throw std::invalid_argument(path.string() + " has no visible keypoints (obs/visible: recorded with the images "
                                "from dataset format 2 on); collect it again with this lookat, or use obs=image");
  }
  try {
    observation::check_camera(mode, space, info.camera);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path.string() + ": " + e.what());
  }
  Corpus c;
  c.fingerprint = kFnvOffset;
  c.task = info.task;
  c.camera = info.camera;
  c.image_height = with_images ? info.image_height : 0;
  c.image_width = with_images ? info.image_width : 0;
  std::vector<Eigen::VectorXd> states, actions;
  std::vector<torch::Tensor> frames;
  for (int i = 0; i < info.num_demos; ++i) {
    const data::Episode e = reader.episode(i, with_images);
    c.seeds.push_back(e.seed);
    const long begin = static_cast<long>(states.size());
    for (int t = 0; t < e.length(); ++t) {
      const std::span<const double> visible = e.visible.empty() ? std::span<const double>() : e.visible[t];
      states.push_back(observation::state_vector(mode, space, model, {e.qpos[t], e.object[t], {}, visible}));
      actions.push_back(spaces::encode(space, model, e.actions[t]));
      for (int j = 0; j < robot::kConfigDim; ++j) {
        mix(c.fingerprint, e.qpos[t][j]);
        mix(c.fingerprint, e.actions[t][j]);
      }
    }
    if (with_images) {
      frames.push_back(torch::from_blob(const_cast<std::uint8_t*>(e.rgb.data()),
                                        {e.length(), e.image_height, e.image_width, 3}, torch::kUInt8)
                           .clone());
    }
    c.episodes.emplace_back(begin, static_cast<long>(states.size()));
  }
  c.states.resize(static_cast<long>(states.size()), states[0].size());
  c.actions.resize(static_cast<long>(actions.size()), actions[0].size());
  for (size_t r = 0; r < states.size(); ++r) {
    c.states.row(static_cast<long>(r)) = states[r].transpose();
    c.actions.row(static_cast<long>(r)) = actions[r].transpose();
  }
  if (with_images) c.images = torch::cat(frames, 0);
  return c;
}

}  // namespace lookat::policy
