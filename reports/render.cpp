// Rendering of the report model: self-contained HTML (Vega, Vega-Lite and Vega-Embed inlined, so
// the file works offline), Markdown, and CSV.
#include <fmt/core.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "reports/report.hpp"

namespace beamride::reports {

namespace {

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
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
      default:
        out += c;
    }
  }
  return out;
}

// Text that goes inside <script>: only "</script" (any case) ends the element early, and
// "<\/script" means the same in JavaScript strings, regular expressions and JSON.
std::string script_safe(std::string s) {
  for (std::size_t p = 0; (p = s.find("</", p)) != std::string::npos; p += 2) {
    std::string tag = s.substr(p + 2, 6);
    for (auto& c : tag) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (tag == "script") s.replace(p, 2, "<\\/");
  }
  return s;
}

// JSON that goes inside <script> as data: every '<', '>' and '&' written as the JSON escape \u003c,
// \u003e, \u0026. Outside strings JSON has none of them, inside one the escape is the same character,
// and the HTML parser then sees no "</script", no "<!--" and no "<script" at all: a label holding
// "<!--<script>" cannot hide the closing tag (HTML Living Standard, 4.12.1.3 "Restrictions for
// contents of script elements").
std::string json_script_safe(const std::string& json) {
  std::string out;
  out.reserve(json.size());
  for (char c : json) {
    if (c == '<')
      out += "\\u003c";
    else if (c == '>')
      out += "\\u003e";
    else if (c == '&')
      out += "\\u0026";
    else
      out += c;
  }
  return out;
}

std::string cell(const db::Value& v) {
  if (std::holds_alternative<double>(v)) {
    const double x = std::get<double>(v);
    if (!std::isfinite(x)) return db::to_text(v);
    return fmt::format("{:.6g}", x);
  }
  return db::to_text(v);
}

std::string read_js(const std::string& relative) {
  const char* env = std::getenv("BEAMRIDE_JS_DIR");
  const std::filesystem::path dir = env ? env : BEAMRIDE_JS_DIR;
  const auto path = dir / relative;
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error(
        "cannot read " + path.string() +
        ": the report's JavaScript is missing (run scripts/setup.sh, which runs npm ci)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Text from the database (study names, descriptions, errors, metric values) in Markdown: raw HTML
// and Markdown syntax are escaped so that nothing a study file or an error says becomes markup; "|"
// would end a table cell and a line break the row (a failed run's error can hold either), so bars
// are escaped and line breaks become spaces.
std::string md_escape(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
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
      case '|':
        out += "\\|";
        break;
      case '\\':
      case '`':
      case '*':
      case '_':
      case '[':
      case ']':
      case '#':
      case '!':
        out += '\\';
        out += c;
        break;
      case '\r':
        if (i + 1 < s.size() && s[i + 1] == '\n') break;  // \r\n: one line break
        out += ' ';
        break;
      case '\n':
        out += ' ';
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string provenance_rows(const Report& r, bool markdown) {
  std::string out;
  for (const auto& s : r.studies) {
    const std::vector<std::string> cells = {s.name,
                                            s.kind,
                                            std::to_string(s.complete) + "/" + std::to_string(s.runs),
                                            std::to_string(s.failed),
                                            s.tool_version,
                                            s.git_commit,
                                            s.host,
                                            s.created_at,
                                            s.file_path,
                                            s.file_hash.substr(0, 16)};
    if (markdown) {
      out += "|";
      for (const auto& c : cells) out += " " + md_escape(c) + " |";
      out += "\n";
    } else {
      out += "<tr>";
      for (const auto& c : cells) out += "<td>" + html_escape(c) + "</td>";
      out += "</tr>\n";
    }
  }
  return out;
}

const char* kProvenanceColumns[] = {"study",      "kind", "complete/runs", "failed", "version",
                                    "git commit", "host", "created",       "file",   "file sha256"};

}  // namespace

std::string render_html(const Report& r) {
  std::string h;
  h +=
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" + html_escape(r.title) +
      "</title>\n<style>\n"
      "body{font-family:system-ui,sans-serif;margin:2em auto;max-width:1100px;color:#222;padding:0 1em}\n"
      "table{border-collapse:collapse;margin:0.8em 0;font-size:0.85em}\n"
      "th,td{border:1px solid #ccc;padding:3px 7px;text-align:right}th{background:#f0f0f0}\n"
      "td:first-child,th:first-child{text-align:left}caption{text-align:left;font-weight:600;padding:4px 0}\n"
      ".figure{margin:1em 0;overflow-x:auto}.caption,.source{font-size:0.85em;color:#555}\n"
      ".table-scroll{overflow-x:auto;max-width:100%;margin:0.8em 0}.table-scroll table{margin:0}\n"
      "</style>\n";
  for (const char* js :
       {"vega/build/vega.min.js", "vega-lite/build/vega-lite.min.js", "vega-embed/build/vega-embed.min.js"})
    h += "<script>" + script_safe(read_js(js)) + "</script>\n";
  h += "</head><body>\n<h1>" + html_escape(r.title) + "</h1>\n";
  // every table in a box that scrolls sideways, so a wide one never widens the page
  h += "<h2>Provenance</h2>\n<div class=\"table-scroll\"><table><tr>";
  for (const char* c : kProvenanceColumns) h += std::string("<th>") + c + "</th>";
  h += "</tr>\n" + provenance_rows(r, false) + "</table></div>\n";
  h += "<h2>Contents</h2><ol>\n";
  for (std::size_t i = 0; i < r.sections.size(); ++i)
    h += "<li><a href=\"#s" + std::to_string(i) + "\">" + html_escape(r.sections[i].title) + "</a></li>\n";
  h += "</ol>\n";
  int fig = 0;
  std::string scripts;
  for (std::size_t i = 0; i < r.sections.size(); ++i) {
    const auto& s = r.sections[i];
    h += "<h2 id=\"s" + std::to_string(i) + "\">" + html_escape(s.title) + "</h2>\n";
    for (const auto& p : s.paragraphs) h += "<p>" + html_escape(p) + "</p>\n";
    for (const auto& f : s.figures) {
      const std::string id = "fig" + std::to_string(fig++);
      h += "<div class=\"figure\"><h3>" + html_escape(f.title) + "</h3>";
      if (!f.source.empty()) h += "<div class=\"source\">From " + html_escape(f.source) + "</div>";
      h += "<div id=\"" + id + "\" class=\"vega\"></div>";
      if (!f.caption.empty()) h += "<div class=\"caption\">" + html_escape(f.caption) + "</div>";
      h += "</div>\n";
      scripts += "vegaEmbed('#" + id + "', " + json_script_safe(f.vega_lite.dump()) +
                 ", {actions: false, renderer: 'svg'}).catch(function (e) { console.error(e); });\n";
    }
    for (const auto& t : s.tables) {
      h += "<div class=\"table-scroll\"><table><caption>" + html_escape(t.title) + "</caption><tr>";
      for (const auto& c : t.columns) h += "<th>" + html_escape(c) + "</th>";
      h += "</tr>\n";
      for (const auto& row : t.rows) {
        h += "<tr>";
        for (const auto& v : row) h += "<td>" + html_escape(cell(v)) + "</td>";
        h += "</tr>\n";
      }
      h += "</table></div>\n";
      if (!t.caption.empty()) h += "<div class=\"caption\">" + html_escape(t.caption) + "</div>\n";
    }
  }
  h += "<script>\n" + scripts + "</script>\n</body></html>\n";
  return h;
}

std::string render_markdown(const Report& r) {
  std::string m = "# " + md_escape(r.title) + "\n\n## Provenance\n\n|";
  for (const char* c : kProvenanceColumns) m += std::string(" ") + c + " |";
  m += "\n|";
  for (std::size_t i = 0; i < std::size(kProvenanceColumns); ++i) m += "---|";
  m += "\n" + provenance_rows(r, true);
  for (const auto& s : r.sections) {
    m += "\n## " + md_escape(s.title) + "\n\n";
    for (const auto& p : s.paragraphs) m += md_escape(p) + "\n\n";
    for (const auto& f : s.figures)
      m += "*Figure: " + md_escape(f.title) + "* (" +
           (f.source.empty() ? "" : "from " + md_escape(f.source) + "; ") + "plotted in the HTML report)" +
           (f.caption.empty() ? "" : " " + md_escape(f.caption)) + "\n\n";
    for (const auto& t : s.tables) {
      m += "**" + md_escape(t.title) + "**\n\n|";
      for (const auto& c : t.columns) m += " " + md_escape(c) + " |";
      m += "\n|";
      for (std::size_t i = 0; i < t.columns.size(); ++i) m += "---|";
      m += "\n";
      for (const auto& row : t.rows) {
        m += "|";
        for (const auto& v : row) m += " " + md_escape(cell(v)) + " |";
        m += "\n";
      }
      m += "\n";
      if (!t.caption.empty()) m += md_escape(t.caption) + "\n\n";
    }
  }
  return m;
}

std::string render_csv(const Report& r) {
  auto field = [](const std::string& s) {
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string out = "\"";
    for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
  };
  std::string out;
  for (const auto& s : r.sections)
    for (const auto& t : s.tables) {
      out += "# " + s.title + ": " + t.title + "\n";
      for (std::size_t i = 0; i < t.columns.size(); ++i) out += (i ? "," : "") + field(t.columns[i]);
      out += "\n";
      for (const auto& row : t.rows) {
        for (std::size_t i = 0; i < row.size(); ++i) out += (i ? "," : "") + field(db::to_text(row[i]));
        out += "\n";
      }
      out += "\n";
    }
  return out;
}

}  // namespace beamride::reports
