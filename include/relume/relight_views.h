// The viewpoints relight renders: photo poses, chosen photos, or an orbit (turntable) around
// the object, in the bundle's world frame.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "relume/bundle.h"
#include "relume/camera.h"

namespace relume {

// `count` evenly spaced photo poses, named by the photos' stems.
CameraSet PhotoViews(const Bundle& bundle, int count);
// The poses of the named photos (file name or stem); an unknown name is an error that lists
// some of the photos there are.
CameraSet NamedPhotoViews(const Bundle& bundle, const std::vector<std::string>& names);

struct OrbitOptions {
  int frames = 36;
  // NaN: from the photos (the median elevation above the object's centre and the median
  // distance to it). Elevation in degrees above the horizontal plane.
  double elevation_deg = std::numeric_limits<double>::quiet_NaN();
  double distance = std::numeric_limits<double>::quiet_NaN();

  void Check() const;
};

// A turntable: `frames` views evenly spaced over 360° of azimuth around the mesh's bounding-box
// centre, about the photographer's up (the direction perpendicular to the photos' x axes),
// starting at the first photo's azimuth, each looking at the centre with the first photo's
// intrinsics (without distortion). Named orbit_0000, orbit_0001, ...
CameraSet OrbitViews(const Bundle& bundle, const OrbitOptions& options);

// Every view resized to `width` pixels across (the height keeps the aspect ratio).
void ResizeViews(CameraSet* views, int width);

}  // namespace relume
