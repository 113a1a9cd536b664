#include "relume/config.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <functional>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "relume/error.h"
#include "relume/files.h"

namespace relume {

namespace fs = std::filesystem;

namespace {

// Where a stage reads and writes and how it runs: decided by whoever invokes it, not by a
// shoot's configuration.
const std::set<std::string>& NotConfigurable() {
  static const std::set<std::string> names = {"help",   "version", "config",
                                              "force",  "threads", "workspace",
                                              "bundle", "out",     "print-defaults"};
  return names;
}

std::string TypeOf(const CLI::Option& option) {
  if (option.get_expected_max() == 0) return "bool";
  std::string t = option.get_type_name();
  t = t.substr(0, t.find_first_of(": "));
  if (t == "INT") return "int";
  if (t == "UINT") return "uint";
  if (t == "FLOAT") return "float";
  if (t == "PATH") return "path";
  return "string";
}

// A CLI11 default string ("1024", "0.5", "[a,b]", "") as the option's JSON type.
Json ParseDefault(const std::string& text, const std::string& type, bool list) {
  if (type == "bool") return text == "true" || text == "1";
  auto scalar = [&](const std::string& s) -> Json {
    try {
      if (type == "int") return std::stoll(s);
      if (type == "uint") return std::stoull(s);
      if (type == "float") return std::stod(s);
    } catch (const std::exception&) {
      return nullptr;  // no usable default (e.g. not captured)
    }
    return s;
  };
  if (!list) return text.empty() && type != "string" && type != "path" ? Json() : scalar(text);
  Json out = Json::array();
  std::string inner = text;
  if (inner.size() >= 2 && inner.front() == '[' && inner.back() == ']') {
    inner = inner.substr(1, inner.size() - 2);
  }
  std::stringstream ss(inner);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(scalar(item));
  }
  return out;
}

Json TomlToJson(const toml::node& node, const fs::path& file) {
  if (const auto* t = node.as_table()) {
    Json out = Json::object();
    for (const auto& [key, value] : *t) out[std::string(key.str())] = TomlToJson(value, file);
    return out;
  }
  if (const auto* a = node.as_array()) {
    Json out = Json::array();
    for (const toml::node& value : *a) out.push_back(TomlToJson(value, file));
    return out;
  }
  if (const auto* v = node.as_integer()) return v->get();
  if (const auto* v = node.as_floating_point()) return v->get();
  if (const auto* v = node.as_boolean()) return v->get();
  if (const auto* v = node.as_string()) return v->get();
  Fail("{}:{}: dates and times are not relume configuration values", file.string(),
       node.source().begin.line);
}

const char* TomlTypeName(const Json& v) {
  if (v.is_boolean()) return "a boolean";
  if (v.is_number_integer()) return "an integer";
  if (v.is_number()) return "a float";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "a table";
  return "nothing";
}

// One value of `option` (a list's element when `list` holds), checked and converted.
Json CheckValue(const Json& value, const ConfigOption& option, const std::string& where,
                const fs::path& base_dir) {
  const std::string& type = option.type;
  auto wrong = [&](const char* expected) {
    Fail("{}: expected {}, found {} ({})", where, expected, TomlTypeName(value), value.dump());
  };
  if (type == "bool") {
    if (!value.is_boolean()) wrong("true or false");
    return value;
  }
  if (type == "int" || type == "uint") {
    if (!value.is_number_integer()) wrong("an integer");
    if (type == "uint" && value.get<int64_t>() < 0) wrong("a non-negative integer");
    return value;
  }
  if (type == "float") {
    if (!value.is_number()) wrong("a number");
    return value.get<double>();
  }
  if (!value.is_string()) wrong("a string");
  if (type == "path" && !base_dir.empty()) {
    const std::string s = value.get<std::string>();
    if (!s.empty() && fs::path(s).is_relative()) return (base_dir / s).lexically_normal().string();
  }
  return value;
}

// `value` as command-line text.
std::string ArgumentText(const Json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_float()) return fmt::format("{}", value.get<double>());
  return value.dump();
}

// The value following `--config` (or after `--config=`), empty when there is none.
std::string ConfigPath(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--config") == 0) {
      if (i + 1 >= argc) Fail("--config needs a file");
      return argv[i + 1];
    }
    if (std::strncmp(argv[i], "--config=", 9) == 0) return argv[i] + 9;
  }
  return "";
}

bool GivenOnCommandLine(const std::string& name, int argc, char** argv) {
  const std::string flag = "--" + name;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == flag || a.rfind(flag + "=", 0) == 0) return true;
  }
  return false;
}

// A bare TOML key when it is one, else a quoted one.
std::string TomlKey(const std::string& key) {
  const bool bare = !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
  });
  return bare ? key : Json(key).dump();
}

Json& ActiveConfig() {
  static Json active = Json::object();
  return active;
}

}  // namespace

Json ConfigOption::ToJson() const {
  return {{"name", name},
          {"type", type},
          {"list", list},
          {"default", default_value},
          {"description", description}};
}

ConfigOption ConfigOption::FromJson(const Json& json) {
  ConfigOption o;
  o.name = json.at("name").get<std::string>();
  o.type = json.at("type").get<std::string>();
  o.list = json.value("list", false);
  o.default_value = json.value("default", Json());
  o.description = json.value("description", "");
  return o;
}

std::vector<ConfigOption> ConfigurableOptions(const CLI::App& app) {
  std::vector<ConfigOption> out;
  for (const CLI::Option* option : app.get_options()) {
    if (option->get_positional() || option->get_lnames().empty()) continue;
    const std::string name = option->get_lnames().front();
    if (NotConfigurable().count(name)) continue;
    ConfigOption o;
    o.name = name;
    o.type = TypeOf(*option);
    o.list = option->get_expected_max() > 1;
    o.default_value = ParseDefault(option->get_default_str(), o.type, o.list);
    o.description = option->get_description();
    out.push_back(std::move(o));
  }
  return out;
}

Json ReadTomlFile(const fs::path& path) {
  if (!fs::is_regular_file(path)) Fail("{}: configuration file not found", path.string());
  try {
    return TomlToJson(toml::parse(ReadTextFile(path), path.string()), path);
  } catch (const toml::parse_error& e) {
    Fail("{}:{}:{}: {}", path.string(), e.source().begin.line, e.source().begin.column,
         e.description());
  }
}

Json CheckConfigTable(const Json& table, const std::vector<ConfigOption>& options,
                      const std::string& stage, const fs::path& file, const fs::path& base_dir) {
  if (!table.is_object()) {
    Fail("{}: {} must be a table ([{}]), found {}", file.string(), stage, stage,
         TomlTypeName(table));
  }
  Json out = Json::object();
  for (const auto& [key, value] : table.items()) {
    const auto it = std::find_if(options.begin(), options.end(),
                                 [&](const ConfigOption& o) { return o.name == key; });
    if (it == options.end()) {
      std::string names;
      for (const ConfigOption& o : options) names += (names.empty() ? "" : ", ") + o.name;
      Fail("{}: [{}] {}: no such option of {} (its options: {})", file.string(), stage, key, stage,
           names.empty() ? "none" : names);
    }
    const std::string where = fmt::format("{}: [{}] {}", file.string(), stage, key);
    if (it->list) {
      if (!value.is_array()) {
        Fail("{}: expected an array, found {} ({})", where, TomlTypeName(value), value.dump());
      }
      Json list = Json::array();
      for (const Json& v : value) list.push_back(CheckValue(v, *it, where, base_dir));
      out[key] = list;
    } else {
      out[key] = CheckValue(value, *it, where, base_dir);
    }
  }
  return out;
}

std::string ConfigToToml(const Json& config, const std::vector<std::string>& stage_order,
                         const Json& options_of, bool comments) {
  std::ostringstream out;
  bool first = true;
  // One table: its values (declared options first, in order), then its sub-tables.
  std::function<void(const std::string&, const Json&, const Json&)> table_text =
      [&](const std::string& name, const Json& table, const Json& options) {
        out << (first ? "" : "\n") << "[" << name << "]\n";
        first = false;
        std::set<std::string> written;
        auto write = [&](const std::string& key, const Json& value, const std::string& text) {
          written.insert(key);
          if (value.is_null() || value.is_object()) return;  // null: no default
          if (comments && !text.empty()) out << "# " << text << "\n";
          // JSON scalars and arrays of them are valid TOML values (strings: basic strings).
          out << TomlKey(key) << " = " << value.dump() << "\n";
        };
        for (const Json& o : options) {
          const std::string key = o.at("name");
          if (table.contains(key)) write(key, table.at(key), o.value("description", ""));
        }
        for (const auto& [key, value] : table.items()) {
          if (!written.count(key)) write(key, value, "");
        }
        for (const auto& [key, value] : table.items()) {
          if (value.is_object()) table_text(name + "." + TomlKey(key), value, Json::array());
        }
      };
  for (const std::string& stage : stage_order) {
    if (!config.contains(stage)) continue;
    table_text(TomlKey(stage), config.at(stage),
               options_of.contains(stage) ? options_of.at(stage) : Json::array());
  }
  return out.str();
}

bool WantsPrintDefaults(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--print-defaults") == 0) return true;
  }
  return false;
}

Json DescribeStage(const std::string& stage, const CLI::App& app) {
  Json options = Json::array();
  for (const ConfigOption& o : ConfigurableOptions(app)) options.push_back(o.ToJson());
  return {{"stage", stage}, {"options", options}};
}

std::vector<std::string> StageConfigArguments(const std::string& stage, const CLI::App& app,
                                              int argc, char** argv) {
  ActiveConfig() = Json::object();
  const std::string file = ConfigPath(argc, argv);
  if (file.empty()) return {};
  const Json config = ReadTomlFile(file);
  if (!config.contains(stage)) return {};
  const std::vector<ConfigOption> options = ConfigurableOptions(app);
  const Json table =
      CheckConfigTable(config.at(stage), options, stage, file, fs::absolute(file).parent_path());
  std::vector<std::string> args;
  for (const ConfigOption& o : options) {
    if (!table.contains(o.name) || GivenOnCommandLine(o.name, argc, argv)) continue;
    const Json& value = table.at(o.name);
    if (o.type != "path") ActiveConfig()[o.name] = value;
    if (o.type == "bool") {
      if (value.get<bool>()) args.push_back("--" + o.name);
    } else if (o.list) {
      for (const Json& v : value) args.insert(args.end(), {"--" + o.name, ArgumentText(v)});
    } else if (!(o.type == "path" && value.get<std::string>().empty())) {  // "" = unset
      args.insert(args.end(), {"--" + o.name, ArgumentText(value)});
    }
  }
  return args;
}

const Json& ActiveStageConfig() { return ActiveConfig(); }

}  // namespace relume
