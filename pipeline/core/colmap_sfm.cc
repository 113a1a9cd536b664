// Structure from motion with the `colmap` program (run through ColmapProgram, which also
// names each option the way the installed version does): photos grouped by lens, features,
// matching by the shoot's size, mapping with the intrinsics held, then refinement.
#include "relume/colmap_sfm.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <system_error>
#include <unordered_map>
#include <vector>

#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "relume/colmap_program.h"
#include "relume/error.h"
#include "relume/exif.h"
#include "relume/files.h"
#include "relume/sift_matching.h"
#include "relume/statistics.h"

namespace relume {
namespace {

constexpr const char* kCameraModels[] = {"SIMPLE_PINHOLE", "PINHOLE", "SIMPLE_RADIAL",
                                         "RADIAL",         "OPENCV",  "FULL_OPENCV"};

bool IsImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".tif" || ext == ".tiff" ||
         ext == ".bmp";
}

std::vector<std::string> InputPhotos(const ColmapSfmOptions& o) {
  std::vector<std::string> names;
  if (!o.image_names.empty()) {
    for (const auto& name : o.image_names) {
      if (!IsSafeRelativePath(name) || !fs::is_regular_file(o.images_dir / name)) {
        Fail("{}: no photo '{}'", o.images_dir.string(), name);
      }
      names.push_back(fs::path(name).generic_string());
    }
  } else {
    for (const auto& entry : fs::recursive_directory_iterator(o.images_dir)) {
      if (entry.is_regular_file() && IsImageFile(entry.path())) {
        names.push_back(fs::relative(entry.path(), o.images_dir).generic_string());
      }
    }
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  if (names.size() < 2) {
    Fail("{}: structure from motion needs at least 2 photos, found {}", o.images_dir.string(),
         names.size());
  }
  return names;
}

// The folder of the sub-model of sparse/ with the most registered images (empty: none), and
// how many sub-models there are.
std::pair<fs::path, int> LargestModel(const fs::path& sparse) {
  fs::path best;
  size_t best_size = 0;
  int count = 0;
  std::vector<fs::path> dirs;
  for (const auto& entry : fs::directory_iterator(sparse)) {
    if (entry.is_directory()) dirs.push_back(entry.path());
  }
  std::sort(dirs.begin(), dirs.end());  // ties go to the lowest number, COLMAP's first model
  for (const auto& dir : dirs) {
    const ColmapModel model = ReadColmapModel(dir);
    spdlog::info("  model {}: {} photos, {} points", dir.filename().string(),
                 model.cameras.cameras.size(), model.points.size());
    if (count == 0 || model.cameras.cameras.size() > best_size) {
      best = dir;
      best_size = model.cameras.cameras.size();
    }
    ++count;
  }
  if (best_size == 0) best.clear();
  return {best, count};
}

struct LensGroup {
  std::string description;
  std::vector<std::string> photos;
  PhotoExif exif;  // of its first photo: the same lens, focal length and size for all
};

// Groups photos by what fixes their intrinsics: body, lens, focal length and image size.
std::vector<LensGroup> GroupByLens(const fs::path& images_dir,
                                   const std::vector<std::string>& photos) {
  std::map<std::string, LensGroup> groups;
  for (const auto& name : photos) {
    const PhotoExif e = ReadPhotoExif(images_dir / name);
    std::string body =
        e.make.empty() || e.model.rfind(e.make, 0) == 0 ? e.model : e.make + " " + e.model;
    if (body.empty()) body = "unknown camera";
    const std::string key = fmt::format("{}, {}{}{} mm, {}x{}", body, e.lens,
                                        e.lens.empty() ? "" : " ", e.focal_mm, e.width, e.height);
    LensGroup& group = groups[key];
    if (group.photos.empty()) group.exif = e;
    group.description = key;
    group.photos.push_back(name);
  }
  std::vector<LensGroup> result;
  result.reserve(groups.size());
  for (auto& [key, group] : groups) result.push_back(std::move(group));
  return result;
}

std::string FirstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

void RemoveIfPresent(const fs::path& p) {
  std::error_code ec;
  fs::remove_all(p, ec);
  if (ec) Fail("{}: cannot remove: {}", p.string(), ec.message());
}

// COLMAP's --ImageReader.camera_params for `model` at focal length `f` pixels, principal point
// at the centre and no distortion.
std::string StartingCameraParams(const std::string& model, double f, int width, int height) {
  const double cx = 0.5 * width, cy = 0.5 * height;
  if (model == "SIMPLE_PINHOLE") return fmt::format("{},{},{}", f, cx, cy);
  if (model == "SIMPLE_RADIAL") return fmt::format("{},{},{},0", f, cx, cy);
  if (model == "RADIAL") return fmt::format("{},{},{},0,0", f, cx, cy);
  if (model == "PINHOLE") return fmt::format("{},{},{},{}", f, f, cx, cy);
  if (model == "OPENCV") return fmt::format("{},{},{},{},0,0,0,0", f, f, cx, cy);
  if (model == "FULL_OPENCV") return fmt::format("{},{},{},{},0,0,0,0,0,0,0,0", f, f, cx, cy);
  Fail("colmap: no starting parameters for camera model '{}'", model);
}

// Mapping, then refinement (see ColmapSfmOptions::refine_intrinsics_while_mapping): the
// folder of the model kept, and how many sub-models the mapper made. `inputs` are the
// mapper's database, images, photo list and threads.
std::pair<fs::path, int> MapAndRefine(ColmapProgram& colmap, const ColmapVersion& version,
                                      const ColmapSfmOptions& o,
                                      const std::vector<std::string>& inputs,
                                      const fs::path& sparse, size_t num_photos,
                                      ColmapSfmResult* result) {
  // Mapping holds every lens at its EXIF focal length without distortion: refined from the
  // first two views of an object in the middle of the frame, focal length and distortion are
  // unconstrained and the reconstruction collapses (torus_metal: 10 of 80 photos registered,
  // k2 = 1.8). Once the photos are registered, a bundle adjustment refines them, and the
  // photos still out are tried against that model with a looser registration test.
  const std::string mapper_help = colmap.Capture({"mapper", "-h"});
  const bool staged = !o.refine_intrinsics_while_mapping;
  const std::vector<std::string> fixed_intrinsics =
      staged ? ListedColmapOptions(
                   mapper_help, version,
                   {{"Mapper.ba_refine_focal_length", "0"}, {"Mapper.ba_refine_extra_params", "0"}})
             : std::vector<std::string>{};
  auto mapper = [&](const std::vector<std::string>& more) {
    std::vector<std::string> args = {"mapper"};
    args.insert(args.end(), inputs.begin(), inputs.end());
    args.insert(args.end(), fixed_intrinsics.begin(), fixed_intrinsics.end());
    args.insert(args.end(), more.begin(), more.end());
    return args;
  };
  spdlog::info("[3/3] mapping{}",
               staged ? " (intrinsics held at their starting focal length)" : "");
  std::vector<std::string> first = {"--output_path", sparse.string()};
  if (o.min_model_size > 0) {
    first.insert(first.end(), {"--Mapper.min_model_size", std::to_string(o.min_model_size)});
  }
  colmap.Run("mapping", mapper(first));
  auto [model_dir, num_models] = LargestModel(sparse);
  if (model_dir.empty()) {
    Fail("COLMAP registered none of the {} photos (too little overlap or texture?); see {}",
         num_photos, colmap.log_path().string());
  }
  if (!staged) return {model_dir, num_models};

  // Whether the bundle adjustments after mapping refine the focal length ("auto" may change it
  // after the first).
  bool refine_focal = o.refine_focal != "never";
  auto refine = [&](const fs::path& input, const std::string& name, bool focal,
                    bool principal_point) {
    fs::path output = o.work_dir / name;
    RemoveIfPresent(output);
    fs::create_directories(output);
    spdlog::info("  bundle adjustment of {}distortion{}", focal ? "focal lengths and " : "",
                 principal_point ? ", with principal points" : "");
    colmap.Run("bundle adjustment",
               {"bundle_adjuster", "--input_path", input.string(), "--output_path", output.string(),
                "--BundleAdjustment.refine_focal_length", focal ? "1" : "0",
                "--BundleAdjustment.refine_principal_point", principal_point ? "1" : "0"});
    return output;
  };
  // The principal point is refined last, once, from the finished model.
  auto with_principal_point = [&](const fs::path& model) {
    if (o.refine_principal_point == "never") return model;
    if (o.refine_principal_point == "auto") {
      const double coverage = FrameCoverage(ReadColmapModel(model));
      const bool refine_it = coverage >= o.principal_point_min_coverage;
      spdlog::info("  the points cover {:.0f} % of the frame: principal points {}", 100 * coverage,
                   refine_it ? "refined" : "kept at the centre");
      if (!refine_it) return model;
    }
    return refine(model, "principal", refine_focal, true);
  };
  const fs::path mapped = model_dir;
  model_dir = refine(mapped, "refined", refine_focal, false);
  if (o.refine_focal == "auto" && result->focal_from_sensor_width) {
    // The focal length from the sensor width stays unless the photos clearly ask for another:
    // a lens focused close images farther behind it than its marked focal length (50 mm at
    // 0.75 m: 7 % farther), which refining lowers the reprojection error by percents.
    const double refined_error = colmap.final_cost_px();
    const fs::path held = refine(mapped, "refined_held", false, false);
    const double held_error = colmap.final_cost_px();
    if (refined_error > 0 && held_error > 0) {
      refine_focal = held_error > refined_error * (1 + o.focal_hold_tolerance);
      spdlog::info(
          "  refining the focal length lowers the reprojection error from {:.4f} to {:.4f} px "
          "({:.2f} %): it is {}",
          held_error, refined_error, 100 * (held_error - refined_error) / held_error,
          refine_focal ? "refined" : "held at the sensor width's");
    } else {
      spdlog::info(
          "  COLMAP reported no reprojection error to compare: the focal length is refined");
    }
    if (!refine_focal) model_dir = held;
  }
  result->focal_refined = refine_focal;
  const size_t registered = ReadColmapModel(model_dir).cameras.cameras.size();
  if (registered == num_photos) return {with_principal_point(model_dir), num_models};
  spdlog::info("  registering the other {} photos against the refined model",
               num_photos - registered);
  const fs::path continued = o.work_dir / "continued";
  RemoveIfPresent(continued);
  fs::create_directories(continued);
  // min_model_size 1: the mapper must not discard the model it was given for being small.
  std::vector<std::string> more = {"--input_path",     model_dir.string(),        "--output_path",
                                   continued.string(), "--Mapper.min_model_size", "1"};
  // COLMAP's defaults (30 inliers, 25 %) guard a first registration; against a refined
  // model, 12 points within its 12 px are no chance agreement (torus_metal's most
  // featureless view, 305 keypoints, registers at 12).
  const std::vector<std::string> looser = ListedColmapOptions(
      mapper_help, version,
      {{"Mapper.abs_pose_min_num_inliers", "12"}, {"Mapper.abs_pose_min_inlier_ratio", "0.1"}});
  more.insert(more.end(), looser.begin(), looser.end());
  try {
    colmap.Run("mapping the rest", mapper(more));
  } catch (const Error& e) {
    // The refined model stands; only the second chance for the others is lost.
    spdlog::warn("COLMAP could not register more photos; keeping the {} registered ({})",
                 registered, FirstLine(e.what()));
    return {with_principal_point(model_dir), num_models};
  }
  if (ReadColmapModel(continued).cameras.cameras.size() > registered) {
    model_dir = refine(continued, "final", refine_focal, false);
  }
  return {with_principal_point(model_dir), num_models};
}

}  // namespace

double FrameCoverage(const ColmapModel& model) {
  constexpr size_t kGrid = 8;
  constexpr int kMinPoints = 3;
  std::unordered_map<uint32_t, size_t> index_of;
  for (size_t i = 0; i < model.image_ids.size(); ++i) index_of[model.image_ids[i]] = i;
  std::vector<std::array<int, kGrid * kGrid>> counts(model.cameras.cameras.size());
  for (auto& c : counts) c.fill(0);
  for (const SparsePoint& p : model.points) {
    for (uint32_t id : p.track_images) {
      const auto it = index_of.find(id);
      if (it == index_of.end()) continue;
      const Camera& cam = model.cameras.cameras[it->second];
      glm::dvec2 pixel;
      if (!cam.Project(p.position, &pixel)) continue;
      const double gx = std::floor(double(kGrid) * pixel.x / cam.intrinsics.width);
      const double gy = std::floor(double(kGrid) * pixel.y / cam.intrinsics.height);
      if (gx < 0 || gy < 0 || gx >= double(kGrid) || gy >= double(kGrid)) continue;
      ++counts[it->second][size_t(gy) * kGrid + size_t(gx)];
    }
  }
  if (counts.empty()) return 0;
  std::vector<double> share;
  share.reserve(counts.size());
  for (const auto& c : counts) {
    share.push_back(
        double(std::count_if(c.begin(), c.end(), [](int n) { return n >= kMinPoints; })) /
        double(kGrid * kGrid));
  }
  return Median(share);
}

void ColmapSfmOptions::Check() const {
  if (images_dir.empty() || !fs::is_directory(images_dir)) {
    Fail("colmap: images folder '{}' does not exist", images_dir.string());
  }
  if (work_dir.empty()) Fail("colmap: no work folder given");
  if (colmap.empty()) Fail("colmap: empty program name");
  stray_cameras.Check();
  if (std::find(std::begin(kCameraModels), std::end(kCameraModels), camera_model) ==
      std::end(kCameraModels)) {
    Fail(
        "colmap: camera model '{}' is not one relume reads (SIMPLE_PINHOLE, PINHOLE, "
        "SIMPLE_RADIAL, RADIAL, OPENCV, FULL_OPENCV)",
        camera_model);
  }
  if (camera_grouping != "lens" && camera_grouping != "folder" && camera_grouping != "photo") {
    Fail("colmap: camera grouping '{}' is not lens, folder or photo", camera_grouping);
  }
  if (matcher != "auto" && matcher != "exhaustive" && matcher != "sequential") {
    Fail("colmap: matcher '{}' is not auto, exhaustive or sequential", matcher);
  }
  if (refine_principal_point != "auto" && refine_principal_point != "always" &&
      refine_principal_point != "never") {
    Fail("colmap: refine_principal_point '{}' is not auto, always or never",
         refine_principal_point);
  }
  if (refine_focal != "auto" && refine_focal != "always" && refine_focal != "never") {
    Fail("colmap: refine_focal '{}' is not auto, always or never", refine_focal);
  }
  if (!(sensor_width_mm >= 0)) Fail("colmap: the sensor width must be positive (or 0: none)");
  if (!(focal_hold_tolerance >= 0)) Fail("colmap: focal_hold_tolerance must not be negative");
  if (!(principal_point_min_coverage >= 0 && principal_point_min_coverage <= 1)) {
    Fail("colmap: principal_point_min_coverage must be in [0, 1]");
  }
  if (exhaustive_max_photos < 2) Fail("colmap: exhaustive_max_photos must be at least 2");
  if (sequential_overlap < 1) Fail("colmap: sequential_overlap must be at least 1");
  if (descriptor_matching != "relume" && descriptor_matching != "colmap") {
    Fail("colmap: descriptor matching '{}' is not relume or colmap", descriptor_matching);
  }
  if (keyframe_every < -1) Fail("colmap: keyframe_every must be -1 (off), 0 (auto) or positive");
  if (!vocab_tree.empty() && !fs::is_regular_file(vocab_tree)) {
    Fail("colmap: vocabulary tree '{}' does not exist", vocab_tree.string());
  }
  if (max_image_size < 0 || max_num_features < 0 || min_model_size < 0) {
    Fail(
        "colmap: max_image_size, max_num_features and min_model_size must be positive (or 0 for "
        "the default)");
  }
  if (num_threads == 0 || num_threads < -1) Fail("colmap: num_threads must be -1 or positive");
}

ColmapSfmResult RunColmapSfm(const ColmapSfmOptions& o) {
  o.Check();
  const fs::path exe = FindColmapExecutable(o.colmap);
  const std::vector<std::string> photos = InputPhotos(o);

  std::error_code ec;
  fs::create_directories(o.work_dir, ec);
  if (ec) Fail("{}: cannot create: {}", o.work_dir.string(), ec.message());
  const fs::path database = o.work_dir / "database.db";
  const fs::path sparse = o.work_dir / "sparse";
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
    RemoveIfPresent(database.string() + suffix);
  }
  RemoveIfPresent(sparse);
  fs::create_directories(sparse);

  ColmapProgram colmap(exe, o.work_dir / "colmap.log");
  ColmapSfmResult result;
  const ColmapVersion version = ParseColmapVersion(colmap.Capture({"help"}));
  result.colmap_version = version.known ? fmt::format("{}.{}", version.major, version.minor) : "";
  spdlog::info("COLMAP {} ({}) on {} photos in {}; log: {}",
               version.known ? result.colmap_version : "of unknown version", exe.string(),
               photos.size(), o.images_dir.string(), colmap.log_path().string());

  std::vector<std::string> image_list_args;
  if (!o.image_names.empty()) {
    std::string list;
    for (const auto& name : photos) list += name + "\n";
    WriteTextFileAtomic(o.work_dir / "image_list.txt", list);
    image_list_args = {"--image_list_path", (o.work_dir / "image_list.txt").string()};
  }
  const std::string threads = std::to_string(o.num_threads);

  spdlog::info("[1/3] feature extraction");
  std::vector<std::pair<std::string, std::string>> extraction_options = {{"use_gpu", "0"},
                                                                         {"num_threads", threads}};
  if (o.max_image_size > 0) {
    extraction_options.emplace_back("max_image_size", std::to_string(o.max_image_size));
  }
  if (o.max_num_features > 0) {
    extraction_options.emplace_back("max_num_features", std::to_string(o.max_num_features));
  }
  const std::string extractor_help = colmap.Capture({"feature_extractor", "-h"});
  auto extract = [&](const std::vector<std::string>& camera_args,
                     const std::vector<std::string>& list_args, const std::string& label) {
    std::vector<std::string> args = {"feature_extractor",   "--database_path",
                                     database.string(),     "--image_path",
                                     o.images_dir.string(), "--ImageReader.camera_model",
                                     o.camera_model};
    args.insert(args.end(), camera_args.begin(), camera_args.end());
    args.insert(args.end(), list_args.begin(), list_args.end());
    AddColmapSectionOptions(extractor_help, version, "Extraction", extraction_options, &args);
    colmap.Run(label, args);
  };
  if (o.camera_grouping == "lens") {
    // One run per lens group, each with a single camera: COLMAP then refines one set of
    // intrinsics per lens, which is what a shoot with two lenses has.
    const std::vector<LensGroup> groups = GroupByLens(o.images_dir, photos);
    for (size_t g = 0; g < groups.size(); ++g) {
      result.camera_groups.push_back(
          fmt::format("{} ({} photos)", groups[g].description, groups[g].photos.size()));
      spdlog::info("  camera {}: {}", g + 1, result.camera_groups.back());
      std::string list;
      for (const auto& name : groups[g].photos) list += name + "\n";
      const fs::path list_path = o.work_dir / fmt::format("image_list_camera{}.txt", g + 1);
      WriteTextFileAtomic(list_path, list);
      std::vector<std::string> camera_args = {"--ImageReader.single_camera", "1"};
      const PhotoExif& e = groups[g].exif;
      if (o.sensor_width_mm > 0 && e.focal_mm > 0 && e.width > 0 && e.height > 0) {
        const double f = e.focal_mm / o.sensor_width_mm * std::max(e.width, e.height);
        spdlog::info("    focal length {:.1f} px: {} mm on a {} mm wide sensor", f, e.focal_mm,
                     o.sensor_width_mm);
        camera_args.insert(camera_args.end(),
                           {"--ImageReader.camera_params",
                            StartingCameraParams(o.camera_model, f, e.width, e.height)});
        result.focal_from_sensor_width = true;
      }
      extract(camera_args, {"--image_list_path", list_path.string()},
              fmt::format("feature extraction, camera {} of {}", g + 1, groups.size()));
    }
  } else {
    extract({"--ImageReader.single_camera_per_folder", o.camera_grouping == "folder" ? "1" : "0"},
            image_list_args, "feature extraction");
  }

  const bool exhaustive =
      o.matcher == "exhaustive" ||
      (o.matcher == "auto" && static_cast<int>(photos.size()) <= o.exhaustive_max_photos);
  const bool keyframes = !exhaustive && o.keyframe_every >= 0 && o.vocab_tree.empty();
  // COLMAP's `matches_importer`: verifies the raw matches of a list, or matches and verifies
  // the pairs of one.
  auto import_matches = [&](const fs::path& list_path, const std::string& type,
                            const std::string& label) {
    std::vector<std::string> import = {"matches_importer",
                                       "--database_path",
                                       database.string(),
                                       "--match_list_path",
                                       list_path.string(),
                                       "--match_type",
                                       type};
    AddColmapSectionOptions(colmap.Capture({"matches_importer", "-h"}), version, "Matching",
                            {{"use_gpu", "0"}, {"num_threads", threads}}, &import);
    colmap.Run(label, import);
  };
  if (o.descriptor_matching == "relume" && o.vocab_tree.empty()) {
    const PhotoPairs sequential =
        exhaustive ? ExhaustivePairs(photos) : SequentialPairs(photos, o.sequential_overlap);
    const PhotoPairs pairs = UnionOfPairs(
        sequential,
        keyframes ? KeyframePairs(photos, o.sequential_overlap, o.keyframe_every) : PhotoPairs{});
    spdlog::info("[2/3] {} matching: {} pairs{}", exhaustive ? "exhaustive" : "sequential",
                 pairs.size(),
                 keyframes ? fmt::format(" ({} of them loop-closing, against keyframes)",
                                         pairs.size() - sequential.size())
                           : "");
    const auto start = std::chrono::steady_clock::now();
    const fs::path raw = o.work_dir / "raw_matches.txt";
    const SiftMatchOptions match_options;
    const RawMatchSummary summary =
        WriteRawMatches(database, pairs, match_options, raw, "descriptor matching");
    spdlog::info(
        "  descriptor matching done in {:.1f} s: {} of {} pairs with {}+ matches ({} in all)",
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
        summary.pairs_written, summary.pairs, match_options.min_num_matches, summary.matches);
    import_matches(raw, "raw", "geometric verification");
  } else {
    const std::string matcher = exhaustive ? "exhaustive_matcher" : "sequential_matcher";
    spdlog::info("[2/3] {} matching by COLMAP", exhaustive ? "exhaustive" : "sequential");
    std::vector<std::string> match = {matcher, "--database_path", database.string()};
    if (!exhaustive) {
      match.insert(match.end(),
                   {"--SequentialMatching.overlap", std::to_string(o.sequential_overlap),
                    "--SequentialMatching.loop_detection", o.vocab_tree.empty() ? "0" : "1"});
      if (!o.vocab_tree.empty()) {
        match.insert(match.end(), {"--SequentialMatching.vocab_tree_path", o.vocab_tree.string()});
      }
    }
    AddColmapSectionOptions(colmap.Capture({matcher, "-h"}), version, "Matching",
                            {{"use_gpu", "0"}, {"num_threads", threads}}, &match);
    colmap.Run("matching", match);
    if (keyframes) {
      const PhotoPairs pairs = KeyframePairs(photos, o.sequential_overlap, o.keyframe_every);
      spdlog::info("[2/3] loop-closing pass: {} pairs against keyframes", pairs.size());
      std::string list;
      for (const auto& [a, b] : pairs) list.append(a).append(" ").append(b).append("\n");
      const fs::path list_path = o.work_dir / "keyframe_pairs.txt";
      WriteTextFileAtomic(list_path, list);
      import_matches(list_path, "pairs", "keyframe matching");
    }
  }

  std::vector<std::string> mapper_inputs = {"--database_path",      database.string(),
                                            "--image_path",         o.images_dir.string(),
                                            "--Mapper.num_threads", threads};
  mapper_inputs.insert(mapper_inputs.end(), image_list_args.begin(), image_list_args.end());
  auto [model_dir, num_models] =
      MapAndRefine(colmap, version, o, mapper_inputs, sparse, photos.size(), &result);
  result.model = ReadColmapModel(model_dir);
  result.num_models = num_models;
  // What COLMAP registered, before the strays come out: `dropped` is what it did not.
  std::set<std::string> registered;
  for (const auto& cam : result.model.cameras.cameras) registered.insert(cam.image_name);
  for (const auto& name : photos) {
    if (registered.count(name) == 0) result.dropped.push_back(name);
  }
  spdlog::info("COLMAP registered {} of {} photos in its largest of {} model(s)", registered.size(),
               photos.size(), num_models);
  if (!result.dropped.empty()) {
    spdlog::warn("{} photo(s) not in the largest model: {}{}", result.dropped.size(),
                 result.dropped.front(), result.dropped.size() > 1 ? ", ..." : "");
  }
  result.stray = FindStrayCameras(result.model, o.stray_cameras);
  if (!result.stray.empty()) {
    spdlog::warn(
        "{} photo(s) registered far from the others, facing away from the object or turned "
        "round against the photos shot before and after, left out: {}",
        result.stray.size(), fmt::join(result.stray, ", "));
    result.model = WithoutPhotos(result.model, result.stray);
    for (const auto& name : result.stray) registered.erase(name);
  }
  result.registered.assign(registered.begin(), registered.end());
  return result;
}

}  // namespace relume
