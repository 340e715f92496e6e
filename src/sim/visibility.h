// What the ego camera sees of a task's keypoints: the `visible` observation
// (docs/policy.md "Observation modes"). A keypoint on an object's surface is visible
// when the pixel it projects to shows one of the object's geoms (so another
// body in front of it hides it); a keypoint inside an object (the cube's
// centre) is reported as the centroid of the object's visible pixels. Each
// keypoint gives kFeaturesPerKeypoint numbers: image coordinates u, v in
// [-1, 1] (right, down), depth along the optical axis in metres, and a flag;
// all four are 0 when the camera does not see it. Internal to sim, no GL.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace lookat::sim {

inline constexpr int kFeaturesPerKeypoint = 4;
inline constexpr const char* kFeatureSuffixes[kFeaturesPerKeypoint] = {"u", "v", "depth", "visible"};

/// One task point the visible observation reports.
struct Keypoint {
  std::string name;
  Eigen::Vector3d p_world;
  std::vector<int> geoms;  ///< the object's geoms: a pixel showing one of them shows the object
  bool interior = false;   ///< inside the object: the centroid of its visible pixels stands for it
};

/// A segmentation of one view: per pixel (rows top to bottom) the geom shown,
/// -1 for none, and its depth along the optical axis in metres.
struct SegmentedView {
  int width = 0, height = 0;
  std::vector<int> geom;
  std::vector<float> depth;
};

/// A pinhole camera in MuJoCo's convention: it looks along its -z axis, +y up.
struct PinholeCamera {
  Eigen::Vector3d p_world_cam;
  Eigen::Matrix3d R_world_cam;
  double fovy_rad = 0;
};

/// \brief The keypoint's four features as `view`, taken by `camera`, shows it.
std::array<double, kFeaturesPerKeypoint> keypoint_features(const Keypoint& keypoint, const PinholeCamera& camera,
                                                           const SegmentedView& view);

/// \brief Column labels of the features of `keypoints`: "<name>.u", ....
std::vector<std::string> feature_labels(const std::vector<Keypoint>& keypoints);

}  // namespace lookat::sim
