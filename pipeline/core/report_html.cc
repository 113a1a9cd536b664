#include "relume/report_html.h"

#include <cmath>

#include <spdlog/fmt/fmt.h>

namespace relume::report {

std::string Escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out.push_back(c);
    }
  }
  return out;
}

std::string Num(double value, int decimals) {
  if (!std::isfinite(value)) return "&mdash;";
  return fmt::format("{:.{}f}", value, decimals);
}

std::string Table(const std::vector<std::string>& header,
                  const std::vector<std::vector<std::string>>& rows, const std::string& css_class) {
  std::string html = css_class.empty() ? "<table>" : "<table class=\"" + css_class + "\">";
  html += "<thead><tr>";
  for (const std::string& h : header) html += "<th>" + h + "</th>";
  html += "</tr></thead><tbody>\n";
  for (const auto& row : rows) {
    html += "<tr>";
    for (const std::string& cell : row) html += "<td>" + cell + "</td>";
    html += "</tr>\n";
  }
  return html + "</tbody></table>\n";
}

std::string KeyValues(const std::vector<std::pair<std::string, std::string>>& rows) {
  std::string html = "<table class=\"kv\"><tbody>\n";
  for (const auto& [key, value] : rows) {
    html += "<tr><th>" + Escape(key) + "</th><td>" + value + "</td></tr>\n";
  }
  return html + "</tbody></table>\n";
}

std::string Figure(const std::string& src, const std::string& caption, int display_width) {
  const std::string width = display_width > 0 ? fmt::format(" width=\"{}\"", display_width) : "";
  return fmt::format(
      "<figure><a href=\"{0}\"><img src=\"{0}\" alt=\"{1}\"{2}></a>"
      "<figcaption>{1}</figcaption></figure>\n",
      Escape(src), Escape(caption), width);
}

std::string NotAvailable(const std::string& why) {
  return "<p class=\"na\">" + Escape(why) + "</p>\n";
}

std::string Warning(const std::string& text) {
  return "<p class=\"warn\">&#9888; " + Escape(text) + "</p>\n";
}

namespace {

constexpr const char* kCss = R"(
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; color: #222;
       padding: 0 1em; }
h1 { margin-bottom: 0.2em; } .subtitle { color: #666; margin-top: 0; }
h2 { border-bottom: 2px solid #ccc; padding-bottom: 0.2em; margin-top: 2em; }
nav a { margin-right: 1em; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.92em; }
th, td { border: 1px solid #ddd; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
thead th { background: #f2f2f2; }
table.kv th { background: #f7f7f7; font-weight: 600; }
table.scroll { display: block; max-height: 28em; overflow-y: auto; }
figure { display: inline-block; margin: 0.5em 1em 0.5em 0; vertical-align: top; }
figure img { max-width: 100%; border: 1px solid #ccc; image-rendering: auto; }
figcaption { font-size: 0.85em; color: #555; max-width: 600px; }
.na { color: #777; font-style: italic; background: #f6f6f6; padding: 0.6em; }
.warn { color: #8a4b00; background: #fff4e0; padding: 0.6em; }
.good { color: #1a7a1a; } .bad { color: #b00020; }
svg { font-family: system-ui, sans-serif; font-size: 11px; }
.plots svg { margin: 0.4em 1em 0.4em 0; vertical-align: top; }
code, pre { font-size: 0.88em; } pre { background: #f6f6f6; padding: 0.6em; overflow-x: auto; }
)";

}  // namespace

std::string Page(const std::string& title, const std::string& subtitle,
                 const std::vector<Section>& sections) {
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n";
  html += "<title>" + Escape(title) + "</title>\n";
  html += "<style>" + std::string(kCss) + "</style></head><body>\n";
  html += "<h1>" + Escape(title) + "</h1>\n<p class=\"subtitle\">" + Escape(subtitle) + "</p>\n";
  html += "<nav>";
  for (const Section& s : sections) html += "<a href=\"#" + s.id + "\">" + Escape(s.title) + "</a>";
  html += "</nav>\n";
  for (const Section& s : sections) {
    html +=
        "<section id=\"" + s.id + "\"><h2>" + Escape(s.title) + "</h2>\n" + s.html + "</section>\n";
  }
  return html + "</body></html>\n";
}

}  // namespace relume::report
