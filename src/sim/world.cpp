#include "sim/world.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>

#include <Eigen/Dense>

#include "robot/mjcf.h"
#include "sim/gl_context.h"
#include "sim/task.h"
#include "sim/visibility.h"
#include "sim/world_internals.h"

namespace lookat::sim {
namespace {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

std::unique_ptr<Task> make_task(const std::string& name) {
  if (name == "pick_place") return make_pick_place();
  if (name == "microwave") return make_microwave();
  if (name == "occluded_pick") return make_occluded_pick();
  std::string names;
  for (const auto& n : task_names()) names += (names.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown task '" + name + "'; choose one of " + names);
}

mjModel* compile(const std::string& xml) {
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  mj_makeEmptyFileVFS(&vfs, "scene.xml", static_cast<int>(xml.size()));
  std::memcpy(vfs.filedata[mj_findFileVFS(&vfs, "scene.xml")], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML("scene.xml", &vfs, error, sizeof error);
  mj_deleteVFS(&vfs);
  if (!m) throw std::runtime_error(std::string("MuJoCo could not load the scene: ") + error);
  return m;
}

// MuJoCo's visualisation state and GPU context for one world. Every GL call
// holds lock_gl() (sim/gl_context.h).
class Renderer {
 public:
  Renderer(const mjModel* m, bool shadows) {
    const auto lock = lock_gl();
    gl_ = GlContext::create();
    mjv_defaultScene(&scene_);
    mjv_defaultOption(&option_);
    mjv_defaultCamera(&camera_);
    mjr_defaultContext(&context_);
    mjv_makeScene(m, &scene_, 2000);
    mjr_makeContext(m, &context_, mjFONTSCALE_100);
    mjr_setBuffer(mjFB_OFFSCREEN, &context_);
    if (context_.currentBuffer != mjFB_OFFSCREEN) {
      const std::string backend(gl_->backend());
      mjr_freeContext(&context_);
      mjv_freeScene(&scene_);
      gl_.reset();  // here, holding the lock
      throw std::runtime_error("OpenGL (" + backend + ") has no offscreen framebuffer");
    }
    scene_.flags[mjRND_SHADOW] = shadows ? 1 : 0;
    gl_->release();  // current on no thread until a frame is drawn, on whichever thread draws it
    // Effects the scene does not use; each costs a pass on a software rasteriser.
    scene_.flags[mjRND_SKYBOX] = 0;
    scene_.flags[mjRND_HAZE] = 0;
    scene_.flags[mjRND_REFLECTION] = 0;
  }
  ~Renderer() {
    const auto lock = lock_gl();
    // A context still current on another thread cannot be made current here
    // (EGL refuses); its GL objects then go with the context, and a
    // destructor must not throw.
    bool current = true;
    try {
      gl_->make_current();
    } catch (const std::exception&) {
      current = false;
    }
    if (current) mjr_freeContext(&context_);
    mjv_freeScene(&scene_);
    gl_.reset();
  }
  Image render(const mjModel* m, mjData* d, int camera_id, int width, int height) {
    update_scene(m, d, camera_id, width, height);
    flipped_.resize(static_cast<size_t>(width) * height * 3);
    draw_and_read(width, height, nullptr);
    return Image::from_gl_rows(flipped_.data(), width, height);
  }
  /// Which geom each pixel shows, and its depth, through a fixed camera;
  /// with `only`, as if the scene held nothing but those geoms.
  SegmentedView segment(const mjModel* m, mjData* d, int camera_id, int width, int height,
                        const std::vector<int>* only = nullptr) {
    const size_t pixels = static_cast<size_t>(width) * height;
    update_scene(m, d, camera_id, width, height, only);
    flipped_.resize(pixels * 3);
    depth_.resize(pixels);
    scene_.flags[mjRND_SEGMENT] = scene_.flags[mjRND_IDCOLOR] = 1;  // colour = segid + 1, 0 for none
    draw_and_read(width, height, depth_.data());
    scene_.flags[mjRND_SEGMENT] = scene_.flags[mjRND_IDCOLOR] = 0;
    std::vector<int> geom_of_segment(static_cast<size_t>(scene_.maxgeom) + 1, -1);
    for (int i = 0; i < scene_.ngeom; ++i) {
      const mjvGeom& g = scene_.geoms[i];
      if (g.segid >= 0 && g.segid < scene_.maxgeom && g.objtype == mjOBJ_GEOM) geom_of_segment[g.segid + 1] = g.objid;
    }
    // OpenGL's depth buffer holds 1/z mapped to [0, 1] between the clip planes.
    const double extent = m->stat.extent;
    const double near = m->vis.map.znear * extent, far = m->vis.map.zfar * extent;
    SegmentedView view{width, height, std::vector<int>(pixels, -1), std::vector<float>(pixels, 0.0f)};
    for (int r = 0; r < height; ++r) {  // OpenGL's rows run bottom to top
      for (int c = 0; c < width; ++c) {
        const size_t from = static_cast<size_t>(height - 1 - r) * width + c, to = static_cast<size_t>(r) * width + c;
        const std::uint8_t* rgb = flipped_.data() + 3 * from;
        const size_t id = rgb[0] | (rgb[1] << 8) | (rgb[2] << 16);
        view.geom[to] = id < geom_of_segment.size() ? geom_of_segment[id] : -1;
        view.depth[to] = static_cast<float>(near / (1.0 - depth_[from] * (1.0 - near / far)));
      }
    }
    return view;
  }
  std::string_view backend() const { return gl_->backend(); }

  bool cull_outside_view = true;  ///< off only to test that culling changes no pixel
  int dropped_outside_view = 0;   ///< geoms the last frame culled

 private:
  void update_scene(const mjModel* m, mjData* d, int camera_id, int width, int height,
                    const std::vector<int>* only = nullptr) {
    if (width > context_.offWidth || height > context_.offHeight) {
      throw std::invalid_argument("image " + std::to_string(width) + "x" + std::to_string(height) +
                                  " is larger than the offscreen buffer " + std::to_string(context_.offWidth) + "x" +
                                  std::to_string(context_.offHeight));
    }
    camera_.type = mjCAMERA_FIXED;
    camera_.fixedcamid = camera_id;
    mjv_updateScene(m, d, &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
    dropped_outside_view = cull_outside_view ? drop_geoms_outside_view(m, static_cast<double>(width) / height) : 0;
    if (only) {  // keep the listed geoms, in order (segids are their scene indices, kept for segment())
      int kept = 0;
      for (int i = 0; i < scene_.ngeom; ++i) {
        const mjvGeom& g = scene_.geoms[i];
        if (g.objtype == mjOBJ_GEOM && std::find(only->begin(), only->end(), g.objid) != only->end()) {
          scene_.geoms[kept++] = g;
        }
      }
      scene_.ngeom = kept;
    }
  }
  /// Removes the geoms whose bounding sphere lies wholly outside the camera's
  /// view volume. Nothing of them could reach a pixel (the scene has no
  /// shadows or reflections), so the image is the same, and a software
  /// rasteriser, which transforms and lights every vertex it is given, is
  /// spared them. Planes (no bounding sphere) and decor are kept.
  int drop_geoms_outside_view(const mjModel* m, double aspect) {
    // The two eyes sit ipd apart even in mono; mjr_render draws from their mean.
    const mjvGLCamera cam = mjv_averageCamera(&scene_.camera[0], &scene_.camera[1]);
    const Eigen::Vector3d p_world_cam(cam.pos[0], cam.pos[1], cam.pos[2]);
    const Eigen::Vector3d forward(cam.forward[0], cam.forward[1], cam.forward[2]);
    const Eigen::Vector3d up(cam.up[0], cam.up[1], cam.up[2]);
    const Eigen::Vector3d right = forward.cross(up);
    const double near = cam.frustum_near, far = cam.frustum_far;
    const double half_width = 0.5 * (cam.frustum_top - cam.frustum_bottom) * aspect;
    const double left = cam.frustum_center - half_width, right_edge = cam.frustum_center + half_width;
    // Each side plane passes through the eye; `outside` is the sphere
    // centre's distance beyond it (positive outside the view).
    const auto beyond = [near](double lateral, double depth, double edge) {
      return (lateral * near - edge * depth) / std::hypot(near, edge);
    };
    int kept = 0;
    for (int i = 0; i < scene_.ngeom; ++i) {
      const mjvGeom& g = scene_.geoms[i];
      const double radius = g.objtype == mjOBJ_GEOM && g.objid >= 0 ? m->geom_rbound[g.objid] : 0.0;
      bool outside = false;
      if (radius > 0) {
        const Eigen::Vector3d c = Eigen::Vector3d(g.pos[0], g.pos[1], g.pos[2]) - p_world_cam;
        const double x = c.dot(right), y = c.dot(up), z = c.dot(forward);
        const double r = radius * 1.01 + 1e-4;  // float slack: never drop a geom that shows
        outside = z < near - r || z > far + r || beyond(x, z, right_edge) > r || beyond(-x, z, -left) > r ||
                  beyond(y, z, cam.frustum_top) > r || beyond(-y, z, -cam.frustum_bottom) > r;
      }
      if (!outside) scene_.geoms[kept++] = g;
    }
    const int dropped = scene_.ngeom - kept;
    scene_.ngeom = kept;
    return dropped;
  }
  /// Draws the scene and reads its colours into flipped_ (and its depth into
  /// `depth`), the one GL work of a frame.
  void draw_and_read(int width, int height, float* depth) {
    const auto lock = lock_gl();
    gl_->make_current();
    const mjrRect viewport = {0, 0, width, height};
    mjr_render(viewport, &scene_, &context_);
    mjr_readPixels(flipped_.data(), depth, viewport, &context_);
    gl_->release();  // so that the world's next frame may come from another thread
  }

  std::unique_ptr<GlContext> gl_;
  mjvScene scene_;
  mjvOption option_;
  mjvCamera camera_;
  mjrContext context_;
  std::vector<std::uint8_t> flipped_;
  std::vector<float> depth_;
};

}  // namespace

const std::vector<std::string>& task_names() {
  static const std::vector<std::string> names = {"pick_place", "microwave", "occluded_pick"};
  return names;
}

namespace {
constexpr View kViews[] = {View::ego, View::wrist, View::overview, View::top};

std::string_view camera_name(View view) {
  switch (view) {
    case View::ego: return robot::mjcf::kEgoCamera;
    case View::wrist: return robot::mjcf::kWristCamera;
    case View::overview: return robot::mjcf::kOverviewCamera;
    case View::top: return robot::mjcf::kTopCamera;
  }
  return {};
}

bool is_fixed(View view) { return view == View::overview || view == View::top; }
}  // namespace

TargetInView summarise_target_in_view(const std::vector<double>& fractions) {
  TargetInView out;
  out.frames = static_cast<int>(fractions.size());
  for (double f : fractions) {
    out.frames_in_view += f >= kTargetInViewFraction;
    out.mean_fraction += f;
  }
  if (out.frames > 0) out.mean_fraction /= out.frames;
  out.first_frame_in_view = !fractions.empty() && fractions.front() >= kTargetInViewFraction;
  return out;
}

std::string view_name(View view) {
  return (is_fixed(view) ? "static:" : "") + std::string(camera_name(view));
}

const std::vector<std::string>& view_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (View v : kViews) out.push_back(view_name(v));
    return out;
  }();
  return names;
}

View parse_view(std::string_view name) {
  for (View v : kViews) {
    if (name == view_name(v) || (is_fixed(v) && name == camera_name(v))) return v;
  }
  std::string names;
  for (const auto& n : view_names()) names += (names.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown camera '" + std::string(name) + "'; choose one of " + names);
}

struct World::Impl {
  const robot::RobotModel* robot = nullptr;
  WorldSettings settings;
  std::unique_ptr<Task> task;
  std::string xml;
  std::unique_ptr<mjModel, ModelDeleter> model;
  std::unique_ptr<mjData, DataDeleter> data;
  std::unique_ptr<Renderer> gl;  // see renderer()
  std::array<int, robot::kSolveDim> qpos_of{};  // c index -> qpos address
  std::array<int, robot::kSolveDim> dof_of{};   // c index -> dof address
  int finger_left_qpos = -1, finger_right_qpos = -1;
  int gripper_actuator = -1;
  std::array<int, robot::kSolveDim> actuator_of{};
  std::array<int, std::size(kViews)> camera_of{};  // View -> MuJoCo camera id
  robot::Config command = robot::Config::Zero();
  int steps = 0;
  long pose_version = 0;  // changes whenever the state does (reset, step, set_pose)
  // The last full segmentation, kept so that visible_state and
  // target_visible_fraction of the same camera and state render it once.
  long segmented_version = -1;
  int segmented_camera = -1;
  SegmentedView segmented;

  const SegmentedView& segment_now(int camera) {
    if (segmented_version != pose_version || segmented_camera != camera) {
      segmented = renderer().segment(model.get(), data.get(), camera, kVisibleViewSize, kVisibleViewSize);
      segmented_version = pose_version;
      segmented_camera = camera;
    }
    return segmented;
  }

  /// The renderer, made on first use (an image or a segmentation).
  Renderer& renderer() {
    if (!gl) gl = std::make_unique<Renderer>(model.get(), settings.shadows);
    return *gl;
  }
};

World::World(const std::string& task, const robot::RobotModel& model, WorldSettings settings)
    : impl_(std::make_unique<Impl>()) {
  if (settings.image_width <= 0 || settings.image_height <= 0) {
    throw std::invalid_argument("image size must be positive, got " + std::to_string(settings.image_width) + "x" +
                                std::to_string(settings.image_height));
  }
  Impl& s = *impl_;
  s.robot = &model;
  s.settings = settings;
  s.task = make_task(task);
  s.xml = robot::mjcf::scene_xml(model, s.task->scene());
  s.model.reset(compile(s.xml));
  s.data.reset(mj_makeData(s.model.get()));
  const mjModel* m = s.model.get();
  for (int i = 0; i < robot::kSolveDim; ++i) {
    const std::string name(robot::joint_name(i));
    const int joint = require_id(m, mjOBJ_JOINT, name);
    s.qpos_of[i] = m->jnt_qposadr[joint];
    s.dof_of[i] = m->jnt_dofadr[joint];
    s.actuator_of[i] = require_id(m, mjOBJ_ACTUATOR, name);
  }
  s.finger_left_qpos = m->jnt_qposadr[require_id(m, mjOBJ_JOINT, std::string(robot::mjcf::kGripperLeftJoint))];
  s.finger_right_qpos = m->jnt_qposadr[require_id(m, mjOBJ_JOINT, std::string(robot::mjcf::kGripperRightJoint))];
  s.gripper_actuator = require_id(m, mjOBJ_ACTUATOR, "gripper");
  for (View v : kViews) s.camera_of[static_cast<int>(v)] = require_id(m, mjOBJ_CAMERA, std::string(camera_name(v)));
  s.task->bind(m);
  reset(0);
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

TaskId World::task_id() const { return impl_->task->id(); }
const robot::RobotModel& World::model() const { return *impl_->robot; }
int World::episode_limit() const { return impl_->task->episode_limit(); }
std::vector<std::string> World::object_labels() const { return impl_->task->object_labels(); }
const WorldSettings& World::settings() const { return impl_->settings; }
const std::string& World::scene_xml() const { return impl_->xml; }
int World::step_count() const { return impl_->steps; }
robot::Config World::command() const { return impl_->command; }

void World::reset(std::uint64_t seed) {
  Impl& s = *impl_;
  mjModel* m = s.model.get();
  mjData* d = s.data.get();
  mj_resetData(m, d);
  std::mt19937_64 rng(seed);
  const robot::Config c = s.task->reset(m, d, *s.robot, rng);
  for (int i = 0; i < robot::kSolveDim; ++i) {
    d->qpos[s.qpos_of[i]] = c[i];
    d->ctrl[s.actuator_of[i]] = c[i];
  }
  d->qpos[s.finger_left_qpos] = d->qpos[s.finger_right_qpos] = c[robot::kGripper] / 2;
  d->ctrl[s.gripper_actuator] = c[robot::kGripper] / 2;
  s.command = c;
  s.steps = 0;
  ++s.pose_version;
  mj_forward(m, d);
}

void World::step(const robot::Config& target) {
  Impl& s = *impl_;
  const mjModel* m = s.model.get();
  mjData* d = s.data.get();
  const robot::Config goal = robot::clamp_to_limits(*s.robot, target.allFinite() ? target : s.command);
  const robot::Config start = s.command;
  for (int k = 1; k <= kSubsteps; ++k) {
    const robot::Config servo = start + (goal - start) * (static_cast<double>(k) / kSubsteps);
    for (int i = 0; i < robot::kSolveDim; ++i) {
      d->ctrl[s.actuator_of[i]] = servo[i];
      // Gravity and Coriolis compensation, from the last forward pass.
      d->qfrc_applied[s.dof_of[i]] = d->qfrc_bias[s.dof_of[i]];
    }
    d->ctrl[s.gripper_actuator] = servo[robot::kGripper] / 2;
    mj_step(m, d);
  }
  s.command = goal;
  ++s.steps;
  ++s.pose_version;
}

robot::Config World::configuration() const {
  const Impl& s = *impl_;
  robot::Config c;
  for (int i = 0; i < robot::kSolveDim; ++i) c[i] = s.data->qpos[s.qpos_of[i]];
  c[robot::kGripper] = s.data->qpos[s.finger_left_qpos] + s.data->qpos[s.finger_right_qpos];
  return c;
}

std::vector<double> World::object_state() const { return impl_->task->object_state(impl_->model.get(), impl_->data.get()); }

bool World::success() const { return impl_->task->success(impl_->model.get(), impl_->data.get()); }

std::vector<std::string> World::visible_labels() const {
  return feature_labels(impl_->task->keypoints(impl_->model.get(), impl_->data.get()));
}

std::vector<double> World::visible_state(View seen_from) {
  Impl& s = *impl_;
  const mjModel* m = s.model.get();
  mjData* d = s.data.get();
  const int id = s.camera_of[static_cast<int>(seen_from)];
  const SegmentedView& view = s.segment_now(id);
  PinholeCamera camera;
  camera.p_world_cam = Eigen::Map<const Eigen::Vector3d>(d->cam_xpos + 3 * id);
  camera.R_world_cam = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->cam_xmat + 9 * id);
  camera.fovy_rad = m->cam_fovy[id] * M_PI / 180.0;
  std::vector<double> features;
  for (const Keypoint& k : s.task->keypoints(m, d)) {
    const auto f = keypoint_features(k, camera, view);
    features.insert(features.end(), f.begin(), f.end());
  }
  return features;
}

Image World::render(View view) { return render(view, impl_->settings.image_width, impl_->settings.image_height); }

Image World::render(View view, int width, int height) {
  Impl& s = *impl_;
  if (width <= 0 || height <= 0) throw std::invalid_argument("image size must be positive");
  return s.renderer().render(s.model.get(), s.data.get(), s.camera_of[static_cast<int>(view)], width, height);
}

void World::set_pose(const robot::Config& c, const std::vector<double>& object_state) {
  Impl& s = *impl_;
  mjData* d = s.data.get();
  for (int i = 0; i < robot::kSolveDim; ++i) d->qpos[s.qpos_of[i]] = c[i];
  d->qpos[s.finger_left_qpos] = d->qpos[s.finger_right_qpos] = c[robot::kGripper] / 2;
  s.task->set_object_state(s.model.get(), d, object_state);
  mj_forward(s.model.get(), d);
  ++s.pose_version;
}

double World::target_visible_fraction(View view) {
  Impl& s = *impl_;
  const mjModel* m = s.model.get();
  mjData* d = s.data.get();
  const int camera = s.camera_of[static_cast<int>(view)];
  const std::vector<int> target = s.task->target_geoms();
  const auto count = [&](const SegmentedView& v) {
    return std::count_if(v.geom.begin(), v.geom.end(),
                         [&](int g) { return std::find(target.begin(), target.end(), g) != target.end(); });
  };
  // The full view first: where it shows none of the target, the share is 0
  // whatever the target alone would cover, and the second frame is spared.
  const long seen = count(s.segment_now(camera));
  if (seen == 0) return 0.0;
  const long alone = count(s.renderer().segment(m, d, camera, kVisibleViewSize, kVisibleViewSize, &target));
  if (alone == 0) return 0.0;
  return std::min(1.0, static_cast<double>(seen) / alone);
}

std::string_view World::gl_backend() const { return impl_->gl ? impl_->gl->backend() : ""; }

const mjModel* WorldInternals::model(const World& world) { return world.impl_->model.get(); }
mjData* WorldInternals::data(World& world) { return world.impl_->data.get(); }
int WorldInternals::camera_id(const World& world, View view) { return world.impl_->camera_of[static_cast<int>(view)]; }
void WorldInternals::set_view_culling(World& world, bool on) { world.impl_->renderer().cull_outside_view = on; }
int WorldInternals::geoms_culled_last_frame(World& world) { return world.impl_->renderer().dropped_outside_view; }

}  // namespace lookat::sim
