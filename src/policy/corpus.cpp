#include "policy/corpus.h"

#include <cstring>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "data/dataset.h"
#include "base/fnv1a.h"
#include "observation/observation.h"

namespace lookat::policy {
namespace {

void mix_episode(base::Fnv1a& hash, const data::Episode& e) {
  hash.mix_values(std::span<const std::uint64_t>(&e.seed, 1));
  for (const auto* rows : {&e.qpos, &e.actions}) {
    for (const robot::Config& c : *rows) hash.mix_values(std::span<const double>(c.data(), robot::kConfigDim));
  }
  for (const auto* rows : {&e.object, &e.visible}) {
    for (const std::vector<double>& row : *rows) hash.mix_values(std::span<const double>(row));
  }
  hash.mix_values(std::span<const std::uint8_t>(e.rgb));
}

std::string recorded_robot(const data::DatasetInfo& info) {
  const nlohmann::json args = nlohmann::json::parse(info.env_args, nullptr, /*allow_exceptions=*/false);
  if (!args.is_object() || !args.contains("env_kwargs") || !args["env_kwargs"].is_object()) return "";
  return args["env_kwargs"].value("robot_model_hash", "");
}

}  // namespace

Corpus load_corpus(const std::filesystem::path& path, const spaces::Space& space, ObsMode mode,
                   const robot::RobotModel& model, spaces::RotationFrame frame) {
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
  base::Fnv1a fingerprint;
  c.robot_model_hash = recorded_robot(info);
  c.task = info.task;
  c.camera = info.camera;
  c.image_height = with_images ? info.image_height : 0;
  c.image_width = with_images ? info.image_width : 0;
  std::vector<Eigen::VectorXd> states, actions;
  std::vector<torch::Tensor> frames;
  for (int i = 0; i < info.num_demos; ++i) {
    const data::Episode e = reader.episode(i, /*with_images=*/info.image_width > 0);  // the fingerprint covers them
    mix_episode(fingerprint, e);
    c.seeds.push_back(e.seed);
    const long begin = static_cast<long>(states.size());
    const size_t frame_bytes = static_cast<size_t>(e.image_height) * e.image_width * 3;
    torch::Tensor images = with_images ? torch::empty({e.length(), e.image_height, e.image_width, 3}, torch::kUInt8)
                                       : torch::Tensor();
    for (int t = 0; t < e.length(); ++t) {
      // Each recorded step through the observation contract, as a live world's in evaluation.
      const std::span<const double> visible = e.visible.empty() ? std::span<const double>() : e.visible[t];
      const std::span<const std::uint8_t> rgb =
          with_images ? std::span<const std::uint8_t>(e.rgb).subspan(t * frame_bytes, frame_bytes)
                      : std::span<const std::uint8_t>();
      const observation::Observation seen = observation::observe(mode, space, model, {e.qpos[t], e.object[t], rgb, visible}, frame);
      states.push_back(seen.state);
      if (with_images) std::memcpy(images[t].data_ptr<std::uint8_t>(), seen.rgb.data(), frame_bytes);
      actions.push_back(spaces::encode(space, model, e.actions[t], frame));
    }
    if (with_images) frames.push_back(std::move(images));
    c.episodes.emplace_back(begin, static_cast<long>(states.size()));
  }
  c.states.resize(static_cast<long>(states.size()), states[0].size());
  c.actions.resize(static_cast<long>(actions.size()), actions[0].size());
  for (size_t r = 0; r < states.size(); ++r) {
    c.states.row(static_cast<long>(r)) = states[r].transpose();
    c.actions.row(static_cast<long>(r)) = actions[r].transpose();
  }
  if (with_images) c.images = torch::cat(frames, 0);
  c.fingerprint = fingerprint.value();
  return c;
}

}  // namespace lookat::policy
