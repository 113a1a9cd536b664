// Agisoft Metashape camera XML. A small XML reader is enough for this machine-written format
// (elements, attributes, text, comments, CDATA, the five named entities and numeric ones).
//
// Coordinate frames: a camera's <transform> maps camera to component (Metashape 2.x) or chunk
// coordinates; a <component>'s and the chunk's <transform> (rotation, translation, scale) map
// X -> scale * R * X + T onwards to world. The camera frame is x right, y down, z forward, as
// in OpenCV, so only the similarity has to be undone.
#include "relume/metashape.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <spdlog/spdlog.h>

#include "relume/error.h"
#include "relume/files.h"

namespace relume {
namespace {

struct XmlElement {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;
  std::string text;
  std::vector<XmlElement> children;
  int line = 0;

  const std::string* Attribute(std::string_view key) const {
    for (const auto& [k, v] : attributes) {
      if (k == key) return &v;
    }
    return nullptr;
  }
  const XmlElement* Child(std::string_view child_name) const {
    for (const auto& c : children) {
      if (c.name == child_name) return &c;
    }
    return nullptr;
  }
};

class XmlParser {
 public:
  XmlParser(std::string text, std::string path) : s_(std::move(text)), path_(std::move(path)) {
    for (size_t i = 0; i < s_.size(); ++i) {
      if (s_[i] == '\n') newlines_.push_back(i);
    }
  }

  XmlElement ParseDocument() {
    SkipMisc();
    if (!StartsWith("<")) Malformed("expected the root element");
    XmlElement root = ParseElement(0);
    SkipMisc();
    if (pos_ != s_.size()) Malformed("unexpected content after the root element");
    return root;
  }

 private:
  static constexpr int kMaxDepth = 64;  // Metashape nests a handful deep; bounds recursion.

  [[noreturn]] void Malformed(std::string_view what) const {
    Fail("{}:{}: malformed XML: {}", path_, LineAt(pos_), what);
  }
  int LineAt(size_t pos) const {
    return 1 + static_cast<int>(std::lower_bound(newlines_.begin(), newlines_.end(), pos) -
                                newlines_.begin());
  }
  bool StartsWith(std::string_view prefix) const {
    return s_.compare(pos_, prefix.size(), prefix) == 0;
  }
  void SkipPast(std::string_view terminator) {
    const size_t end = s_.find(terminator, pos_);
    if (end == std::string::npos) Malformed(fmt::format("missing '{}'", terminator));
    pos_ = end + terminator.size();
  }
  void SkipSpace() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  // Whitespace, the XML declaration, processing instructions, comments and DOCTYPE.
  void SkipMisc() {
    for (;;) {
      SkipSpace();
      if (StartsWith("<?")) {
        SkipPast("?>");
      } else if (StartsWith("<!--")) {
        SkipPast("-->");
      } else if (StartsWith("<!DOCTYPE")) {
        SkipPast(">");
      } else {
        return;
      }
    }
  }
  static bool IsNameChar(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' ||
           c == ':' || static_cast<unsigned char>(c) >= 0x80;
  }
  std::string ParseName() {
    const size_t start = pos_;
    while (pos_ < s_.size() && IsNameChar(s_[pos_])) ++pos_;
    if (pos_ == start) Malformed("expected a name");
    return s_.substr(start, pos_ - start);
  }
  void AppendDecoded(std::string_view raw, std::string* out) const {
    size_t i = 0;
    while (i < raw.size()) {
      if (raw[i] != '&') {
        out->push_back(raw[i++]);
        continue;
      }
      const size_t semi = raw.find(';', i);
      if (semi == std::string_view::npos || semi - i > 12) Malformed("bad entity reference");
      const std::string_view entity = raw.substr(i + 1, semi - i - 1);
      static const std::map<std::string_view, char> kNamed = {
          {"lt", '<'}, {"gt", '>'}, {"amp", '&'}, {"quot", '"'}, {"apos", '\''}};
      if (auto it = kNamed.find(entity); it != kNamed.end()) {
        out->push_back(it->second);
      } else if (entity.size() > 1 && entity[0] == '#') {
        const bool hex = entity[1] == 'x' || entity[1] == 'X';
        const std::string_view digits = entity.substr(hex ? 2 : 1);
        uint32_t code = 0;
        auto [p, ec] =
            std::from_chars(digits.data(), digits.data() + digits.size(), code, hex ? 16 : 10);
        if (ec != std::errc() || p != digits.data() + digits.size() || code == 0 ||
            code > 0x10FFFF) {
          Malformed("bad character reference");
        }
        AppendUtf8(code, out);
      } else {
        Malformed(fmt::format("unknown entity '&{};'", entity));
      }
      i = semi + 1;
    }
  }
  static void AppendUtf8(uint32_t c, std::string* out) {
    if (c < 0x80) {
      out->push_back(static_cast<char>(c));
    } else if (c < 0x800) {
      out->push_back(static_cast<char>(0xC0 | (c >> 6)));
      out->push_back(static_cast<char>(0x80 | (c & 0x3F)));
    } else if (c < 0x10000) {
      out->push_back(static_cast<char>(0xE0 | (c >> 12)));
      out->push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
      out->push_back(static_cast<char>(0x80 | (c & 0x3F)));
    } else {
      out->push_back(static_cast<char>(0xF0 | (c >> 18)));
      out->push_back(static_cast<char>(0x80 | ((c >> 12) & 0x3F)));
      out->push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
      out->push_back(static_cast<char>(0x80 | (c & 0x3F)));
    }
  }

  // At '<' of a start tag.
  XmlElement ParseElement(int depth) {
    if (depth > kMaxDepth) Malformed("elements nested too deeply");
    XmlElement e;
    e.line = LineAt(pos_);
    ++pos_;  // '<'
    e.name = ParseName();
    for (;;) {
      SkipSpace();
      if (pos_ >= s_.size()) Malformed(fmt::format("unterminated tag <{}>", e.name));
      if (StartsWith("/>")) {
        pos_ += 2;
        return e;
      }
      if (s_[pos_] == '>') {
        ++pos_;
        break;
      }
      std::string key = ParseName();
      SkipSpace();
      if (pos_ >= s_.size() || s_[pos_] != '=') Malformed("expected '=' after attribute name");
      ++pos_;
      SkipSpace();
      if (pos_ >= s_.size() || (s_[pos_] != '"' && s_[pos_] != '\'')) {
        Malformed("expected a quoted attribute value");
      }
      const char quote = s_[pos_++];
      const size_t end = s_.find(quote, pos_);
      if (end == std::string::npos) Malformed("unterminated attribute value");
      std::string value;
      AppendDecoded(std::string_view(s_).substr(pos_, end - pos_), &value);
      pos_ = end + 1;
      e.attributes.emplace_back(std::move(key), std::move(value));
    }
    // Content until the matching end tag.
    for (;;) {
      if (pos_ >= s_.size())
        Malformed(fmt::format("<{}> (line {}) is never closed", e.name, e.line));
      if (StartsWith("</")) {
        pos_ += 2;
        const std::string closing = ParseName();
        if (closing != e.name) {
          Malformed(fmt::format("</{}> closes <{}> from line {}", closing, e.name, e.line));
        }
        SkipSpace();
        if (pos_ >= s_.size() || s_[pos_] != '>') Malformed("expected '>'");
        ++pos_;
        return e;
      }
      if (StartsWith("<!--")) {
        SkipPast("-->");
      } else if (StartsWith("<![CDATA[")) {
        const size_t start = pos_ + 9;
        SkipPast("]]>");
        e.text.append(s_, start, pos_ - 3 - start);
      } else if (StartsWith("<?")) {
        SkipPast("?>");
      } else if (s_[pos_] == '<') {
        e.children.push_back(ParseElement(depth + 1));
      } else {
        const size_t end = std::min(s_.find('<', pos_), s_.size());
        AppendDecoded(std::string_view(s_).substr(pos_, end - pos_), &e.text);
        pos_ = end;
      }
    }
  }

  std::string s_;
  std::string path_;
  std::vector<size_t> newlines_;  // offsets, for line numbers in messages
  size_t pos_ = 0;
};

// ---------------------------------------------------------------------------------------------

class Reader {
 public:
  explicit Reader(const std::filesystem::path& path) : path_(path.string()) {}

  std::string Where(const XmlElement& e) const { return fmt::format("{}:{}", path_, e.line); }

  std::vector<double> Numbers(const XmlElement& e, size_t expected) const {
    std::vector<double> values;
    const char* p = e.text.data();
    const char* end = p + e.text.size();
    for (;;) {
      while (p < end && std::isspace(static_cast<unsigned char>(*p))) ++p;
      if (p == end) break;
      double v = 0;
      auto [next, ec] = std::from_chars(p, end, v);
      if (ec != std::errc() || !std::isfinite(v)) {
        Fail("{}: <{}> holds a bad number near '{}'", Where(e), e.name,
             std::string_view(p, std::min<size_t>(end - p, 20)));
      }
      values.push_back(v);
      p = next;
    }
    if (values.size() != expected) {
      Fail("{}: <{}> needs {} numbers, has {}", Where(e), e.name, expected, values.size());
    }
    return values;
  }

  double Number(const XmlElement& parent, std::string_view child, double fallback) const {
    const XmlElement* c = parent.Child(child);
    return c == nullptr ? fallback : Numbers(*c, 1)[0];
  }

  int IntAttribute(const XmlElement& e, std::string_view key) const {
    const std::string* v = e.Attribute(key);
    if (v == nullptr) Fail("{}: <{}> has no '{}' attribute", Where(e), e.name, key);
    int value = 0;
    auto [p, ec] = std::from_chars(v->data(), v->data() + v->size(), value);
    if (ec != std::errc() || p != v->data() + v->size()) {
      Fail("{}: <{}> has a bad '{}' attribute '{}'", Where(e), e.name, key, *v);
    }
    return value;
  }

  // X -> scale * R * X + T from a <transform> with <rotation>, <translation>, <scale>.
  glm::dmat4 Similarity(const XmlElement& transform) const {
    glm::dmat4 m(1.0);
    if (const XmlElement* r = transform.Child("rotation")) {
      const auto v = Numbers(*r, 9);
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) m[j][i] = v[3 * i + j];
      }
      CheckRotation(glm::dmat3(m), *r);
    }
    const double scale = Number(transform, "scale", 1.0);
    if (!(scale > 0)) Fail("{}: transform scale {} must be positive", Where(transform), scale);
    for (int j = 0; j < 3; ++j) m[j] *= scale;
    if (const XmlElement* t = transform.Child("translation")) {
      const auto v = Numbers(*t, 3);
      m[3] = glm::dvec4(v[0], v[1], v[2], 1.0);
    }
    return m;
  }

  void CheckRotation(const glm::dmat3& r, const XmlElement& e) const {
    const glm::dmat3 should_be_identity = glm::transpose(r) * r;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        if (std::abs(should_be_identity[i][j] - (i == j ? 1.0 : 0.0)) > 1e-4) {
          Fail("{}: <{}> is not a rotation", Where(e), e.name);
        }
      }
    }
    if (glm::determinant(r) < 0) Fail("{}: <{}> is a reflection", Where(e), e.name);
  }

  // Returns false (with a reason) for sensors whose cameras cannot be used.
  bool SensorIntrinsics(const XmlElement& sensor, Intrinsics* out, std::string* why) const {
    if (const std::string* type = sensor.Attribute("type"); type != nullptr && *type != "frame") {
      *why = fmt::format("sensor type '{}' is not a frame camera", *type);
      return false;
    }
    const XmlElement* calibration = nullptr;
    for (const auto& c : sensor.children) {
      if (c.name != "calibration") continue;
      const std::string* cls = c.Attribute("class");
      if (calibration == nullptr || (cls != nullptr && *cls == "adjusted")) calibration = &c;
    }
    if (calibration == nullptr) {
      *why = "the sensor has no calibration";
      return false;
    }
    if (const std::string* type = calibration->Attribute("type");
        type != nullptr && *type != "frame") {
      *why = fmt::format("calibration type '{}' is not a frame camera", *type);
      return false;
    }
    const XmlElement* resolution = calibration->Child("resolution");
    if (resolution == nullptr) resolution = sensor.Child("resolution");
    if (resolution == nullptr) Fail("{}: sensor without <resolution>", Where(sensor));
    Intrinsics& in = *out;
    in.width = IntAttribute(*resolution, "width");
    in.height = IntAttribute(*resolution, "height");
    const XmlElement* f = calibration->Child("f");
    if (f == nullptr) Fail("{}: <calibration> without <f>", Where(*calibration));
    const double focal = Numbers(*f, 1)[0];
    // u = w/2 + cx + x'(f + b1) + y' b2,  v = h/2 + cy + y' f  (Metashape manual, appendix C).
    in.fx = focal + Number(*calibration, "b1", 0);
    in.fy = focal;
    in.cx = in.width / 2.0 + Number(*calibration, "cx", 0);
    in.cy = in.height / 2.0 + Number(*calibration, "cy", 0);
    in.k1 = Number(*calibration, "k1", 0);
    in.k2 = Number(*calibration, "k2", 0);
    in.k3 = Number(*calibration, "k3", 0);
    // Metashape's P1 multiplies (r^2 + 2x^2), which is OpenCV's p2, and vice versa.
    in.p1 = Number(*calibration, "p2", 0);
    in.p2 = Number(*calibration, "p1", 0);
    for (const char* unsupported : {"b2", "k4", "p3", "p4"}) {
      if (const double v = Number(*calibration, unsupported, 0); v != 0) {
        spdlog::warn("{}: ignoring Metashape calibration term {} = {} (not in relume's model)",
                     Where(*calibration), unsupported, v);
      }
    }
    in.Check(Where(sensor));
    return true;
  }

  // World-from-camera similarity -> relume's rigid world-to-camera pose (the camera frame's
  // scale does not change projections, so it is dropped and depths come out in world units).
  void SetPose(const glm::dmat4& world_from_camera, const XmlElement& e, Camera* cam) const {
    const glm::dmat3 linear(world_from_camera);
    const double det = glm::determinant(linear);
    if (!(det > 0)) Fail("{}: camera transform is degenerate or mirrored", Where(e));
    const glm::dmat3 rotation = linear / std::cbrt(det);
    CheckRotation(rotation, e);
    cam->R = glm::transpose(rotation);
    cam->t = -(cam->R * glm::dvec3(world_from_camera[3]));
  }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

void CollectCameras(const XmlElement& e, std::vector<const XmlElement*>* out) {
  for (const auto& c : e.children) {
    if (c.name == "camera") {
      out->push_back(&c);
    } else if (c.name == "group") {  // camera folders in the Workspace pane
      CollectCameras(c, out);
    }
  }
}

std::string ListSome(const std::vector<std::string>& names) {
  constexpr size_t kShown = 5;
  std::string s;
  for (size_t i = 0; i < std::min(names.size(), kShown); ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > kShown) s += fmt::format(", ... ({} more)", names.size() - kShown);
  return s;
}

}  // namespace

CameraSet ReadMetashapeXml(const std::filesystem::path& path) {
  const Reader reader(path);
  const XmlElement root = XmlParser(ReadTextFile(path), path.string()).ParseDocument();
  const XmlElement* chunk = root.name == "chunk" ? &root : root.Child("chunk");
  if (chunk == nullptr) Fail("{}: no <chunk> (not a Metashape camera export?)", path.string());
  if (root.name == "document") {
    const auto chunks = std::count_if(root.children.begin(), root.children.end(),
                                      [](const XmlElement& c) { return c.name == "chunk"; });
    if (chunks > 1) spdlog::warn("{}: {} chunks; reading the first", path.string(), chunks);
  }

  const glm::dmat4 world_from_chunk =
      chunk->Child("transform") ? reader.Similarity(*chunk->Child("transform")) : glm::dmat4(1.0);

  std::map<int, glm::dmat4> chunk_from_component;
  if (const XmlElement* components = chunk->Child("components")) {
    for (const auto& c : components->children) {
      if (c.name != "component" || c.Child("transform") == nullptr) continue;
      chunk_from_component[reader.IntAttribute(c, "id")] = reader.Similarity(*c.Child("transform"));
    }
  }

  struct SensorInfo {
    bool usable = false;
    Intrinsics intrinsics;
    std::string why;
  };
  std::map<int, SensorInfo> sensors;
  if (const XmlElement* list = chunk->Child("sensors")) {
    for (const auto& s : list->children) {
      if (s.name != "sensor") continue;
      SensorInfo info;
      info.usable = reader.SensorIntrinsics(s, &info.intrinsics, &info.why);
      if (!sensors.emplace(reader.IntAttribute(s, "id"), info).second) {
        Fail("{}: sensor id {} appears twice", reader.Where(s), reader.IntAttribute(s, "id"));
      }
    }
  }

  const XmlElement* camera_list = chunk->Child("cameras");
  if (camera_list == nullptr) Fail("{}: the chunk has no <cameras>", path.string());
  std::vector<const XmlElement*> elements;
  CollectCameras(*camera_list, &elements);

  CameraSet result;
  std::set<std::string> labels;
  std::vector<std::string> unaligned;
  std::map<std::string, std::vector<std::string>> unusable;  // reason -> labels
  for (const XmlElement* e : elements) {
    const std::string* label = e->Attribute("label");
    if (label == nullptr || label->empty()) Fail("{}: <camera> without a label", reader.Where(*e));
    const XmlElement* transform = e->Child("transform");
    if (transform == nullptr) {
      unaligned.push_back(*label);
      continue;
    }
    const int sensor_id = reader.IntAttribute(*e, "sensor_id");
    const auto sensor = sensors.find(sensor_id);
    if (sensor == sensors.end()) {
      Fail("{}: camera '{}' uses sensor {}, which is not defined", reader.Where(*e), *label,
           sensor_id);
    }
    if (!sensor->second.usable) {
      unusable[sensor->second.why].push_back(*label);
      continue;
    }
    const auto v = reader.Numbers(*transform, 16);
    glm::dmat4 chunk_from_camera;
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) chunk_from_camera[j][i] = v[4 * i + j];
    }
    if (v[12] != 0 || v[13] != 0 || v[14] != 0 || v[15] != 1) {
      Fail("{}: camera '{}' transform's last row is not 0 0 0 1", reader.Where(*transform), *label);
    }
    if (e->Attribute("component_id") != nullptr) {
      const auto component = chunk_from_component.find(reader.IntAttribute(*e, "component_id"));
      if (component != chunk_from_component.end()) {
        chunk_from_camera = component->second * chunk_from_camera;
      }
    }
    if (!labels.insert(*label).second) {
      Fail("{}: camera label '{}' appears twice", reader.Where(*e), *label);
    }
    Camera cam;
    cam.image_name = *label;
    cam.intrinsics = sensor->second.intrinsics;
    reader.SetPose(world_from_chunk * chunk_from_camera, *transform, &cam);
    result.cameras.push_back(std::move(cam));
  }

  if (!unaligned.empty()) {
    spdlog::warn("{}: skipping {} camera(s) that Metashape did not align: {}", path.string(),
                 unaligned.size(), ListSome(unaligned));
  }
  for (const auto& [why, names] : unusable) {
    spdlog::warn("{}: skipping {} camera(s) because {}: {}", path.string(), names.size(), why,
                 ListSome(names));
  }
  if (result.cameras.empty()) Fail("{}: no aligned cameras", path.string());
  return result;
}

}  // namespace relume
