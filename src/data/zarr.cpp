#include "data/zarr.h"

#include <blosc.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "base/atomic_file.h"
#include "data/dataset.h"
#include "base/json_file.h"

namespace lookat::data {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// How a store marks itself as lookat's (the version of this layout).
constexpr int kLayoutVersion = 1;
constexpr int kBloscLevel = 5;
constexpr const char* kBloscCodec = "lz4";
constexpr long kRowsPerChunk = 4096;  // low-dimensional arrays; images take one frame a chunk

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out.flush()) throw std::runtime_error("cannot write " + path.string());
}

void write_group(const fs::path& dir, const json& attrs = nullptr) {
  fs::create_directories(dir);
  write_text(dir / ".zgroup", json{{"zarr_format", 2}}.dump(2));
  if (!attrs.is_null()) write_text(dir / ".zattrs", attrs.dump(2));
}

// A C-order array chunked along its first axis only, as a zarr array folder.
class ArrayWriter {
 public:
  ArrayWriter(fs::path dir, std::string dtype, size_t item_bytes, std::vector<long> shape, long chunk_rows)
      : dir_(std::move(dir)), item_bytes_(item_bytes), shape_(std::move(shape)), chunk_rows_(std::max(1L, chunk_rows)) {
    row_bytes_ = item_bytes_;
    for (size_t d = 1; d < shape_.size(); ++d) row_bytes_ *= static_cast<size_t>(shape_[d]);
    std::vector<long> chunks = shape_;
    chunks[0] = chunk_rows_;
    fs::create_directories(dir_);
    const json compressor = {{"id", "blosc"}, {"cname", kBloscCodec}, {"clevel", kBloscLevel},
                             {"shuffle", 1}, {"blocksize", 0}};
    write_text(dir_ / ".zarray", json{{"chunks", chunks},
                                      {"compressor", compressor},
                                      {"dtype", dtype},
                                      {"fill_value", 0},
                                      {"filters", nullptr},
                                      {"order", "C"},
                                      {"shape", shape_},
                                      {"zarr_format", 2}}
                                     .dump(2));
    chunk_.reserve(row_bytes_ * chunk_rows_);
  }
  /// Appends rows (their bytes, row after row).
  void append(const void* data, size_t rows) {
    const auto* bytes = static_cast<const std::uint8_t*>(data);
    for (size_t r = 0; r < rows; ++r) {
      chunk_.insert(chunk_.end(), bytes + r * row_bytes_, bytes + (r + 1) * row_bytes_);
      if (chunk_.size() == row_bytes_ * chunk_rows_) flush();
    }
  }
  /// Writes the last, partial chunk (zarr stores it whole, padded) and checks the row count.
  void finish() {
    if (!chunk_.empty()) {
      chunk_.resize(row_bytes_ * chunk_rows_, 0);
      flush();
    }
    if (rows_ != shape_[0]) {
      throw std::logic_error(dir_.string() + ": " + std::to_string(rows_) + " rows written of " + std::to_string(shape_[0]));
    }
  }

 private:
  void flush() {
    std::vector<std::uint8_t> packed(chunk_.size() + BLOSC_MAX_OVERHEAD);
    const int size = blosc_compress_ctx(kBloscLevel, BLOSC_SHUFFLE, item_bytes_, chunk_.size(), chunk_.data(),
                                        packed.data(), packed.size(), kBloscCodec, 0, 1);
    if (size <= 0) throw std::runtime_error("Blosc could not compress a chunk of " + dir_.string());
    std::string key = std::to_string(chunk_index_++);
    for (size_t d = 1; d < shape_.size(); ++d) key += ".0";
    write_text(dir_ / key, std::string(reinterpret_cast<const char*>(packed.data()), static_cast<size_t>(size)));
    rows_ = std::min(shape_[0], rows_ + chunk_rows_);
    chunk_.clear();
  }

  fs::path dir_;
  size_t item_bytes_, row_bytes_ = 0;
  std::vector<long> shape_;
  long chunk_rows_, chunk_index_ = 0, rows_ = 0;
  std::vector<std::uint8_t> chunk_;
};

template <class Row>
void append_rows(ArrayWriter& w, const std::vector<Row>& rows) {
  for (const auto& row : rows) w.append(row.data(), 1);
}

// An array of a store, read whole: its shape and its elements as bytes of `item_bytes` each.
struct ArrayData {
  std::vector<long> shape;
  std::string dtype;
  std::vector<std::uint8_t> bytes;
  long rows() const { return shape.empty() ? 0 : shape[0]; }
  size_t row_items() const {
    size_t n = 1;
    for (size_t d = 1; d < shape.size(); ++d) n *= static_cast<size_t>(shape[d]);
    return n;
  }
};

size_t item_bytes_of(const std::string& dtype, const std::string& where) {
  if (dtype == "<f8" || dtype == "<i8") return 8;
  if (dtype == "<f4") return 4;
  if (dtype == "|u1") return 1;
  throw std::runtime_error(where + " has dtype " + dtype + "; lookat reads <f8, <f4, <i8 and |u1");
}

ArrayData read_array(const fs::path& store, const std::string& name, const std::vector<std::string>& dtypes) {
  const fs::path dir = store / name;
  const std::string where = "zarr array " + (store / name).string();
  if (!fs::exists(dir / ".zarray")) throw std::runtime_error(store.string() + " has no array " + name);
  const json meta = base::read_json_file(dir / ".zarray", "write the store again with lookat convert");
  ArrayData a;
  try {
    a.shape = meta.at("shape").get<std::vector<long>>();
    a.dtype = meta.at("dtype").get<std::string>();
    const std::vector<long> chunks = meta.at("chunks").get<std::vector<long>>();
    if (meta.at("zarr_format") != 2 || meta.at("order") != "C" || !meta.at("filters").is_null()) {
      throw std::runtime_error(where + " is not a C-order zarr 2 array without filters");
    }
    if (std::find(dtypes.begin(), dtypes.end(), a.dtype) == dtypes.end()) {
      throw std::runtime_error(where + " has dtype " + a.dtype + ", not one of the expected");
    }
    if (a.shape.empty() || chunks.size() != a.shape.size() || chunks[0] < 1 ||
        !std::equal(chunks.begin() + 1, chunks.end(), a.shape.begin() + 1)) {
      throw std::runtime_error(where + " is chunked along other axes than the first; lookat reads rows of whole chunks");
    }
    const json& compressor = meta.at("compressor");
    if (!compressor.is_null() && compressor.at("id") != "blosc") {
      throw std::runtime_error(where + " is compressed with " + compressor.at("id").get<std::string>() +
                               "; lookat reads Blosc or uncompressed chunks");
    }
    const size_t item = item_bytes_of(a.dtype, where);
    const size_t row_bytes = item * a.row_items();
    const size_t chunk_bytes = row_bytes * static_cast<size_t>(chunks[0]);
    a.bytes.assign(row_bytes * static_cast<size_t>(a.rows()), 0);  // a missing chunk holds the fill value, 0
    std::vector<std::uint8_t> chunk(chunk_bytes);
    for (long c = 0, first = 0; first < a.rows(); ++c, first += chunks[0]) {
      std::string key = std::to_string(c);
      for (size_t d = 1; d < a.shape.size(); ++d) key += ".0";
      if (!fs::exists(dir / key)) continue;
      const std::string packed = base::read_text_file(dir / key);
      if (compressor.is_null()) {
        if (packed.size() != chunk_bytes) throw std::runtime_error(where + ": chunk " + key + " has the wrong size");
        std::memcpy(chunk.data(), packed.data(), chunk_bytes);
      } else if (blosc_decompress_ctx(packed.data(), chunk.data(), chunk_bytes, 1) != static_cast<int>(chunk_bytes)) {
        throw std::runtime_error(where + ": chunk " + key + " does not decompress to its size");
      }
      const size_t rows = static_cast<size_t>(std::min(chunks[0], a.rows() - first));
      std::memcpy(a.bytes.data() + static_cast<size_t>(first) * row_bytes, chunk.data(), rows * row_bytes);
    }
  } catch (const json::exception& e) {
    throw std::runtime_error(where + ": its .zarray lacks a field or has one of another type (" + e.what() + ")");
  }
  return a;
}

// Row t of a float array as doubles.
std::vector<double> row_of(const ArrayData& a, long t) {
  const size_t n = a.row_items();
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t k = static_cast<size_t>(t) * n + i;
    if (a.dtype == "<f8") {
      std::memcpy(&out[i], a.bytes.data() + 8 * k, 8);
    } else {
      float f;
      std::memcpy(&f, a.bytes.data() + 4 * k, 4);
      out[i] = f;
    }
  }
  return out;
}

}  // namespace

void write_zarr(const fs::path& dataset, const fs::path& out, const std::string& state_space, const StateOf& state_of,
                bool force) {
  base::refuse_to_overwrite(out, force, "replace it");
  const DatasetReader reader(dataset);
  const DatasetInfo& info = reader.info();
  // Low-dimensional arrays first (no images read), then the images frame by frame.
  std::vector<Episode> episodes;
  for (int i = 0; i < info.num_demos; ++i) episodes.push_back(reader.episode(i, /*images=*/false));
  long steps = 0;
  std::vector<long> ends;
  json seeds = json::array(), success = json::array(), source = json::array();
  for (const Episode& e : episodes) {
    ends.push_back(steps += e.length());
    seeds.push_back(e.seed);
    success.push_back(e.success);
    source.push_back(e.source);
  }
  const auto width = [](const auto& rows) { return rows.empty() ? 0L : static_cast<long>(rows.front().size()); };
  const long object_dim = episodes.empty() ? 0 : width(episodes.front().object);
  const long visible_dim = episodes.empty() ? 0 : width(episodes.front().visible);
  const bool images = info.image_width > 0 && info.image_height > 0;

  const fs::path partial = out.string() + ".partial";
  fs::remove_all(partial);
  write_group(partial, {{"lookat_zarr", kLayoutVersion},
                        {"task", info.task},
                        {"camera", info.camera},
                        {"control_hz", info.control_hz},
                        {"image_width", info.image_width},
                        {"image_height", info.image_height},
                        {"object_labels", info.object_labels},
                        {"visible_labels", info.visible_labels},
                        {"env_args", info.env_args},
                        {"lookat_version", info.version},
                        {"state_space", state_space},
                        {"seeds", seeds},
                        {"success", success},
                        {"source", source}});
  write_group(partial / "data");
  write_group(partial / "meta");
  {
    ArrayWriter w(partial / "meta" / "episode_ends", "<i8", 8, {static_cast<long>(ends.size())}, std::max<long>(1, ends.size()));
    w.append(ends.data(), ends.size());
    w.finish();
  }
  const long dof = robot::kConfigDim;
  ArrayWriter qpos(partial / "data" / "qpos", "<f8", 8, {steps, dof}, kRowsPerChunk);
  ArrayWriter action(partial / "data" / "action", "<f8", 8, {steps, dof}, kRowsPerChunk);
  ArrayWriter object(partial / "data" / "object", "<f8", 8, {steps, object_dim}, kRowsPerChunk);
  const long state_dim = episodes.empty() || episodes.front().qpos.empty()
                             ? 0
                             : static_cast<long>(state_of(episodes.front().qpos.front()).size());
  ArrayWriter state(partial / "data" / "state", "<f8", 8, {steps, state_dim}, kRowsPerChunk);
  for (const Episode& e : episodes) {
    append_rows(qpos, e.qpos);
    append_rows(action, e.actions);
    append_rows(object, e.object);
    for (const robot::Config& c : e.qpos) state.append(state_of(c).data(), 1);
  }
  qpos.finish();
  action.finish();
  object.finish();
  state.finish();
  if (visible_dim > 0) {
    ArrayWriter visible(partial / "data" / "visible", "<f8", 8, {steps, visible_dim}, kRowsPerChunk);
    for (const Episode& e : episodes) append_rows(visible, e.visible);
    visible.finish();
  }
  if (images) {
    ArrayWriter img(partial / "data" / "img", "|u1", 1, {steps, info.image_height, info.image_width, 3}, 1);
    for (int i = 0; i < info.num_demos; ++i) {
      const Episode e = reader.episode(i, /*images=*/true);
      img.append(e.rgb.data(), static_cast<size_t>(e.length()));
    }
    img.finish();
  }
  // Replace an old store only once the new one is whole.
  const fs::path old = out.string() + ".old";
  fs::remove_all(old);
  if (fs::exists(out)) fs::rename(out, old);
  fs::rename(partial, out);
  fs::remove_all(old);
}

void read_zarr(const fs::path& store, const fs::path& out, bool force) {
  base::refuse_to_overwrite(out, force, "replace it");
  if (!fs::exists(store / ".zattrs")) {
    throw std::runtime_error(store.string() + " is not a zarr store of lookat convert (it has no .zattrs)");
  }
  const json attrs = base::read_json_file(store / ".zattrs", "write the store again with lookat convert");
  if (!attrs.contains("lookat_zarr")) {
    throw std::runtime_error(store.string() + " is not a store of lookat convert (its .zattrs has no lookat_zarr)");
  }
  if (attrs.at("lookat_zarr") != kLayoutVersion) {
    throw std::runtime_error(store.string() + " has layout " + attrs.at("lookat_zarr").dump() + "; this lookat reads " +
                             std::to_string(kLayoutVersion));
  }
  DatasetInfo info;
  std::vector<std::uint64_t> seeds;
  std::vector<bool> success;
  std::vector<std::string> source;
  try {
    info.task = attrs.at("task");
    info.camera = attrs.at("camera");
    info.control_hz = attrs.at("control_hz");
    info.image_width = attrs.at("image_width");
    info.image_height = attrs.at("image_height");
    info.object_labels = attrs.at("object_labels").get<std::vector<std::string>>();
    info.visible_labels = attrs.at("visible_labels").get<std::vector<std::string>>();
    info.env_args = attrs.at("env_args");
    info.version = attrs.at("lookat_version");
    seeds = attrs.at("seeds").get<std::vector<std::uint64_t>>();
    success = attrs.at("success").get<std::vector<bool>>();
    source = attrs.at("source").get<std::vector<std::string>>();
  } catch (const json::exception& e) {
    throw std::runtime_error((store / ".zattrs").string() + " lacks an attribute or has one of another type (" +
                             e.what() + ")");
  }
  const ArrayData ends = read_array(store, "meta/episode_ends", {"<i8"});
  const long episodes = ends.rows();
  if (seeds.size() != static_cast<size_t>(episodes) || success.size() != seeds.size() || source.size() != seeds.size()) {
    throw std::runtime_error(store.string() + ": seeds, success and source must have one entry per episode (" +
                             std::to_string(episodes) + ")");
  }
  std::vector<long> end(static_cast<size_t>(episodes));
  std::memcpy(end.data(), ends.bytes.data(), end.size() * sizeof(long));
  const std::vector<std::string> floats{"<f8", "<f4"};
  const ArrayData qpos = read_array(store, "data/qpos", floats);
  const ArrayData action = read_array(store, "data/action", floats);
  const ArrayData object = read_array(store, "data/object", floats);
  const bool has_visible = fs::exists(store / "data" / "visible" / ".zarray");
  const ArrayData visible = has_visible ? read_array(store, "data/visible", floats) : ArrayData{};
  const bool images = info.image_width > 0 && info.image_height > 0;
  const ArrayData img = images ? read_array(store, "data/img", {"|u1"}) : ArrayData{};
  const long steps = episodes ? end.back() : 0;
  const auto check_rows = [&](const ArrayData& a, const std::string& name, std::vector<long> rest) {
    std::vector<long> expected{steps};
    expected.insert(expected.end(), rest.begin(), rest.end());
    if (a.shape != expected) {
      throw std::runtime_error(store.string() + ": " + name + " has shape " + json(a.shape).dump() + ", not " +
                               json(expected).dump() + " (episode_ends and the attributes)");
    }
  };
  check_rows(qpos, "data/qpos", {robot::kConfigDim});
  check_rows(action, "data/action", {robot::kConfigDim});
  check_rows(object, "data/object", {static_cast<long>(info.object_labels.size())});
  if (has_visible) check_rows(visible, "data/visible", {static_cast<long>(info.visible_labels.size())});
  if (images) check_rows(img, "data/img", {info.image_height, info.image_width, 3});

  const fs::path parts = out.string() + ".zarr-parts";
  fs::remove_all(parts);
  fs::create_directories(parts);
  std::vector<fs::path> files;
  const size_t frame_bytes = static_cast<size_t>(info.image_width) * info.image_height * 3;
  for (long i = 0, first = 0; i < episodes; first = end[static_cast<size_t>(i)], ++i) {
    const long last = end[static_cast<size_t>(i)];
    if (last < first || last > steps) throw std::runtime_error(store.string() + ": meta/episode_ends is not increasing");
    Episode e;
    e.seed = seeds[static_cast<size_t>(i)];
    e.success = success[static_cast<size_t>(i)];
    e.source = source[static_cast<size_t>(i)];
    e.camera = info.camera;
    e.image_width = info.image_width;
    e.image_height = info.image_height;
    for (long t = first; t < last; ++t) {
      const std::vector<double> q = row_of(qpos, t), a = row_of(action, t);
      e.qpos.push_back(Eigen::Map<const robot::Config>(q.data()));
      e.actions.push_back(Eigen::Map<const robot::Config>(a.data()));
      e.object.push_back(row_of(object, t));
      if (has_visible) e.visible.push_back(row_of(visible, t));
    }
    if (images) {
      e.rgb.assign(img.bytes.begin() + static_cast<long>(frame_bytes) * first,
                   img.bytes.begin() + static_cast<long>(frame_bytes) * last);
    }
    files.push_back(parts / ("demo_" + std::to_string(i) + ".h5"));
    write_episode_file(files.back(), e);
  }
  merge_episode_files(out, files, info);
  fs::remove_all(parts);
}

}  // namespace lookat::data
