// Procedural, static backgrounds for synthetic videos: a room (wood floor,
// panelled and papered back wall, framed pictures) seen through the virtual
// camera, generated deterministically from a seed.
//
// Conventions: world axes Y up, metres (as eval/virtual_camera.h); the
// camera as camera.h, placed by camera_from_world (rows: camera X, Y, Z in
// world) and its centre in world. The floor is the plane y = floor_y; the
// back wall is vertical, facing the camera, wall_distance_m from it
// horizontally along the camera's horizontal viewing direction. Output:
// CV_8UC3 BGR, camera.width x camera.height, anti-aliased by supersampling,
// with faint static sensor noise.
#pragma once

#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "monocap/camera/camera.h"

namespace monocap {

struct RoomOptions {
  Eigen::Matrix3d camera_from_world = Eigen::Matrix3d::Identity();
  Eigen::Vector3d camera_centre = Eigen::Vector3d::Zero();
  double floor_y = 0.0;
  double wall_distance_m = 6.0;
  unsigned seed = 1;
  int supersampling = 2;
  double noise_sigma = 1.5;  // grey levels
  std::string Check() const;
};

cv::Mat RenderRoomBackground(const Camera& camera, const RoomOptions& options);

// The same room without a motion to place it: the camera 1 m above the
// floor looking horizontally at a wall 5 m away.
cv::Mat MakeRoomBackground(int width, int height, unsigned seed = 1);

}  // namespace monocap
