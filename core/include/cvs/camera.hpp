// Pinhole camera intrinsics in pixels.
#pragma once

namespace cvs {

struct CameraModel {
  int width = 640;
  int height = 480;
  float fx = 554.3f;  ///< focal length along x [px]
  float fy = 554.3f;  ///< focal length along y [px]
  float cx = 319.5f;  ///< principal point [px], pixel centres at integer coordinates
  float cy = 239.5f;
};

}  // namespace cvs
