// relume_mesh: the object's surface with a UV atlas. Either imports a mesh made elsewhere
// (OBJ or PLY, keeping its UVs) or builds it from the photos and the sfm stage's cameras:
// PatchMatch depth and normal maps per photo, geometric-consistency fusion (carved by the
// masks when the shoot has them, else kept inside the cameras' hull; the masks' silhouette
// points where stereo left gaps), screened Poisson, trimming,
// the largest component, small holes closed, quadric decimation and relume's own UV atlas. Writes
// WS/mesh/mesh.obj (read by the later stages) and WS/mesh/mesh.ply.
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>

#include "relume/camera.h"
#include "relume/colmap_model.h"
#include "relume/error.h"
#include "relume/mesh.h"
#include "relume/mesh_cleanup.h"
#include "relume/mesh_ply.h"
#include "relume/mesh_poisson.h"
#include "relume/mesh_silhouette.h"
#include "relume/mesh_smoothing.h"
#include "relume/mvs_contours.h"
#include "relume/mvs_fusion.h"
#include "relume/mvs_patchmatch.h"
#include "relume/mvs_views.h"
#include "relume/object_region.h"
#include "relume/shoot.h"
#include "relume/stage.h"
#include "relume/uv_atlas.h"

namespace {

struct Options {
  std::string shoot, workspace, import_mesh;
  bool force = false;
  relume::MvsViewOptions views;
  relume::PatchMatchOptions patchmatch;
  relume::FusionOptions fusion;
  bool contour_points = true;
  relume::ContourOptions contours;
  relume::PoissonOptions poisson;
  std::string object_region = "auto";
  double region_margin = 0.1;
  double trim_distance_voxels = 5;
  // With masks, Poisson's surface far from every point stays where it lies inside the visual
  // hull: there stereo found nothing (torus_metal's dark metal), and trimming it left holes
  // the renderer saw through. Poisson's own density trim is then off by default: it cut the
  // same holes (torus_metal's softbox 29.7 -> 35.2 dB from its photos without it).
  bool trim_inside_hull = false;
  double hull_margin_voxels = 2;
  double min_component_ratio = 0.1;
  size_t max_hole_edges = 200;
  // Measured on the synthetic shoots from their photos (README, Mesh from photos): normals
  // 3.7 -> 2.9 deg mean (suzanne) and 6.0 -> 4.6 (torus), the Chamfer distance unchanged.
  // The silhouette fit, suzanne from its photos: flash 30.5 -> 32.4 dB, softbox 27.3 -> 30.4
  // (README); its moves carried off the contours as a smooth field, 32.8 -> 33.4 and 30.9 ->
  // 31.3. Smoothing (Taubin's 20 steps, bilateral 5 and 10 steps at 0.2) before it as well
  // as after: README, "Smoothing before the silhouette fit".
  relume::SurfaceRefinementOptions refinement;
  size_t target_faces = 100000;
  relume::UvAtlasOptions atlas;
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

void FinishAndWrite(relume::StageRun& run, const relume::Mesh& mesh, relume::Json summary) {
  relume::fs::create_directories(run.Output());
  relume::WriteMeshObj(run.Output() / "mesh.obj", mesh);
  relume::WriteMeshPly(run.Output() / "mesh.ply", mesh);
  summary["faces"] = mesh.FaceCount();
  summary["vertices"] = mesh.positions.size();
  run.Commit(summary);
}

// The region the object can be in (object_region.h): the cameras' hull for a shoot without
// masks ("auto"), since its photos also see the room; masks carve the object more closely.
relume::ObjectRegion ChooseObjectRegion(const Options& o, const relume::Shoot& shoot,
                                        const relume::CameraSet& cameras) {
  if (o.object_region == "none" || (o.object_region == "auto" && !shoot.masks_dir.empty())) {
    spdlog::info("object region: none ({})",
                 o.object_region == "none" ? "--object-region none" : "the masks carve the object");
    return {};
  }
  std::vector<glm::dvec3> centres;
  for (const relume::Camera& c : cameras.cameras) centres.push_back(c.Center());
  relume::ObjectRegion region;
  std::string why;
  if (centres.size() < 4) {
    why = fmt::format("{} camera(s) cannot enclose the object", centres.size());
  } else {
    region = relume::ObjectRegion::AroundCameras(centres, o.region_margin);
    // A flat hull (one ring of cameras at one height) says nothing about the object's height.
    if (region.MinWidth() < 0.2 * region.MaxWidth()) {
      why = fmt::format(
          "the {} cameras span a flat region ({:.3g} thick, {:.3g} wide), which cannot bound "
          "the object above and below",
          centres.size(), region.MinWidth(), region.MaxWidth());
    }
  }
  if (!why.empty()) {
    if (o.object_region == "cameras") {
      relume::Fail("--object-region cameras: {}; use masks or --object-region none", why);
    }
    spdlog::warn("object region: none: {}; the room the photos see may become part of the mesh",
                 why);
    return {};
  }
  spdlog::info(
      "object region: inside the hull of the {} camera centres, margin {:.0f}% of its width",
      centres.size(), 100 * o.region_margin);
  return region;
}

void ImportMesh(const Options& o) {
  relume::StageRun run(o.workspace, "mesh", {{"import_mesh", true}}, {o.import_mesh});
  if (!o.force && run.UpToDate()) {
    spdlog::info("mesh is up to date; skipping (use --force to rerun)");
    return;
  }
  spdlog::info("[1/1] importing {}", o.import_mesh);
  relume::Mesh mesh = relume::ReadMesh(o.import_mesh);
  mesh.Check(o.import_mesh);
  if (!mesh.HasUVs()) {
    relume::Fail(
        "{}: the mesh has no UV coordinates; import a mesh with UVs, or leave out "
        "--import-mesh to build the surface (and its atlas) from the photos",
        o.import_mesh);
  }
  FinishAndWrite(run, mesh, relume::Json::object());
}

void MeshFromPhotos(const Options& o) {
  if (o.shoot.empty()) {
    relume::Fail(
        "building the surface from the photos needs the shoot folder: relume_mesh "
        "SHOOT --workspace WS (or pass --import-mesh FILE)");
  }
  o.refinement.Check();  // before minutes of stereo, not after
  const relume::Shoot shoot = relume::LoadShoot(o.shoot);
  const relume::fs::path sfm = relume::fs::path(o.workspace) / "sfm";
  if (!relume::fs::exists(sfm / "cameras.json")) {
    relume::Fail("{}: missing; run the sfm stage first", (sfm / "cameras.json").string());
  }
  // With masks the visual hull trims Poisson's surface (step 5), so its density trim, which
  // cut holes where stereo found nothing, is off unless asked for.
  const bool hull_trims = !shoot.masks_dir.empty() && !o.trim_inside_hull;
  relume::PoissonOptions poisson = o.poisson;
  if (poisson.trim < 0 && hull_trims) poisson.trim = 0;
  const relume::Json parameters = {
      {"import_mesh", false},
      {"max_image_size", o.views.max_image_size},
      {"max_views", o.views.max_views},
      {"neighbours", o.views.num_neighbours},
      {"window_radius", o.patchmatch.window_radius},
      {"window_step", o.patchmatch.window_step},
      {"iterations", o.patchmatch.iterations},
      {"max_cost", o.patchmatch.max_cost},
      {"min_consistent", o.fusion.min_consistent},
      {"voxel_size", o.fusion.voxel_size},
      {"min_visible_fraction", o.fusion.min_visible_fraction},
      {"contour_points", o.contour_points},
      {"contour_step", o.contours.pixel_step},
      {"contour_interval_voxels", o.contours.max_interval_voxels},
      {"contour_gap_voxels", o.contours.max_gap_voxels},
      {"contour_min_views", o.contours.min_seeing_views},
      {"contour_fill_voxels", o.contours.fill_radius_voxels},
      {"object_region", o.object_region},
      {"region_margin", o.region_margin},
      {"poisson_depth", o.poisson.depth},
      {"poisson_trim", o.poisson.trim},
      {"poisson_trim_used", poisson.DensityTrim()},
      {"trim_distance_voxels", o.trim_distance_voxels},
      {"trim_inside_hull", o.trim_inside_hull},
      {"hull_margin_voxels", o.hull_margin_voxels},
      {"max_hole_edges", o.max_hole_edges},
      {"min_component_ratio", o.min_component_ratio},
      {"smooth_iterations", o.refinement.smoothing.iterations},
      {"bilateral_iterations", o.refinement.bilateral.normal_iterations},
      {"bilateral_vertex_iterations", o.refinement.bilateral.vertex_iterations},
      {"bilateral_sigma_r", o.refinement.bilateral.sigma_r},
      {"silhouette_fit_iterations", o.refinement.silhouette_fit.iterations},
      {"silhouette_fit_spread", o.refinement.silhouette_fit.spread_steps},
      {"silhouette_fit_grazing_deg", o.refinement.silhouette_fit.grazing_deg},
      {"silhouette_fit_falloff", o.refinement.silhouette_fit.falloff_rings},
      {"smooth_before_fit", o.refinement.smooth_before_fit},
      {"faces", o.target_faces},
      {"atlas_cone_deg", o.atlas.max_cone_deg}};
  std::vector<relume::fs::path> inputs = {shoot.images_dir, sfm};
  if (!shoot.masks_dir.empty()) inputs.push_back(shoot.masks_dir);
  relume::StageRun run(o.workspace, "mesh", parameters, inputs);
  if (!o.force && run.UpToDate()) {
    spdlog::info("mesh is up to date; skipping (use --force to rerun)");
    return;
  }
  relume::fs::create_directories(run.Output());
  relume::Json summary, timing;
  auto t = std::chrono::steady_clock::now();

  spdlog::info("[1/6] loading photos ({}, masks {})", shoot.images_dir.string(),
               shoot.masks_dir.empty() ? "none" : shoot.masks_dir.string());
  const relume::CameraSet cameras = relume::ReadCamerasJson(sfm / "cameras.json");
  relume::FusionOptions fusion_options = o.fusion;
  fusion_options.region = ChooseObjectRegion(o, shoot, cameras);
  std::vector<relume::SparsePoint> points;
  if (relume::fs::exists(sfm / "sparse")) points = relume::ReadColmapModel(sfm / "sparse").points;
  // Each view's depth range comes from the sparse points it sees: the object's only.
  const size_t all_points = points.size();
  points.erase(std::remove_if(points.begin(), points.end(),
                              [&](const relume::SparsePoint& p) {
                                return !fusion_options.region.Contains(p.position);
                              }),
               points.end());
  if (points.size() < all_points) {
    spdlog::info("{} of {} sparse points lie in the object region", points.size(), all_points);
  }
  const std::vector<relume::MvsView> views = relume::LoadMvsViews(shoot, cameras, points, o.views);
  spdlog::info("{} views at {}x{}, {} sparse points", views.size(), views[0].width, views[0].height,
               points.size());
  timing["load"] = Seconds(t);

  spdlog::info("[2/6] PatchMatch depth and normal maps");
  t = std::chrono::steady_clock::now();
  std::vector<relume::DepthNormalMap> maps(views.size());
  relume::Progress progress("depth maps", views.size());
  // Views one after another, pixels in parallel inside each: memory stays one view's worth.
  for (size_t i = 0; i < views.size(); ++i) {
    relume::PatchMatchOptions po = o.patchmatch;
    maps[i] = relume::PatchMatchView(views, i, po);
    progress.Advance();
  }
  progress.Done();
  timing["patchmatch"] = Seconds(t);

  spdlog::info("[3/6] fusing depth maps");
  t = std::chrono::steady_clock::now();
  relume::FusionResult fused = relume::FuseDepthMaps(views, maps, fusion_options);
  std::vector<relume::DepthNormalMap>().swap(maps);
  spdlog::info(
      "{} consistent depth samples -> {} points (voxel {:.2f} mm, {} carved by the "
      "masks, {} outside the object region, {} hidden behind the surface)",
      fused.consistent_samples, fused.points.size(), fused.voxel_size * 1e3, fused.carved,
      fused.outside_region, fused.hidden);
  if (fused.points.size() < 100) {
    relume::Fail(
        "multi-view stereo found only {} consistent points; the photos may not "
        "overlap, or the cameras may be wrong",
        fused.points.size());
  }
  // The masks at full resolution (none without masks): for the contour points and the fit.
  const std::vector<relume::SilhouetteView> silhouettes =
      shoot.masks_dir.empty() ? std::vector<relume::SilhouetteView>{}
                              : relume::LoadSilhouettes(shoot, cameras, views);
  if (o.contour_points && !silhouettes.empty()) {
    const relume::ContourResult contours =
        relume::ContourPoints(silhouettes, fused.points, fused.voxel_size, o.contours);
    relume::OrientedPoints& p = fused.points;
    const relume::OrientedPoints& q = contours.points;
    p.positions.insert(p.positions.end(), q.positions.begin(), q.positions.end());
    p.normals.insert(p.normals.end(), q.normals.begin(), q.normals.end());
    p.support.insert(p.support.end(), q.support.begin(), q.support.end());
    spdlog::info(
        "{} silhouette rays, {} confined by the other masks ({} entering the visual hull more "
        "than once, {} in a hull segment over {} voxels): {} contour points where stereo left "
        "gaps",
        contours.rays, contours.confined, contours.crossing, contours.too_long,
        o.contours.max_interval_voxels, contours.added);
    summary["contour_points"] = contours.added;
  }
  relume::WritePointsPly(run.Output() / "fused.ply", fused.points);
  summary["fused_points"] = fused.points.size();  // with the contour points
  summary["voxel_size_m"] = fused.voxel_size;
  summary["object_region"] = fusion_options.region.Unbounded() ? "none" : "cameras";
  summary["points_outside_region"] = fused.outside_region;
  summary["hidden_points"] = fused.hidden;
  timing["fusion"] = Seconds(t);

  spdlog::info("[4/6] screened Poisson surface (octree depth {}, density trim {})", poisson.depth,
               poisson.DensityTrim());
  t = std::chrono::steady_clock::now();
  const relume::fs::path poisson_ply = run.Output() / "poisson.ply";
  relume::Mesh mesh = relume::PoissonReconstruct(run.Output() / "fused.ply", poisson_ply,
                                                 run.Output() / "poisson.log", poisson);
  relume::fs::remove(poisson_ply);
  summary["poisson_faces"] = mesh.FaceCount();
  timing["poisson"] = Seconds(t);

  spdlog::info("[5/6] trimming, small pieces, holes, decimation to {} faces, smoothing",
               o.target_faces);
  t = std::chrono::steady_clock::now();
  size_t trimmed = 0, dropped = 0, holes_left = 0;
  std::atomic<size_t> kept_in_hull{0};
  relume::FaceTest keep_unsupported;
  if (hull_trims) {
    // Tested a little inward: Poisson's skin near a contour may bulge a voxel or two past the
    // masks, where the silhouette fit pulls it back; a membrane spanning an opening (a ring's
    // hole) is outside the hull however far in. Poisson's normals point outward.
    const float inward = float(o.hull_margin_voxels * fused.voxel_size);
    keep_unsupported = [&silhouettes, &kept_in_hull, inward](const glm::vec3& c,
                                                             const glm::vec3& n) {
      const bool inside = relume::InVisualHull(silhouettes, glm::dvec3(c - inward * n));
      if (inside) ++kept_in_hull;
      return inside;
    };
  }
  mesh = relume::TrimFarFromPoints(mesh, fused.points.positions,
                                   o.trim_distance_voxels * fused.voxel_size, &trimmed,
                                   keep_unsupported);
  mesh = relume::KeepLargestComponents(mesh, o.min_component_ratio, &dropped);
  const size_t filled = relume::FillSmallHoles(&mesh, o.max_hole_edges, &holes_left);
  if (mesh.FaceCount() > o.target_faces) mesh = relume::DecimateMesh(mesh, o.target_faces);
  // After decimation: stereo's bumps are then a few edges wide, which the filters remove in a
  // few steps (on Poisson's far finer mesh they sit at Taubin's pass band).
  if (!silhouettes.empty()) {
    const relume::SilhouetteAgreement before = relume::MeasureSilhouettes(mesh, silhouettes);
    const relume::SilhouetteFitReport fit = relume::RefineSurface(&mesh, silhouettes, o.refinement);
    const relume::SilhouetteAgreement after = relume::MeasureSilhouettes(mesh, silhouettes);
    spdlog::info(
        "silhouettes: the mesh misses {:.2f}% of the masks' pixels and covers {:.2f}% more "
        "outside them ({:.2f}% / {:.2f}% before the fit and smoothing; {} contour vertices, "
        "{:.2f} px off the edge on average)",
        100 * after.missed, 100 * after.extra, 100 * before.missed, 100 * before.extra,
        fit.contour_vertices, fit.mean_offset_px);
    summary["silhouette_missed"] = after.missed;
    summary["silhouette_extra"] = after.extra;
  } else {
    relume::RefineSurface(&mesh, {}, o.refinement);
  }
  summary["trimmed_faces"] = trimmed;
  summary["unsupported_faces_in_hull"] = kept_in_hull.load();
  summary["other_component_faces"] = dropped;
  summary["holes_filled"] = filled;
  summary["holes_left"] = holes_left;
  summary["boundary_edges"] = relume::CountBoundaryEdges(mesh);
  spdlog::info(
      "{} faces trimmed ({} far from every point kept inside the visual hull), {} in small "
      "pieces, {} holes filled ({} larger left), {} faces, {} boundary edges",
      trimmed, kept_in_hull.load(), dropped, filled, holes_left, mesh.FaceCount(),
      summary["boundary_edges"].get<size_t>());
  timing["cleanup"] = Seconds(t);

  spdlog::info("[6/6] UV atlas");
  t = std::chrono::steady_clock::now();
  const relume::UvAtlasReport atlas = relume::BuildUvAtlas(&mesh, o.atlas);
  mesh.ComputeNormals();
  mesh.Check("the reconstructed mesh");
  spdlog::info("{} charts, {:.0f}% of the atlas used", atlas.charts, 100 * atlas.utilisation);
  summary["charts"] = atlas.charts;
  summary["atlas_utilisation"] = atlas.utilisation;
  summary["views"] = views.size();
  timing["atlas"] = Seconds(t);
  summary["seconds_by_step"] = timing;
  FinishAndWrite(run, mesh, summary);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  return relume::StageMain(
      "mesh", argc, argv,
      [&](CLI::App& app) {
        app.add_option("shoot", o.shoot,
                       "Shoot folder (images/, masks/); needed without --import-mesh");
        app.add_option("--workspace,-w", o.workspace, "Workspace folder")->required();
        app.add_option("--import-mesh", o.import_mesh, "Mesh made elsewhere, with UVs (OBJ or PLY)")
            ->type_name("PATH");
        app.add_flag("--force", o.force, "Rerun even when up to date");
        app.add_option("--max-image-size", o.views.max_image_size,
                       "Longest side of the images multi-view stereo works on (0: full size)")
            ->capture_default_str();
        app.add_option("--max-views", o.views.max_views,
                       "Use at most this many photos, evenly spread (0: all)")
            ->capture_default_str();
        app.add_option("--neighbours", o.views.num_neighbours,
                       "Views each photo is matched against")
            ->capture_default_str();
        app.add_option("--iterations", o.patchmatch.iterations, "PatchMatch sweeps")
            ->capture_default_str();
        app.add_option("--window-radius", o.patchmatch.window_radius, "Matching window half size")
            ->capture_default_str();
        app.add_option("--max-cost", o.patchmatch.max_cost, "Drop depths whose 1-NCC exceeds this")
            ->capture_default_str();
        app.add_option("--min-consistent", o.fusion.min_consistent,
                       "Neighbour views that must agree with a depth")
            ->capture_default_str();
        app.add_option("--min-visible-fraction", o.fusion.min_visible_fraction,
                       "Drop fused points that are the front-most surface in less than this "
                       "share of the views facing them (mirrored phantoms; 0: keep all)")
            ->check(CLI::Range(0.0, 1.0))
            ->capture_default_str();
        app.add_flag("!--no-contour-points", o.contour_points,
                     "Do not add the masks' silhouette points where stereo found no depth");
        app.add_option("--contour-step", o.contours.pixel_step,
                       "Cast a silhouette ray through every n-th mask boundary pixel")
            ->check(CLI::PositiveNumber)
            ->capture_default_str();
        app.add_option("--contour-max-interval", o.contours.max_interval_voxels,
                       "Take a silhouette point only from a ray whose part inside the visual hull "
                       "is at most this long (voxels)")
            ->check(CLI::PositiveNumber)
            ->capture_default_str();
        app.add_option("--contour-max-gap", o.contours.max_gap_voxels,
                       "Close gaps up to this long (voxels) between a silhouette ray's stretches "
                       "inside the visual hull")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
        app.add_option("--contour-min-views", o.contours.min_seeing_views,
                       "A silhouette ray's point is inside the visual hull only where at least "
                       "this many other views (or all, if fewer) see it (0: also where none does)")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
        app.add_option("--contour-fill-radius", o.contours.fill_radius_voxels,
                       "Add a silhouette point only where no fused point is this close (voxels)")
            ->check(CLI::PositiveNumber)
            ->capture_default_str();
        app.add_option("--voxel-size", o.fusion.voxel_size,
                       "Fusion voxel in metres (0: pixel size)")
            ->capture_default_str();
        app.add_option("--object-region", o.object_region,
                       "Where the object can be: cameras (inside the camera centres' hull), "
                       "none, or auto (cameras when the shoot has no masks)")
            ->check(CLI::IsMember({"auto", "cameras", "none"}))
            ->capture_default_str();
        app.add_option("--region-margin", o.region_margin,
                       "How far the object region reaches beyond the cameras' hull, as a share "
                       "of its width")
            ->check(CLI::Range(0.0, 2.0))
            ->capture_default_str();
        app.add_option("--poisson-depth", o.poisson.depth, "Poisson octree depth")
            ->capture_default_str();
        app.add_option("--poisson-trim", o.poisson.trim,
                       "Poisson density trim (an octree level; < 0: depth - 3, or 0 with "
                       "masks, whose visual hull trims instead)")
            ->capture_default_str();
        app.add_option("--poisson-threads", o.poisson.num_threads, "Threads for Poisson")
            ->capture_default_str();
        app.add_option("--colmap", o.poisson.colmap, "The colmap program")->capture_default_str();
        app.add_option("--faces", o.target_faces, "Decimate to this many faces")
            ->capture_default_str();
        app.add_option("--min-component-ratio", o.min_component_ratio,
                       "Keep pieces with at least this share of the largest piece's area")
            ->capture_default_str();
        app.add_flag("--trim-inside-hull", o.trim_inside_hull,
                     "With masks, trim Poisson's surface far from every point inside the "
                     "visual hull too (by default it stays there, closing what stereo missed)");
        app.add_option("--hull-margin", o.hull_margin_voxels,
                       "Test a face for the visual hull this far inward along its normal "
                       "(voxels)")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
        app.add_option("--smooth-iterations", o.refinement.smoothing.iterations,
                       "Taubin λ|μ smoothing steps after decimation (0: none)")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
        app.add_option("--silhouette-fit", o.refinement.silhouette_fit.iterations,
                       "Iterations moving contour vertices onto the masks' edges (0: none)")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
        app.add_option("--silhouette-grazing", o.refinement.silhouette_fit.grazing_deg,
                       "A vertex is on a view's contour when its normal is within this many "
                       "degrees of perpendicular to the ray")
            ->capture_default_str();
        app.add_option("--silhouette-spread", o.refinement.silhouette_fit.spread_steps,
                       "One-ring averaging steps that carry a contour vertex's move to its "
                       "neighbours")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
        app.add_option(
               "--silhouette-falloff", o.refinement.silhouette_fit.falloff_rings,
               "Carry the contour vertices' moves off the contours as a smooth field falling "
               "off over about this many rings (0: --silhouette-spread's plateau)")
            ->capture_default_str();
        app.add_flag("!--no-smooth-before-fit", o.refinement.smooth_before_fit,
                     "Smooth the surface only after the silhouette fit, not before it too");
        app.add_option("--bilateral-iterations", o.refinement.bilateral.normal_iterations,
                       "Bilateral face-normal filtering steps after decimation (0: none)")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
        app.add_option("--bilateral-vertex-iterations", o.refinement.bilateral.vertex_iterations,
                       "Vertex updates that follow the filtered normals")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
        app.add_option("--bilateral-sigma-r", o.refinement.bilateral.sigma_r,
                       "Bilateral filter's normal-difference width (|n_i - n_j|)")
            ->capture_default_str();
      },
      [&] {
        if (!o.import_mesh.empty()) {
          ImportMesh(o);
        } else {
          MeshFromPhotos(o);
        }
      });
}
