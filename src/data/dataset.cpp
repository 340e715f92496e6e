#include "data/dataset.h"

#include "base/atomic_file.h"

#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace lookat::data {
namespace fs = std::filesystem;
namespace {

// RAII for HDF5 identifiers.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
    return *this;
  }
  ~Handle() { reset(); }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }
  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// HDF5 prints its own error stack otherwise; the library is thread-safe, and
// the setting is per thread (collect writes from worker threads).
void silence_this_thread() {
  thread_local const bool silenced = (H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr), true);
  (void)silenced;
}

Handle check(hid_t id, herr_t (*close)(hid_t), const std::string& what) {
  if (id < 0) throw std::runtime_error(what);
  return Handle(id, close);
}

void check(herr_t status, const std::string& what) {
  if (status < 0) throw std::runtime_error(what);
}

// Creation properties without timestamps, so equal content gives equal bytes.
Handle timeless(hid_t cls) {
  Handle p = check(H5Pcreate(cls), H5Pclose, "HDF5: cannot create a property list");
  H5Pset_obj_track_times(p.get(), false);
  return p;
}

Handle make_group(hid_t loc, const std::string& name) {
  Handle gcpl = timeless(H5P_GROUP_CREATE);
  return check(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose,
               "HDF5: cannot create group " + name);
}

void write_doubles(hid_t loc, const std::string& name, hsize_t rows, hsize_t cols, const double* values) {
  const hsize_t dims[2] = {rows, cols};
  Handle space = check(H5Screate_simple(2, dims, nullptr), H5Sclose, "HDF5: dataspace");
  Handle dcpl = timeless(H5P_DATASET_CREATE);
  Handle set = check(H5Dcreate2(loc, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                     H5Dclose, "HDF5: cannot create " + name);
  if (rows * cols > 0) {
    check(H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values), "HDF5: cannot write " + name);
  }
}

void write_array(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type, const std::vector<hsize_t>& dims,
                 const void* values) {
  Handle space = check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose, "HDF5: dataspace");
  Handle dcpl = timeless(H5P_DATASET_CREATE);
  Handle set = check(H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                     H5Dclose, "HDF5: cannot create " + name);
  check(H5Dwrite(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values), "HDF5: cannot write " + name);
}

void write_images(hid_t loc, const std::string& name, hsize_t frames, hsize_t height, hsize_t width,
                  const std::uint8_t* rgb) {
  const hsize_t dims[4] = {frames, height, width, 3};
  const hsize_t chunk[4] = {1, height, width, 3};
  Handle space = check(H5Screate_simple(4, dims, nullptr), H5Sclose, "HDF5: dataspace");
  Handle dcpl = timeless(H5P_DATASET_CREATE);
  if (frames > 0) {
    H5Pset_chunk(dcpl.get(), 4, chunk);
    H5Pset_deflate(dcpl.get(), 4);
  }
  Handle set = check(H5Dcreate2(loc, name.c_str(), H5T_STD_U8LE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                     H5Dclose, "HDF5: cannot create " + name);
  if (frames > 0) {
    check(H5Dwrite(set.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, rgb), "HDF5: cannot write " + name);
  }
}

void write_attr(hid_t loc, const char* name, hid_t file_type, hid_t mem_type, const void* value) {
  Handle space = check(H5Screate(H5S_SCALAR), H5Sclose, "HDF5: dataspace");
  Handle attr = check(H5Acreate2(loc, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                      std::string("HDF5: cannot create attribute ") + name);
  check(H5Awrite(attr.get(), mem_type, value), std::string("HDF5: cannot write attribute ") + name);
}

void write_attr(hid_t loc, const char* name, long long value) {
  write_attr(loc, name, H5T_STD_I64LE, H5T_NATIVE_LLONG, &value);
}
void write_attr(hid_t loc, const char* name, unsigned long long value) {
  write_attr(loc, name, H5T_STD_U64LE, H5T_NATIVE_ULLONG, &value);
}
void write_attr(hid_t loc, const char* name, double value) {
  write_attr(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}
void write_attr(hid_t loc, const char* name, const std::string& value) {
  Handle type = check(H5Tcopy(H5T_C_S1), H5Tclose, "HDF5: string type");
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  const char* text = value.c_str();
  write_attr(loc, name, type.get(), type.get(), &text);
}

bool has_attr(hid_t loc, const char* name) { return H5Aexists(loc, name) > 0; }

double read_number_attr(hid_t loc, const char* name, const std::string& where) {
  if (!has_attr(loc, name)) throw std::runtime_error(where + " has no attribute '" + name + "'");
  Handle attr = check(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose, where + ": cannot open attribute " + name);
  double value = 0;
  check(H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &value), where + ": cannot read attribute " + name);
  return value;
}

std::string read_string_attr(hid_t loc, const char* name, const std::string& where) {
  if (!has_attr(loc, name)) throw std::runtime_error(where + " has no attribute '" + name + "'");
  Handle attr = check(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose, where + ": cannot open attribute " + name);
  Handle type = check(H5Aget_type(attr.get()), H5Tclose, where + ": attribute type");
  if (H5Tget_class(type.get()) != H5T_STRING || !H5Tis_variable_str(type.get())) {
    throw std::runtime_error(where + ": attribute '" + name + "' is not a string");
  }
  char* text = nullptr;
  check(H5Aread(attr.get(), type.get(), &text), where + ": cannot read attribute " + name);
  std::string value = text ? text : "";
  H5free_memory(text);
  return value;
}

// Reads a dataset of the expected rank; returns its dims.
std::vector<hsize_t> read_dataset(hid_t loc, const std::string& name, hid_t mem_type, std::vector<std::uint8_t>& bytes,
                                  size_t element_size, int rank, const std::string& where) {
  if (H5Lexists(loc, name.c_str(), H5P_DEFAULT) <= 0) throw std::runtime_error(where + " has no " + name);
  Handle set = check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose, where + ": cannot open " + name);
  Handle space = check(H5Dget_space(set.get()), H5Sclose, where + ": cannot read the shape of " + name);
  if (H5Sget_simple_extent_ndims(space.get()) != rank) {
    throw std::runtime_error(where + "/" + name + " has rank " +
                             std::to_string(H5Sget_simple_extent_ndims(space.get())) + ", expected " +
                             std::to_string(rank));
  }
  std::vector<hsize_t> dims(rank);
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  size_t count = 1;
  for (hsize_t d : dims) count *= d;
  bytes.resize(count * element_size);
  if (count > 0) {
    check(H5Dread(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()),
          where + ": cannot read " + name + " (the file is damaged or truncated)");
  }
  return dims;
}

std::vector<robot::Config> read_configs(hid_t loc, const std::string& name, const std::string& where) {
  std::vector<std::uint8_t> bytes;
  const auto dims = read_dataset(loc, name, H5T_NATIVE_DOUBLE, bytes, sizeof(double), 2, where);
  if (dims[1] != robot::kConfigDim) {
    throw std::runtime_error(where + "/" + name + " has " + std::to_string(dims[1]) + " columns, expected 17");
  }
  std::vector<robot::Config> out(dims[0]);
  const auto* v = reinterpret_cast<const double*>(bytes.data());
  for (size_t t = 0; t < dims[0]; ++t) out[t] = Eigen::Map<const robot::Config>(v + t * robot::kConfigDim);
  return out;
}

std::vector<std::vector<double>> read_rows(hid_t loc, const std::string& name, const std::string& where) {
  std::vector<std::uint8_t> bytes;
  const auto dims = read_dataset(loc, name, H5T_NATIVE_DOUBLE, bytes, sizeof(double), 2, where);
  const auto* v = reinterpret_cast<const double*>(bytes.data());
  std::vector<std::vector<double>> rows;
  for (size_t t = 0; t < dims[0]; ++t) rows.emplace_back(v + t * dims[1], v + (t + 1) * dims[1]);
  return rows;
}

void write_rows(hid_t loc, const std::string& name, const std::vector<std::vector<double>>& rows) {
  const hsize_t k = rows.empty() ? 0 : rows[0].size();
  std::vector<double> values;
  for (const auto& row : rows) {
    if (row.size() != k) throw std::invalid_argument("the rows of " + name + " differ in length");
    values.insert(values.end(), row.begin(), row.end());
  }
  write_doubles(loc, name, rows.size(), k, values.data());
}

PredictedChunks read_chunks(hid_t demo, const std::string& where, int length) {
  Handle group = check(H5Gopen2(demo, "policy", H5P_DEFAULT), H5Gclose, where + ": cannot open it");
  PredictedChunks c;
  c.space = read_string_attr(group.get(), "space", where);
  std::vector<std::uint8_t> bytes;
  const auto n = read_dataset(group.get(), "chunk_step", H5T_NATIVE_LLONG, bytes, sizeof(long long), 1, where)[0];
  c.steps.resize(n);
  std::memcpy(c.steps.data(), bytes.data(), n * sizeof(long long));
  const auto dims = read_dataset(group.get(), "chunk", H5T_NATIVE_DOUBLE, bytes, sizeof(double), 3, where);
  if (dims[0] != n) throw std::runtime_error(where + ": chunk and chunk_step differ in length");
  for (long long step : c.steps) {
    if (step < 0 || step >= length) throw std::runtime_error(where + "/chunk_step holds a step outside the episode");
  }
  c.horizon = static_cast<int>(dims[1]);
  c.dim = static_cast<int>(dims[2]);
  c.actions.resize(bytes.size() / sizeof(double));
  std::memcpy(c.actions.data(), bytes.data(), bytes.size());
  return c;
}

Episode read_demo(hid_t demo, const std::string& where, bool images) {
  Episode e;
  e.seed = static_cast<std::uint64_t>(read_number_attr(demo, "seed", where));
  e.success = read_number_attr(demo, "success", where) != 0;
  e.qpos = read_configs(demo, "obs/qpos", where);
  e.actions = read_configs(demo, "actions", where);
  e.object = read_rows(demo, "obs/object", where);
  if (e.actions.size() != e.qpos.size() || e.object.size() != e.qpos.size()) {
    throw std::runtime_error(where + ": qpos, actions and object have different lengths");
  }
  if (H5Lexists(demo, "obs/visible", H5P_DEFAULT) > 0) {
    e.visible = read_rows(demo, "obs/visible", where);
    if (e.visible.size() != e.qpos.size()) throw std::runtime_error(where + ": obs/visible has the wrong length");
  }
  if (H5Lexists(demo, "policy", H5P_DEFAULT) > 0) e.chunks = read_chunks(demo, where + "/policy", e.length());
  if (has_attr(demo, "camera")) e.camera = read_string_attr(demo, "camera", where);
  if (has_attr(demo, "source")) e.source = read_string_attr(demo, "source", where);
  const std::string field = image_field(e.camera);
  if (H5Lexists(demo, field.c_str(), H5P_DEFAULT) > 0) {
    if (images) {
      const auto d = read_dataset(demo, field, H5T_NATIVE_UINT8, e.rgb, 1, 4, where);
      if (d[0] != e.qpos.size() || d[3] != 3) throw std::runtime_error(where + "/" + field + " has the wrong shape");
      e.image_height = static_cast<int>(d[1]);
      e.image_width = static_cast<int>(d[2]);
    }
  }
  return e;
}

void write_demo(hid_t parent, const std::string& name, const Episode& e) {
  Handle demo = make_group(parent, name);
  Handle obs = make_group(demo.get(), "obs");
  const hsize_t T = e.qpos.size();
  std::vector<double> buffer(T * robot::kConfigDim);
  const auto flat = [&](const std::vector<robot::Config>& rows) {
    for (size_t t = 0; t < rows.size(); ++t) {
      Eigen::Map<robot::Config>(buffer.data() + t * robot::kConfigDim) = rows[t];
    }
    return buffer.data();
  };
  write_doubles(obs.get(), "qpos", T, robot::kConfigDim, flat(e.qpos));
  write_doubles(demo.get(), "actions", T, robot::kConfigDim, flat(e.actions));
  write_rows(obs.get(), "object", e.object);
  if (!e.visible.empty()) {
    if (e.visible.size() != T) throw std::invalid_argument("episode visible rows do not match its length");
    write_rows(obs.get(), "visible", e.visible);
  }
  if (e.image_width > 0) {
    if (e.rgb.size() != T * e.image_width * e.image_height * 3) {
      throw std::invalid_argument("episode images do not match its length and image size");
    }
    write_images(obs.get(), image_field(e.camera).substr(4), T, e.image_height, e.image_width, e.rgb.data());
  }
  if (!e.chunks.empty()) {
    const PredictedChunks& c = e.chunks;
    const hsize_t n = c.steps.size();
    if (c.actions.size() != n * c.horizon * c.dim) throw std::invalid_argument("predicted chunks of the wrong size");
    Handle policy = make_group(demo.get(), "policy");
    write_attr(policy.get(), "space", c.space);
    write_array(policy.get(), "chunk_step", H5T_STD_I64LE, H5T_NATIVE_LLONG, {n}, c.steps.data());
    write_array(policy.get(), "chunk", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                {n, static_cast<hsize_t>(c.horizon), static_cast<hsize_t>(c.dim)}, c.actions.data());
  }
  write_attr(demo.get(), "camera", e.camera);
  write_attr(demo.get(), "source", e.source);
  write_attr(demo.get(), "seed", static_cast<unsigned long long>(e.seed));
  write_attr(demo.get(), "num_samples", static_cast<long long>(T));
  write_attr(demo.get(), "success", static_cast<long long>(e.success ? 1 : 0));
}

// Files are built in memory (HDF5's core driver) and written by
// write_file_atomically: a full disk or a kill never leaves a partial file
// under the final name, and HDF5 never holds a file it failed to write (its
// exit handler crashed on one: HDF5 1.10.8).
Handle create_file(const fs::path& path) {
  silence_this_thread();
  Handle access = check(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "HDF5: cannot create a property list");
  check(H5Pset_fapl_core(access.get(), 4 << 20, /*backing_store=*/false), "HDF5: cannot use the core driver");
  return check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get()), H5Fclose,
               "cannot create " + path.string() + " in memory");
}

void finish_file(Handle& file, const fs::path& path) {
  check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "HDF5: cannot finish " + path.string());
  const ssize_t size = H5Fget_file_image(file.get(), nullptr, 0);
  if (size < 0) throw std::runtime_error("HDF5: cannot get the image of " + path.string());
  std::string image(static_cast<size_t>(size), '\0');
  if (H5Fget_file_image(file.get(), image.data(), image.size()) != size) {
    throw std::runtime_error("HDF5: cannot get the image of " + path.string());
  }
  file.reset();
  base::write_file_atomically(path, image, /*force=*/true);
}

// Opens an HDF5 file for reading, or says clearly why it cannot be.
Handle open_for_reading(const fs::path& path) {
  silence_this_thread();
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::runtime_error(path.string() + " does not exist");
  if (fs::is_directory(path, ec)) throw std::runtime_error(path.string() + " is a folder, not a dataset file");
  if (fs::file_size(path, ec) == 0) throw std::runtime_error(path.string() + " is empty");
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    throw std::runtime_error(path.string() + " is not an HDF5 file (another format, or damaged)");
  }
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw std::runtime_error(path.string() + " is truncated or damaged: HDF5 cannot open it");
  return Handle(id, H5Fclose);
}

std::string json_list(const std::vector<std::string>& items) {
  std::string out = "[";
  for (size_t i = 0; i < items.size(); ++i) out += (i ? ",\"" : "\"") + items[i] + "\"";
  return out + "]";
}

std::vector<std::string> parse_json_list(const std::string& text) {
  // The labels are plain identifiers written by json_list above.
  std::vector<std::string> out;
  size_t i = 0;
  while ((i = text.find('"', i)) != std::string::npos) {
    const size_t end = text.find('"', i + 1);
    if (end == std::string::npos) break;
    out.push_back(text.substr(i + 1, end - i - 1));
    i = end + 1;
  }
  return out;
}

}  // namespace

std::string camera_file_name(const std::string& camera) {
  constexpr std::string_view kStatic = "static:";
  return camera.starts_with(kStatic) ? camera.substr(kStatic.size()) : camera;
}

std::string image_field(const std::string& camera) { return "obs/" + camera_file_name(camera) + "_rgb"; }

void write_episode_file(const fs::path& path, const Episode& episode) {
  Handle file = create_file(path);
  write_demo(file.get(), "demo", episode);
  finish_file(file, path);
}

Episode read_episode_file(const fs::path& path) {
  Handle file = open_for_reading(path);
  if (H5Lexists(file.get(), "demo", H5P_DEFAULT) <= 0) throw std::runtime_error(path.string() + " has no demo");
  Handle demo = check(H5Gopen2(file.get(), "demo", H5P_DEFAULT), H5Gclose, path.string() + ": cannot open demo");
  return read_demo(demo.get(), path.string(), true);
}

void merge_episode_files(const fs::path& out, const std::vector<fs::path>& parts, DatasetInfo info) {
  Handle file = create_file(out);
  {
    Handle data = make_group(file.get(), "data");
    long total = 0;
    for (size_t i = 0; i < parts.size(); ++i) {
      Handle part = open_for_reading(parts[i]);
      const std::string name = "demo_" + std::to_string(i);
      // Copies the stored chunks as they are: no image is decoded again.
      check(H5Ocopy(part.get(), "demo", data.get(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
            "cannot copy " + parts[i].string() + " into " + out.string());
      Handle demo = check(H5Gopen2(data.get(), name.c_str(), H5P_DEFAULT), H5Gclose, "cannot open " + name);
      total += static_cast<long>(read_number_attr(demo.get(), "num_samples", name));
    }
    info.num_demos = static_cast<int>(parts.size());
    info.total_steps = total;
    write_attr(data.get(), "format", std::string(kFormat));
    write_attr(data.get(), "task", info.task);
    write_attr(data.get(), "num_demos", static_cast<long long>(info.num_demos));
    write_attr(data.get(), "total", static_cast<long long>(info.total_steps));
    write_attr(data.get(), "image_width", static_cast<long long>(info.image_width));
    write_attr(data.get(), "image_height", static_cast<long long>(info.image_height));
    write_attr(data.get(), "camera", info.camera);
    write_attr(data.get(), "control_hz", info.control_hz);
    write_attr(data.get(), "object_labels", json_list(info.object_labels));
    write_attr(data.get(), "visible_labels", json_list(info.visible_labels));
    write_attr(data.get(), "env_args", info.env_args);
    write_attr(data.get(), "lookat_version", info.version);
  }
  finish_file(file, out);
}

struct DatasetReader::File {
  Handle file;
  Handle data;
};

DatasetReader::DatasetReader(const fs::path& path) : path_(path), file_(std::make_unique<File>()) {
  file_->file = open_for_reading(path);
  const std::string foreign =
      path.string() + " is an HDF5 file but not a lookat dataset (no /data@format); make one with 'lookat collect'";
  if (H5Lexists(file_->file.get(), "data", H5P_DEFAULT) <= 0) throw std::runtime_error(foreign);
  file_->data = check(H5Gopen2(file_->file.get(), "data", H5P_DEFAULT), H5Gclose, foreign);
  const hid_t data = file_->data.get();
  if (!has_attr(data, "format")) throw std::runtime_error(foreign);
  const std::string format = read_string_attr(data, "format", path.string());
  if (format != kFormat && format != kFormatWithoutVisible) {
    throw std::runtime_error(path.string() + " has format '" + format + "'; this lookat reads '" + kFormat +
                             "' and '" + kFormatWithoutVisible + "'");
  }
  const std::string where = path.string() + ":/data";
  info_.task = read_string_attr(data, "task", where);
  info_.num_demos = static_cast<int>(read_number_attr(data, "num_demos", where));
  info_.total_steps = static_cast<long>(read_number_attr(data, "total", where));
  info_.image_width = static_cast<int>(read_number_attr(data, "image_width", where));
  info_.image_height = static_cast<int>(read_number_attr(data, "image_height", where));
  if (has_attr(data, "camera")) info_.camera = read_string_attr(data, "camera", where);
  info_.control_hz = read_number_attr(data, "control_hz", where);
  info_.object_labels = parse_json_list(read_string_attr(data, "object_labels", where));
  if (format == kFormat) info_.visible_labels = parse_json_list(read_string_attr(data, "visible_labels", where));
  info_.env_args = read_string_attr(data, "env_args", where);
  info_.version = read_string_attr(data, "lookat_version", where);
  for (int i = 0; i < info_.num_demos; ++i) {
    if (H5Lexists(data, ("demo_" + std::to_string(i)).c_str(), H5P_DEFAULT) <= 0) {
      throw std::runtime_error(path.string() + " says it has " + std::to_string(info_.num_demos) +
                               " demos but demo_" + std::to_string(i) + " is missing");
    }
  }
}

DatasetReader::~DatasetReader() = default;
DatasetReader::DatasetReader(DatasetReader&&) noexcept = default;

Episode DatasetReader::episode(int i, bool images) const {
  if (i < 0 || i >= info_.num_demos) {
    throw std::out_of_range("demo " + std::to_string(i) + " is not in " + path_.string() + " (it has demos 0.." +
                            std::to_string(info_.num_demos - 1) + ")");
  }
  const std::string name = "demo_" + std::to_string(i);
  Handle demo = check(H5Gopen2(file_->data.get(), name.c_str(), H5P_DEFAULT), H5Gclose,
                      path_.string() + ": cannot open " + name);
  return read_demo(demo.get(), path_.string() + ":/data/" + name, images);
}

void DatasetReader::check_finite() const {
  for (int i = 0; i < info_.num_demos; ++i) {
    const Episode e = episode(i, false);
    const auto bad = [](const std::vector<robot::Config>& rows) {
      for (const auto& r : rows) {
        if (!r.allFinite()) return true;
      }
      return false;
    };
    bool bad_object = false;
    for (const auto* rows : {&e.object, &e.visible}) {
      for (const auto& row : *rows) {
        for (double v : row) bad_object |= !std::isfinite(v);
      }
    }
    if (bad(e.qpos) || bad(e.actions) || bad_object) {
      throw std::runtime_error(path_.string() + ": demo_" + std::to_string(i) +
                               " holds NaN or infinite numbers; recollect it");
    }
  }
}

}  // namespace lookat::data
