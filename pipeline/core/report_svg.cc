#include "relume/report_svg.h"

#include <algorithm>
#include <cmath>

#include <spdlog/fmt/fmt.h>

#include "relume/report_html.h"

namespace relume::report {

std::string Histogram(const std::vector<double>& values, const HistogramSpec& spec) {
  const int w = 360, h = 200, left = 48, right = 12, top = 24, bottom = 38;
  const int pw = w - left - right, ph = h - top - bottom;
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\">"
      "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>"
      "<text x=\"{}\" y=\"15\" font-weight=\"bold\">{}</text>",
      w, h, w, h, left, Escape(spec.title));
  std::vector<size_t> counts(std::max(spec.bins, 1), 0);
  size_t finite = 0;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    ++finite;
    const double f = (v - spec.lo) / (spec.hi - spec.lo);
    const int b = std::clamp(int(std::floor(f * counts.size())), 0, int(counts.size()) - 1);
    ++counts[b];
  }
  if (finite == 0) {
    return svg + fmt::format("<text x=\"{}\" y=\"{}\" fill=\"#777\">no values</text></svg>",
                             left + 10, top + ph / 2);
  }
  const size_t peak = *std::max_element(counts.begin(), counts.end());
  const double bw = double(pw) / counts.size();
  for (size_t b = 0; b < counts.size(); ++b) {
    const double bh = ph * double(counts[b]) / double(peak);
    svg += fmt::format(
        "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" "
        "fill=\"{}\"/>",
        left + b * bw, top + ph - bh, std::max(bw - 0.5, 0.5), bh, spec.colour);
  }
  svg += fmt::format(
      "<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#333\"/>"
      "<line x1=\"{0}\" y1=\"{3}\" x2=\"{0}\" y2=\"{1}\" stroke=\"#333\"/>",
      left, top + ph, left + pw, top);
  const double span = std::abs(spec.hi);
  const int decimals = span < 0.1 ? 3 : span < 10 ? 2 : 0;
  for (int k = 0; k <= 4; ++k) {
    const double v = spec.lo + (spec.hi - spec.lo) * k / 4.0;
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
                       left + pw * k / 4.0, top + ph + 14, Num(v, decimals));
  }
  svg +=
      fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>", left - 4, top + 8, peak);
  svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">0</text>", left - 4, top + ph);
  svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{} ({} values)</text>",
                     left + pw / 2, h - 6, Escape(spec.x_label), finite);
  return svg + "</svg>";
}

namespace {

// One orthographic view: world axes (a, b) of the points onto the plot, b up.
std::string View(const std::vector<CameraMark>& cameras, const glm::dvec3& box_min,
                 const glm::dvec3& box_max, int a, int b, const std::string& title,
                 const std::string& axes) {
  const int size = 340, margin = 28;
  glm::dvec2 lo(1e300), hi(-1e300);
  auto grow = [&](const glm::dvec3& p) {
    lo = glm::min(lo, glm::dvec2(p[a], p[b]));
    hi = glm::max(hi, glm::dvec2(p[a], p[b]));
  };
  for (const CameraMark& c : cameras) grow(c.center);
  const bool box = box_min.x <= box_max.x;
  if (box) {
    grow(box_min);
    grow(box_max);
  }
  const double extent = std::max({hi.x - lo.x, hi.y - lo.y, 1e-6}) * 1.1;
  const glm::dvec2 mid = 0.5 * (lo + hi);
  const double scale = (size - 2 * margin) / extent;
  auto px = [&](const glm::dvec3& p) {
    return glm::dvec2(size / 2.0 + (p[a] - mid.x) * scale, size / 2.0 - (p[b] - mid.y) * scale);
  };
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{0}\" "
      "viewBox=\"0 0 {0} {0}\"><rect width=\"100%\" height=\"100%\" fill=\"white\" "
      "stroke=\"#ccc\"/><text x=\"8\" y=\"15\" font-weight=\"bold\">{1}</text>"
      "<text x=\"8\" y=\"{2}\" fill=\"#666\">{3}</text>",
      size, Escape(title), size - 8, Escape(axes));
  if (box) {
    const glm::dvec2 p0 = px(box_min), p1 = px(box_max);
    svg += fmt::format(
        "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" "
        "fill=\"#e8e0d0\" stroke=\"#8a7a5a\"/>",
        std::min(p0.x, p1.x), std::min(p0.y, p1.y), std::abs(p1.x - p0.x), std::abs(p1.y - p0.y));
  }
  const char* colours[] = {"#2a6fdb", "#e07b00", "#999999"};
  const double arrow = 0.06 * extent;
  for (const CameraMark& c : cameras) {
    const glm::dvec2 p = px(c.center), q = px(c.center + arrow * c.forward);
    const char* colour = colours[std::clamp(c.state, 0, 2)];
    svg += fmt::format(
        "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" "
        "stroke=\"{}\" stroke-width=\"1\"/><circle cx=\"{:.1f}\" cy=\"{:.1f}\" "
        "r=\"2.6\" fill=\"{}\"/>",
        p.x, p.y, q.x, q.y, colour, p.x, p.y, colour);
  }
  return svg + "</svg>";
}

}  // namespace

std::string CameraPlot(const std::vector<CameraMark>& cameras, const glm::dvec3& box_min,
                       const glm::dvec3& box_max) {
  std::string html = "<div class=\"plots\">";
  html += View(cameras, box_min, box_max, 0, 1, "Top view", "x right, y up (world)");
  html += View(cameras, box_min, box_max, 0, 2, "Side view", "x right, z up (world)");
  html +=
      "</div><p><span style=\"color:#2a6fdb\">&#9679;</span> registered (used by separate and fit) "
      "&nbsp; <span style=\"color:#e07b00\">&#9679;</span> held out for prediction &nbsp; "
      "lines: viewing direction";
  if (box_min.x <= box_max.x) html += "; shaded box: the mesh's bounding box";
  return html + "</p>\n";
}

}  // namespace relume::report
