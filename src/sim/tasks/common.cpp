#include <stdexcept>

#include "sim/task.h"

namespace lookat::sim {

int require_id(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::logic_error("scene has no " + name);
  return id;
}

robot::Config initial_configuration(const robot::RobotModel& model, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> noise(-0.05, 0.05);
  robot::Config c = model.home;
  for (int i = 1; i < robot::kSolveDim; ++i) {
    if (i != robot::kViewRail) c[i] += noise(rng);
  }
  // Camera parked: the viewpoint arm turned about J1 so the camera looks along
  // the rail, past the table's end, not at the workspace.
  c[robot::kViewRail + 1] += 1.4 + noise(rng);
  c[robot::kViewRail] = 0.1 * noise(rng) / 0.05;
  return robot::clamp_to_limits(model, c);
}

std::vector<int> body_geoms(const mjModel* m, int body) {
  std::vector<int> geoms;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] == body) geoms.push_back(g);
  }
  return geoms;
}

Eigen::Vector3d point_on_body(const mjData* d, int body, const Eigen::Vector3d& p_body) {
  const Eigen::Map<const Eigen::Vector3d> p_world_body(d->xpos + 3 * body);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_world_body(d->xmat + 9 * body);
  return p_world_body + R_world_body * p_body;
}

bool bodies_touch(const mjModel* m, const mjData* d, int body_a, int body_b) {
  for (int i = 0; i < d->ncon; ++i) {
    const int ba = m->geom_bodyid[d->contact[i].geom1];
    const int bb = m->geom_bodyid[d->contact[i].geom2];
    if ((ba == body_a && bb == body_b) || (ba == body_b && bb == body_a)) return true;
  }
  return false;
}

}  // namespace lookat::sim
