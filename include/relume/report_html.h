// Small HTML building blocks for the validation report: escaping, tables, figures, and the
// page itself (inline CSS; no scripts, no network, so it opens offline in any browser).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace relume::report {

std::string Escape(const std::string& text);
// Fixed-point number, or "—" when not finite.
std::string Num(double value, int decimals = 2);

// A table with a header row; cells are HTML (escape text yourself).
std::string Table(const std::vector<std::string>& header,
                  const std::vector<std::vector<std::string>>& rows,
                  const std::string& css_class = "");
// Two-column "name: value" table; values are HTML.
std::string KeyValues(const std::vector<std::pair<std::string, std::string>>& rows);
// An <img> of a file beside index.html, with a caption.
std::string Figure(const std::string& src, const std::string& caption, int display_width = 0);
// A paragraph saying plainly why a section is empty.
std::string NotAvailable(const std::string& why);
// A warning line (under-sampled regions, dropped photos).
std::string Warning(const std::string& text);

struct Section {
  std::string id;  // anchor
  std::string title;
  std::string html;  // body
};

// The whole page: title, table of contents, sections.
std::string Page(const std::string& title, const std::string& subtitle,
                 const std::vector<Section>& sections);

}  // namespace relume::report
