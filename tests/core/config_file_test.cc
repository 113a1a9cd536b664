// Configuration files: options from a CLI11 declaration, type checks and conversions, path
// resolution, errors naming file and key, and TOML text that reads back to the same values.
#include "relume/config.h"

#include <gtest/gtest.h>

#include "relume/error.h"
#include "relume/files.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

struct Declared {
  CLI::App app;
  int resolution = 1024;
  double cosine = 0.1;
  std::string method = "ibr", lights, workspace;
  std::vector<std::string> held_out;
  bool no_smith = false, force = false;

  Declared() {
    app.option_defaults()->always_capture_default();
    app.add_option("shoot", method, "positional");
    app.add_option("--workspace,-w", workspace, "not configurable");
    app.add_option("--resolution", resolution, "Atlas texels per side");
    app.add_option("--min-cosine", cosine, "Grazing limit");
    app.add_option("--method", method, "Method");
    app.add_option("--lights", lights, "Light file")->type_name("PATH");
    app.add_option("--hold-out", held_out, "Photos left out");
    app.add_flag("--no-smith", no_smith, "No Smith term");
    app.add_flag("--force", force, "not configurable");
  }
};

template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigFile, OptionsComeFromTheDeclaration) {
  Declared d;
  const std::vector<ConfigOption> options = ConfigurableOptions(d.app);
  std::vector<std::string> names;
  for (const ConfigOption& o : options) names.push_back(o.name);
  EXPECT_EQ(names, (std::vector<std::string>{"resolution", "min-cosine", "method", "lights",
                                             "hold-out", "no-smith"}));
  EXPECT_EQ(options[0].type, "int");
  EXPECT_EQ(options[0].default_value, 1024);
  EXPECT_EQ(options[1].type, "float");
  EXPECT_DOUBLE_EQ(options[1].default_value.get<double>(), 0.1);
  EXPECT_EQ(options[2].default_value, "ibr");
  EXPECT_EQ(options[3].type, "path");
  EXPECT_TRUE(options[4].list);
  EXPECT_EQ(options[4].default_value, Json::array());
  EXPECT_EQ(options[5].type, "bool");
  EXPECT_EQ(options[5].default_value, false);
}

TEST(ConfigFile, ChecksTypesAndNamesTheFileAndKey) {
  Declared d;
  const auto options = ConfigurableOptions(d.app);
  const Json good = {{"resolution", 64},
                     {"min-cosine", 1},
                     {"lights", "l.json"},
                     {"hold-out", {"IMG_0001"}},
                     {"no-smith", true}};
  const Json checked = CheckConfigTable(good, options, "separate", "shoot/relume.toml", "/base");
  EXPECT_EQ(checked["resolution"], 64);
  EXPECT_TRUE(checked["min-cosine"].is_number_float());  // an integer for a float option
  EXPECT_EQ(checked["lights"], "/base/l.json");          // relative to the file's folder
  EXPECT_EQ(checked["hold-out"][0], "IMG_0001");

  const std::string unknown = ErrorOf([&] {
    CheckConfigTable({{"resolutoin", 64}}, options, "separate", "s/relume.toml", "");
  });
  EXPECT_NE(unknown.find("s/relume.toml"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("[separate] resolutoin"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("resolution"), std::string::npos) << unknown;  // lists the options
  for (const Json& bad : {Json{{"resolution", "big"}}, Json{{"resolution", 1.5}},
                          Json{{"no-smith", 1}}, Json{{"method", 3}}, Json{{"hold-out", "x"}}}) {
    const std::string e =
        ErrorOf([&] { CheckConfigTable(bad, options, "separate", "f.toml", ""); });
    EXPECT_NE(e.find("f.toml: [separate] " + bad.begin().key() + ": expected"), std::string::npos)
        << e;
  }
  EXPECT_NE(ErrorOf([&] { CheckConfigTable(Json(3), options, "fit", "f.toml", ""); }), "");
  // Options that say where a stage reads and writes are not settable.
  EXPECT_NE(ErrorOf([&] { CheckConfigTable({{"workspace", "x"}}, options, "s", "f", ""); }), "");
}

TEST(ConfigFile, TomlRoundTripAndParseErrors) {
  const fs::path dir = testing::TempDir("config_file");
  Declared d;
  Json options_of = Json::object();
  for (const ConfigOption& o : ConfigurableOptions(d.app)) {
    options_of["separate"].push_back(o.ToJson());
  }
  const Json config = {{"separate",
                        {{"resolution", 64},
                         {"min-cosine", 0.25},
                         {"method", "a \"q\" b"},
                         {"hold-out", {"x", "y"}},
                         {"no-smith", true}}}};
  const std::string text = ConfigToToml(config, {"separate"}, options_of, true);
  // Tables that are not a stage's, with sub-tables and keys that need quotes, read back too.
  const Json workflow = {
      {"workflow", {{"threads", 2}, {"fit", {{"mem_mb", 5}}}, {"odd key", "x"}}}};
  WriteTextFileAtomic(dir / "w.toml", ConfigToToml(workflow, {"workflow"}, Json::object(), false));
  EXPECT_EQ(ReadTomlFile(dir / "w.toml"), workflow) << ReadTextFile(dir / "w.toml");
  EXPECT_NE(text.find("# Atlas texels per side\nresolution = 64\n"), std::string::npos) << text;
  WriteTextFileAtomic(dir / "c.toml", text);
  EXPECT_EQ(ReadTomlFile(dir / "c.toml"), config);

  WriteTextFileAtomic(dir / "bad.toml", "[separate]\nresolution = = 3\n");
  const std::string e = ErrorOf([&] { ReadTomlFile(dir / "bad.toml"); });
  EXPECT_NE(e.find("bad.toml:2:"), std::string::npos) << e;
  EXPECT_NE(ErrorOf([&] { ReadTomlFile(dir / "missing.toml"); }).find("not found"),
            std::string::npos);
}

}  // namespace
}  // namespace relume
