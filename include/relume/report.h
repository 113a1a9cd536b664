// `relume report WS`: the dataset validation report a photographer or curator reads after a
// shoot (index.html with PNGs beside it, report.json with the numbers). Each section reads
// what its stage left in the workspace and says plainly when that stage has not run.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "relume/camera.h"
#include "relume/json_io.h"
#include "relume/report_html.h"
#include "relume/shoot.h"

namespace relume {

struct ReportOptions {
  std::filesystem::path workspace;
  std::filesystem::path shoot;  // empty: the shoot the sfm stage recorded
  int thumbnail_width = 160;    // contact sheet cells
  int render_width = 480;       // geometry / coverage renderings
  int prediction_max_size = 0;  // long side of the held-out renderings; 0: photo size
  int pixel_samples = 4;        // per pixel, in the held-out renderings
  // Under-sampling flags (the paper's aliasing warning): fewer photos than this, or halfway
  // vectors within a narrower cone (half-angle, degrees), are too few for reliable relighting.
  int coverage_min_photos = 5;
  double coverage_min_spread_deg = 10.0;
  // A texel no photo saw with its halfway vector within this angle of the normal has had its
  // highlight only guessed at.
  double coverage_peak_deg = 20.0;

  void Check() const;
};

// What the sections share: the workspace's records and the shoot.
struct ReportContext {
  ReportOptions options;
  std::filesystem::path out;  // where images and index.html go
  std::optional<Shoot> shoot;
  std::string shoot_problem;          // why `shoot` is missing
  std::optional<CameraSet> cameras;   // separate's (all photos) or sfm's
  std::vector<std::string> held_out;  // photos separate left out
  Json records = Json::object();      // stage folder -> record.json

  std::filesystem::path Stage(const std::string& folder) const {
    return options.workspace / folder;
  }
  bool HasRecord(const std::string& folder) const { return records.contains(folder); }
};

// Reads the records, finds the shoot and the cameras.
ReportContext LoadReportContext(const ReportOptions& options, const std::filesystem::path& out);

// Each section writes its images into ctx.out and fills `json` with its numbers.
report::Section ShootSection(const ReportContext& ctx, Json* json);
report::Section GeometrySection(const ReportContext& ctx, Json* json);
report::Section CoverageSection(const ReportContext& ctx, Json* json);
report::Section FitSection(const ReportContext& ctx, Json* json);
report::Section PredictionSection(const ReportContext& ctx, Json* json);
report::Section RunSection(const ReportContext& ctx, Json* json);

// Every section into `out`/index.html and `out`/report.json; returns report.json's content.
Json WriteReport(const ReportOptions& options, const std::filesystem::path& out);

}  // namespace relume
