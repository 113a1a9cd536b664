// Structure from motion by running the `colmap` program (3.x; option names of 3.13+ are
// detected from its help): feature extraction, matching and mapping on a folder of photos.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "relume/colmap_model.h"
#include "relume/match_pairs.h"
#include "relume/stray_cameras.h"

namespace relume {

struct ColmapSfmOptions {
  std::filesystem::path images_dir;
  // Receives database.db, sparse/N/ and colmap.log; the database and sparse/ of an earlier
  // run are deleted first, so stale results never mix with new ones.
  std::filesystem::path work_dir;
  std::string colmap = "colmap";  // a name searched in PATH, or a path
  // RADIAL (f, cx, cy, k1, k2) rather than OPENCV: where the object fills only the middle of
  // the frame, OPENCV's tangential terms are unconstrained in the mapper's first bundle
  // adjustments and the reconstruction collapses (torus_metal: 10 of 80 photos, k2 = 1.8);
  // RADIAL registers 78 at 0.05 deg. Photo lenses' tangential distortion is ~1e-4.
  std::string camera_model = "RADIAL";
  // Which photos share one set of intrinsics: "lens" (same body, lens, focal length and size
  // in EXIF: the usual shoot), "folder" (one camera per sub-folder) or "photo" (each its own,
  // from its EXIF focal length).
  std::string camera_grouping = "lens";
  // "auto": exhaustive up to `exhaustive_max_photos`, else sequential (photos in capture order).
  std::string matcher = "auto";  // auto | exhaustive | sequential
  int exhaustive_max_photos = 80;
  // Who compares the descriptors of a pair: "relume" (MatchSiftDescriptors: exact nearest
  // neighbours, 4 times as fast as COLMAP 3.8's kd-tree search here; COLMAP then verifies
  // them) or "colmap" (its own matchers). A vocabulary tree always uses COLMAP's.
  std::string descriptor_matching = "relume";
  int sequential_overlap = 15;
  std::filesystem::path vocab_tree;  // turns on loop detection in sequential matching
  // Sequential matching's second pass (without a vocabulary tree, which Debian does not ship):
  // every photo is also matched against every k-th photo ("keyframes"), which closes the loops
  // of a walk around the object. 0 picks k so that about 15 keyframes are used (the Rodin's 400
  // photos: 5,500 pairs, 10 minutes here; 30 keyframes registered 7 more photos in 9 more
  // minutes); -1 turns the pass off.
  int keyframe_every = 0;
  // Photos to use, relative to images_dir ("a.jpg", "lens2/b.jpg"); empty: every image file.
  std::vector<std::string> image_names;
  int max_image_size = 0;    // pixels; 0 keeps COLMAP's default (3200)
  int max_num_features = 0;  // per photo; 0 keeps COLMAP's default (8192)
  int num_threads = -1;      // -1: all cores
  // false: map with each lens held at its EXIF focal length and no distortion, then refine
  // both in a bundle adjustment and register the photos left out (see RunColmapSfm); true:
  // COLMAP's own way, refining them from the first two views on.
  bool refine_intrinsics_while_mapping = false;
  // The principal point in the last bundle adjustment: "auto" refines it where the model's
  // points cover at least `principal_point_min_coverage` of the frame (FrameCoverage) — a
  // real scene, textured to the edges — and keeps it at the centre where they cover only its
  // middle (an object before a plain background), which cannot tell it from a rotation.
  std::string refine_principal_point = "auto";  // auto | always | never
  double principal_point_min_coverage = 1.0 / 3.0;
  // The sensor's width in mm (its long side; shoot.json's camera.sensor_width_mm): with the
  // EXIF focal length it gives each lens's focal length in pixels. 0: COLMAP's guess from the
  // EXIF, whose 35 mm equivalent it divides by 35 mm rather than the frame's 36 (3 % long).
  double sensor_width_mm = 0;
  // The focal length in the bundle adjustments after mapping: "always" refined, "never" held
  // (distortion is refined either way), or "auto": held where it came from the sensor width
  // and refining it lowers the mean reprojection error by less than `focal_hold_tolerance`
  // (relative), refined otherwise. An object in the middle of the frame barely constrains it:
  // torus_metal's error changes by 0.07 % between 1103 and 1111 px, and view-dependent shading
  // pulls it 0.7 % short, which makes the whole surface 0.6 % too large.
  std::string refine_focal = "auto";  // auto | always | never
  double focal_hold_tolerance = 0.005;
  // Smallest sub-model the mapper keeps; 0 keeps COLMAP's default (10, or 80 % of the photos).
  int min_model_size = 0;
  // Registered photos whose pose cannot be part of the walk around the object are left out.
  StrayCameraOptions stray_cameras;

  void Check() const;
};

struct ColmapSfmResult {
  ColmapModel model;                       // the sub-model with the most registered photos
  std::vector<std::string> registered;     // photos in `model`, sorted
  std::vector<std::string> dropped;        // input photos COLMAP did not register, sorted
  std::vector<std::string> stray;          // registered, but left out by FindStrayCameras
  int num_models = 0;                      // sub-models COLMAP produced
  std::vector<std::string> camera_groups;  // "lens": one description per group, with its count
  std::string colmap_version;              // e.g. "3.8"
  bool focal_from_sensor_width = false;    // some lens's focal length came from it
  bool focal_refined = true;               // in the bundle adjustments after mapping
};

// Median over the model's photos of the share of an 8 x 8 grid over the frame whose cells
// hold at least 3 of the sparse points the photo observes.
double FrameCoverage(const ColmapModel& model);

// Throws relume::Error naming the failed command, its exit status and the log's last lines.
ColmapSfmResult RunColmapSfm(const ColmapSfmOptions& options);

}  // namespace relume
