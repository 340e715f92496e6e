#include "data/dataset.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include "support/temp_dir.h"
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "expert/collect.h"

namespace lookat::data {
namespace {

namespace fs = std::filesystem;

using testing::TempDir;

Episode synthetic_episode(int length, std::uint64_t seed, bool images) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::uniform_real_distribution<double> u(-1, 1);
  Episode e;
  e.seed = seed;
  e.success = true;
  for (int t = 0; t < length; ++t) {
    robot::Config q, a;
    for (int i = 0; i < robot::kConfigDim; ++i) {
      q[i] = u(rng);
      a[i] = u(rng);
    }
    e.qpos.push_back(q);
    e.actions.push_back(a);
    e.object.push_back({u(rng), u(rng), u(rng)});
    if (images) e.visible.push_back({u(rng), u(rng), 0.5, 1.0});
  }
  if (images) {
    e.image_width = 8;
    e.image_height = 6;
    for (int i = 0; i < length * 8 * 6 * 3; ++i) e.rgb.push_back(static_cast<std::uint8_t>(rng()));
  }
  return e;
}

DatasetInfo info_for(const std::string& task) {
  DatasetInfo info;
  info.task = task;
  info.image_width = 8;
  info.image_height = 6;
  info.control_hz = 50;
  info.object_labels = {"a", "b", "c"};
  info.visible_labels = {"k.u", "k.v", "k.depth", "k.visible"};
  info.env_args = "{}";
  info.version = "test";
  return info;
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void expect_same(const Episode& a, const Episode& b) {
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.qpos, b.qpos);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.object, b.object);
  EXPECT_EQ(a.visible, b.visible);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.image_width, b.image_width);
  EXPECT_EQ(a.image_height, b.image_height);
  EXPECT_EQ(a.camera, b.camera);
  EXPECT_EQ(a.source, b.source);
}

TEST(Dataset, EpisodeAndDatasetRoundTrip) {
  TempDir dir;
  std::vector<fs::path> parts;
  std::vector<Episode> episodes;
  for (int i = 0; i < 3; ++i) {
    episodes.push_back(synthetic_episode(5 + i, 40 + i, true));
    parts.push_back(dir / ("part" + std::to_string(i) + ".h5"));
    write_episode_file(parts.back(), episodes.back());
    expect_same(read_episode_file(parts.back()), episodes.back());
  }
  merge_episode_files(dir / "set.h5", parts, info_for("pick_place"));
  const DatasetReader reader(dir / "set.h5");
  EXPECT_EQ(reader.info().task, "pick_place");
  EXPECT_EQ(reader.info().num_demos, 3);
  EXPECT_EQ(reader.info().total_steps, 5 + 6 + 7);
  EXPECT_EQ(reader.info().object_labels, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(reader.info().visible_labels, info_for("pick_place").visible_labels);
  for (int i = 0; i < 3; ++i) expect_same(reader.episode(i), episodes[i]);
  EXPECT_TRUE(reader.episode(1, false).rgb.empty());
  EXPECT_THROW(reader.episode(3), std::out_of_range);
  reader.check_finite();
  // Same content, same bytes.
  merge_episode_files(dir / "again.h5", parts, info_for("pick_place"));
  EXPECT_EQ(bytes_of(dir / "set.h5"), bytes_of(dir / "again.h5"));
}

TEST(Dataset, AFixedCamerasImagesLieUnderItsOwnName) {
  TempDir dir;
  Episode e = synthetic_episode(6, 7, true);
  e.camera = "static:top";
  write_episode_file(dir / "part.h5", e);
  DatasetInfo info = info_for("occluded_pick");
  info.camera = "static:top";
  merge_episode_files(dir / "set.h5", {dir / "part.h5"}, info);
  const DatasetReader reader(dir / "set.h5");
  EXPECT_EQ(reader.info().camera, "static:top");
  expect_same(reader.episode(0), e);
  EXPECT_EQ(image_field("static:top"), "obs/top_rgb");
  EXPECT_EQ(image_field("ego"), "obs/ego_rgb");
  // h5py users find it where robomimic looks: obs/<name>_rgb.
  const hid_t file = H5Fopen((dir / "set.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  EXPECT_GT(H5Lexists(file, "/data/demo_0/obs/top_rgb", H5P_DEFAULT), 0);
  EXPECT_LE(H5Lexists(file, "/data/demo_0/obs/ego_rgb", H5P_DEFAULT), 0);
  H5Fclose(file);
}

TEST(Dataset, AFormatOneFileStillReadsWithoutVisibleKeypoints) {
  TempDir dir;
  const fs::path part = dir / "part.h5";
  Episode e = synthetic_episode(4, 1, true);
  e.visible.clear();  // format 1 had no obs/visible
  write_episode_file(part, e);
  merge_episode_files(dir / "old.h5", {part}, info_for("pick_place"));
  {  // make it what lookat wrote before: format 1, no visible_labels
    const hid_t file = H5Fopen((dir / "old.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    const hid_t data = H5Gopen2(file, "data", H5P_DEFAULT);
    ASSERT_GE(H5Adelete(data, "visible_labels"), 0);
    const hid_t attr = H5Aopen(data, "format", H5P_DEFAULT);
    const hid_t type = H5Aget_type(attr);
    const char* old_format = kFormatWithoutVisible;
    ASSERT_GE(H5Awrite(attr, type, &old_format), 0);
    H5Tclose(type);
    H5Aclose(attr);
    H5Gclose(data);
    H5Fclose(file);
  }
  const DatasetReader reader(dir / "old.h5");
  EXPECT_TRUE(reader.info().visible_labels.empty());
  expect_same(reader.episode(0), e);
}

void expect_rejected(const fs::path& path, const std::string& message) {
  try {
    DatasetReader reader(path);
    FAIL() << path << " was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

TEST(Dataset, BadFilesAreRejectedWithAClearMessage) {
  TempDir dir;
  expect_rejected(dir / "missing.h5", "does not exist");
  std::ofstream(dir / "empty.h5").close();
  expect_rejected(dir / "empty.h5", "is empty");
  std::ofstream(dir / "text.h5") << "task,demos\npick_place,3\n";
  expect_rejected(dir / "text.h5", "not an HDF5 file");
  write_episode_file(dir / "foreign.h5", synthetic_episode(3, 1, false));
  expect_rejected(dir / "foreign.h5", "not a lookat dataset");
  // A dataset cut short, as by a crash while copying it.
  write_episode_file(dir / "part.h5", synthetic_episode(200, 2, true));
  merge_episode_files(dir / "full.h5", {dir / "part.h5"}, info_for("microwave"));
  const std::string bytes = bytes_of(dir / "full.h5");
  std::ofstream(dir / "cut.h5", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  try {
    DatasetReader reader(dir / "cut.h5");
    reader.episode(0);
    FAIL() << "a truncated file was read";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_TRUE(what.find("truncated") != std::string::npos || what.find("not an HDF5") != std::string::npos) << what;
  }
}

TEST(Dataset, NanIsFoundAndNamed) {
  TempDir dir;
  Episode e = synthetic_episode(4, 3, false);
  e.actions[2][5] = std::numeric_limits<double>::quiet_NaN();
  write_episode_file(dir / "part.h5", e);
  merge_episode_files(dir / "nan.h5", {dir / "part.h5"}, info_for("pick_place"));
  const DatasetReader reader(dir / "nan.h5");
  try {
    reader.check_finite();
    FAIL();
  } catch (const std::runtime_error& err) {
    EXPECT_NE(std::string(err.what()).find("demo_0"), std::string::npos) << err.what();
  }
}

TEST(Dataset, WritingIntoAMissingFolderFailsWithoutLeavingFiles) {
  TempDir dir;
  EXPECT_THROW(write_episode_file(dir / "no" / "part.h5", synthetic_episode(2, 1, false)), std::runtime_error);
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

expert::CollectOptions small_collection(const fs::path& out, int workers) {
  expert::CollectOptions o;
  o.model = &robot::default_model();
  o.task = "pick_place";
  o.episodes = 3;
  o.seed = 11;
  o.out = out;
  o.image_width = 24;
  o.image_height = 24;
  o.workers = workers;
  return o;
}

TEST(Collect, InterruptedThenResumedEqualsUninterruptedAndWorkersDoNotMatter) {
  TempDir dir;
  const auto quiet = [](const expert::CollectProgress&) {};
  const auto never = [] { return false; };
  expert::collect(small_collection(dir / "straight.h5", 1), quiet, never);

  // Stop after the first finished episode, as Ctrl-C would.
  int progress_calls = 0;
  const expert::CollectResult stopped = expert::collect(
      small_collection(dir / "resumed.h5", 1), [&](const expert::CollectProgress&) { ++progress_calls; },
      [&] { return progress_calls >= 2; });
  EXPECT_TRUE(stopped.interrupted);
  EXPECT_FALSE(fs::exists(dir / "resumed.h5"));
  EXPECT_TRUE(fs::exists(expert::parts_folder(dir / "resumed.h5")));
  // Continuing needs --resume; a different configuration is refused.
  EXPECT_THROW(expert::collect(small_collection(dir / "resumed.h5", 1), quiet, never), std::runtime_error);
  auto other = small_collection(dir / "resumed.h5", 1);
  other.resume = true;
  other.seed = 12;
  EXPECT_THROW(expert::collect(other, quiet, never), std::runtime_error);
  auto resume = small_collection(dir / "resumed.h5", 1);
  resume.resume = true;
  const expert::CollectResult finished = expert::collect(resume, quiet, never);
  EXPECT_FALSE(finished.interrupted);
  EXPECT_EQ(finished.kept, 3);
  EXPECT_FALSE(fs::exists(expert::parts_folder(dir / "resumed.h5")));
  EXPECT_EQ(bytes_of(dir / "straight.h5"), bytes_of(dir / "resumed.h5"));

  expert::collect(small_collection(dir / "two_workers.h5", 2), quiet, never);
  EXPECT_EQ(bytes_of(dir / "straight.h5"), bytes_of(dir / "two_workers.h5"));

  // An existing dataset is never overwritten without force.
  const std::string before = bytes_of(dir / "straight.h5");
  EXPECT_THROW(expert::collect(small_collection(dir / "straight.h5", 1), quiet, never), std::runtime_error);
  EXPECT_EQ(bytes_of(dir / "straight.h5"), before);

  const DatasetReader reader(dir / "straight.h5");
  EXPECT_EQ(reader.info().num_demos, 3);
  EXPECT_EQ(reader.info().image_width, 24);
  EXPECT_EQ(reader.episode(0).seed, 11u);
  EXPECT_TRUE(reader.episode(2).success);
}

TEST(Collect, BadOptionsAreRefused) {
  TempDir dir;
  const auto quiet = [](const expert::CollectProgress&) {};
  const auto never = [] { return false; };
  auto o = small_collection(dir / "x.h5", 1);
  o.episodes = 0;
  EXPECT_THROW(expert::collect(o, quiet, never), std::invalid_argument);
  o = small_collection(dir / "x.h5", 1);
  o.task = "juggle";
  EXPECT_THROW(expert::collect(o, quiet, never), std::invalid_argument);
  o = small_collection(dir / "nowhere" / "x.h5", 1);
  EXPECT_THROW(expert::collect(o, quiet, never), std::invalid_argument);
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

}  // namespace
}  // namespace lookat::data
