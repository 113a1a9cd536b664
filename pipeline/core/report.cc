#include "relume/report.h"

#include <chrono>
#include <cmath>
#include <ctime>

#include <spdlog/spdlog.h>

#include "relume/error.h"
#include "relume/files.h"

namespace relume {

namespace fs = std::filesystem;
using report::Escape;
using report::Num;

void ReportOptions::Check() const {
  if (thumbnail_width < 16 || thumbnail_width > 1024)
    Fail("--thumbnail-width must be in [16, 1024]");
  if (render_width < 32 || render_width > 4096) Fail("--render-width must be in [32, 4096]");
  if (prediction_max_size < 0) Fail("--prediction-max-size must be 0 (photo size) or positive");
  if (pixel_samples < 1 || pixel_samples > 256) Fail("--pixel-samples must be in [1, 256]");
  if (coverage_min_photos < 1) Fail("--coverage-min-photos must be at least 1");
  if (!(coverage_min_spread_deg >= 0 && coverage_min_spread_deg < 90)) {
    Fail("--coverage-min-spread must be in [0, 90) degrees");
  }
  if (!(coverage_peak_deg > 0 && coverage_peak_deg < 90)) {
    Fail("--coverage-peak must be in (0, 90) degrees");
  }
}

namespace {

const std::vector<std::string>& StageFolders() {
  static const std::vector<std::string> folders = {"sfm", "mesh",   "separate",
                                                   "fit", "bundle", "relight"};
  return folders;
}

// The sfm stage hashes SHOOT/shoot.json among its inputs; its path names the shoot.
fs::path RecordedShoot(const Json& sfm_record) {
  if (!sfm_record.contains("inputs") || !sfm_record["inputs"].is_object()) return {};
  for (const auto& [path, hash] : sfm_record["inputs"].items()) {
    const fs::path p(path);
    if (p.filename() == "shoot.json") return p.parent_path();
  }
  return {};
}

// When a record was written (its file time), as UTC.
std::string FileTimeUtc(const fs::path& path) {
  std::error_code ec;
  const auto time = fs::last_write_time(path, ec);
  if (ec) return "";
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::file_clock::to_sys(time));
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return text;
}

}  // namespace

ReportContext LoadReportContext(const ReportOptions& options, const fs::path& out) {
  options.Check();
  ReportContext ctx;
  ctx.options = options;
  ctx.out = out;
  if (!fs::is_directory(options.workspace)) {
    Fail("{}: workspace not found", options.workspace.string());
  }
  for (const std::string& folder : StageFolders()) {
    const fs::path record = options.workspace / folder / "record.json";
    if (fs::exists(record)) ctx.records[folder] = ReadJsonFile(record);
  }
  if (ctx.records.empty()) {
    Fail("{}: no stage has run in this workspace (no */record.json); run `relume run` first",
         options.workspace.string());
  }

  fs::path shoot_dir = options.shoot;
  if (shoot_dir.empty() && ctx.HasRecord("sfm")) shoot_dir = RecordedShoot(ctx.records["sfm"]);
  if (shoot_dir.empty()) {
    ctx.shoot_problem = "the shoot folder is not known (the sfm stage has not run; pass --shoot)";
  } else {
    try {
      ctx.shoot = LoadShoot(shoot_dir);
    } catch (const Error& e) {
      ctx.shoot_problem = e.what();
    }
  }

  const fs::path separate_cameras = ctx.Stage("separate") / "cameras.json";
  const fs::path sfm_cameras = ctx.Stage("sfm") / "cameras.json";
  if (ctx.HasRecord("separate") && fs::exists(separate_cameras)) {
    ctx.cameras = ReadCamerasJson(separate_cameras);
  } else if (ctx.HasRecord("sfm") && fs::exists(sfm_cameras)) {
    ctx.cameras = ReadCamerasJson(sfm_cameras);
  }
  const fs::path holdout = ctx.Stage("separate") / "holdout.json";
  if (ctx.HasRecord("separate") && fs::exists(holdout)) {
    const Json json = ReadJsonFile(holdout);
    const Json& list = RequireField(json, "held_out", holdout.string());
    if (!list.is_array())
      Fail("{}: \"held_out\" must be an array of photo names", holdout.string());
    for (const Json& name : list) {
      if (!name.is_string()) Fail("{}: \"held_out\" holds a non-string entry", holdout.string());
      ctx.held_out.push_back(name.get<std::string>());
    }
  }
  return ctx;
}

report::Section RunSection(const ReportContext& ctx, Json* json) {
  report::Section s{"run", "Run", ""};
  std::vector<std::vector<std::string>> rows;
  Json stages = Json::object();
  std::string parameters;
  for (const std::string& folder : StageFolders()) {
    if (!ctx.HasRecord(folder)) {
      rows.push_back({Escape(folder), "not run", "", "", ""});
      continue;
    }
    const Json& r = ctx.records[folder];
    const double seconds = r.value("seconds", std::nan(""));
    const double memory = r.value("peak_memory_mib", std::nan(""));
    const std::string stage = r.value("stage", folder);
    const std::string finished = FileTimeUtc(ctx.Stage(folder) / "record.json");
    rows.push_back({Escape(stage), "done", Num(seconds, 1), Num(memory, 0), Escape(finished)});
    stages[folder] = {{"seconds", seconds}, {"peak_memory_mib", memory}};
    parameters += "<h3>" + Escape(stage) + "</h3><pre>" +
                  Escape(r.value("parameters", Json::object()).dump(2)) + "</pre><pre>" +
                  Escape(r.value("summary", Json::object()).dump(2)) + "</pre>\n";
  }
  s.html += report::Table({"stage", "state", "seconds", "peak memory (MiB)", "finished"}, rows);
  std::string colmap = "not used (cameras imported)";
  if (ctx.HasRecord("sfm")) {
    const Json summary = ctx.records["sfm"].value("summary", Json::object());
    if (summary.value("source", "") == "colmap") {
      colmap = summary.value("colmap_version", std::string("used; version not recorded"));
    }
  } else {
    colmap = "sfm has not run";
  }
  s.html +=
      report::KeyValues({{"relume", Escape(RELUME_VERSION)},
                         {"COLMAP", Escape(colmap)},
                         {"workspace", Escape(fs::absolute(ctx.options.workspace).string())}});
  s.html +=
      "<details><summary>All parameters and summaries</summary>" + parameters + "</details>\n";
  *json = {{"stages", stages}, {"relume_version", RELUME_VERSION}, {"colmap", colmap}};
  return s;
}

Json WriteReport(const ReportOptions& options, const fs::path& out) {
  fs::create_directories(out);
  const ReportContext ctx = LoadReportContext(options, out);
  Json json = {{"format", "relume-report"},
               {"schema_version", 1},
               {"workspace", fs::absolute(options.workspace).string()}};
  if (ctx.shoot) json["shoot"] = fs::absolute(ctx.shoot->root).string();
  std::vector<report::Section> sections;
  using Builder = report::Section (*)(const ReportContext&, Json*);
  const std::vector<std::pair<const char*, Builder>> builders = {
      {"shoot", ShootSection}, {"geometry", GeometrySection},     {"coverage", CoverageSection},
      {"fit", FitSection},     {"prediction", PredictionSection}, {"run", RunSection}};
  for (const auto& [name, build] : builders) {
    spdlog::info("report: {}", name);
    Json part = Json::object();
    sections.push_back(build(ctx, &part));
    json[name] = part;
  }
  const std::string subtitle = ctx.shoot
                                   ? "Shoot " + fs::absolute(ctx.shoot->root).string() +
                                         ", workspace " + fs::absolute(options.workspace).string()
                                   : "Workspace " + fs::absolute(options.workspace).string();
  WriteTextFileAtomic(out / "index.html",
                      report::Page("relume validation report", subtitle, sections));
  WriteJsonFileAtomic(out / "report.json", json);
  return json;
}

}  // namespace relume
