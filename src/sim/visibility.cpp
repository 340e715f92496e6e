#include "sim/visibility.h"

#include <algorithm>
#include <cmath>

namespace lookat::sim {
namespace {

bool shows(const Keypoint& k, int geom) { return std::find(k.geoms.begin(), k.geoms.end(), geom) != k.geoms.end(); }

}  // namespace

std::array<double, kFeaturesPerKeypoint> keypoint_features(const Keypoint& keypoint, const PinholeCamera& camera,
                                                           const SegmentedView& view) {
  const double half_w = view.width / 2.0, half_h = view.height / 2.0;
  // Pixels per unit of image-plane coordinate at unit depth.
  const double focal = half_h / std::tan(camera.fovy_rad / 2);
  if (keypoint.interior) {
    double sum_col = 0, sum_row = 0, sum_depth = 0;
    long count = 0;
    for (int row = 0; row < view.height; ++row) {
      for (int col = 0; col < view.width; ++col) {
        const size_t i = static_cast<size_t>(row) * view.width + col;
        if (!shows(keypoint, view.geom[i])) continue;
        sum_col += col + 0.5;
        sum_row += row + 0.5;
        sum_depth += view.depth[i];
        ++count;
      }
    }
    if (count == 0) return {0, 0, 0, 0};
    return {(sum_col / count - half_w) / half_w, (sum_row / count - half_h) / half_h, sum_depth / count, 1};
  }
  const Eigen::Vector3d p_cam = camera.R_world_cam.transpose() * (keypoint.p_world - camera.p_world_cam);
  const double depth = -p_cam.z();
  if (depth <= 0) return {0, 0, 0, 0};  // behind the camera
  const double x_px = half_w + focal * p_cam.x() / depth;
  const double y_px = half_h - focal * p_cam.y() / depth;
  if (x_px < 0 || y_px < 0 || x_px >= view.width || y_px >= view.height) return {0, 0, 0, 0};
  const size_t pixel = static_cast<size_t>(y_px) * view.width + static_cast<size_t>(x_px);
  if (!shows(keypoint, view.geom[pixel])) return {0, 0, 0, 0};  // something else is in front
  return {(x_px - half_w) / half_w, (y_px - half_h) / half_h, depth, 1};
}

std::vector<std::string> feature_labels(const std::vector<Keypoint>& keypoints) {
  std::vector<std::string> labels;
  for (const Keypoint& k : keypoints) {
    for (const char* suffix : kFeatureSuffixes) labels.push_back(k.name + "." + suffix);
  }
  return labels;
}

}  // namespace lookat::sim
