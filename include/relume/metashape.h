// Agisoft Metashape camera XML (File > Export > Cameras, "Agisoft XML").
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "relume/camera.h"

namespace relume {

// Reads every aligned camera (those with a <transform>) with its sensor's calibration.
// Metashape's `cx`, `cy` are offsets from the image centre and k1..k3, p1, p2 are Brown
// coefficients (Metashape's p1/p2 are swapped relative to OpenCV's). The chunk transform
// (rotation, translation, scale) maps chunk coordinates to world. Intrinsics are at the sensor's
// resolution; photos resized since alignment are handled by the caller (Intrinsics::Rescaled,
// as MatchCamerasToShoot does). Image names are the XML's labels; a label without extension is
// matched by the caller.
CameraSet ReadMetashapeXml(const std::filesystem::path& path);

}  // namespace relume
