// Figures as files: names, CSV of their data, and SVG rendered offline by Vega-Lite and Vega in node.
#include <fmt/core.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "reports/report.hpp"

namespace beamride::reports {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string csv_value(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return csv_field(v.get<std::string>());
  return csv_field(v.dump());  // numbers as JSON writes them: every digit back
}

// Every inline data set of a spec ("data": {"values": […]} at any depth), in document order.
void datasets(const json& spec, std::vector<const json*>& out) {
  if (spec.is_object()) {
    if (auto d = spec.find("data");
        d != spec.end() && d->is_object() && d->contains("values") && d->at("values").is_array())
      out.push_back(&d->at("values"));
    for (const auto& [key, value] : spec.items())
      if (key != "data") datasets(value, out);
  } else if (spec.is_array()) {
    for (const auto& v : spec) datasets(v, out);
  }
}

std::string data_csv(const json& spec) {
  std::vector<const json*> sets;
  datasets(spec, sets);
  std::vector<std::string> columns;
  std::set<std::string> seen;
  for (const json* s : sets)
    for (const auto& row : *s)
      if (row.is_object())
        for (const auto& [key, value] : row.items())
          if (seen.insert(key).second) columns.push_back(key);
  const bool several = sets.size() > 1;
  std::string out = several ? "dataset" : "";
  for (std::size_t i = 0; i < columns.size(); ++i) out += (several || i ? "," : "") + csv_field(columns[i]);
  out += "\n";
  for (std::size_t k = 0; k < sets.size(); ++k)
    for (const auto& row : *sets[k]) {
      std::string line = several ? std::to_string(k) : "";
      for (std::size_t i = 0; i < columns.size(); ++i) {
        if (several || i) line += ",";
        if (row.is_object() && row.contains(columns[i])) line += csv_value(row.at(columns[i]));
      }
      out += line + "\n";
    }
  return out;
}

// Renders the specs in specs.json (argv[3]) to a JSON array of SVG strings in argv[4]; argv[2] is the
// node_modules directory.
constexpr const char* kRenderScript = R"JS(
const path = require('path');
const fs = require('fs');
const [, , modules, input, output] = process.argv;
const vega = require(path.join(modules, 'vega'));
const vl = require(path.join(modules, 'vega-lite'));
(async () => {
  const specs = JSON.parse(fs.readFileSync(input, 'utf8'));
  const svgs = [];
  for (const spec of specs) {
    const view = new vega.View(vega.parse(vl.compile(spec).spec), {renderer: 'none'});
    svgs.push(await view.toSVG());
    view.finalize();
  }
  fs.writeFileSync(output, JSON.stringify(svgs));
})().catch((e) => { console.error(String(e && e.stack || e)); process.exit(1); });
)JS";

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

std::vector<FigureFile> figure_files(const Report& report) {
  std::vector<FigureFile> files;
  std::set<std::string> used;
  for (const auto& sec : report.sections)
    for (const auto& f : sec.figures) {
      const std::string base = slug(sec.title) + "--" + slug(f.title);
      std::string name = base;
      for (int k = 2; !used.insert(name).second; ++k) name = base + "-" + std::to_string(k);
      json spec = f.vega_lite;
      spec["title"] = {{"text", f.title}, {"anchor", "start"}};
      if (!f.source.empty()) spec["title"]["subtitle"] = "From " + f.source;
      spec["background"] = "white";
      files.push_back(
          {name, sec.title, f.title, f.caption, f.source, std::move(spec), data_csv(f.vega_lite)});
    }
  return files;
}

std::string figure_index_csv(const std::vector<FigureFile>& files) {
  std::string out = "file,section,title,caption,source\n";
  for (const auto& f : files)
    out += csv_field(f.name + ".svg") + "," + csv_field(f.section) + "," + csv_field(f.title) + "," +
           csv_field(f.caption) + "," + csv_field(f.source) + "\n";
  return out;
}

std::vector<std::string> render_svg(const std::vector<json>& specs) {
  if (specs.empty()) return {};
  const char* env = std::getenv("BEAMRIDE_JS_DIR");
  const fs::path modules = env ? env : BEAMRIDE_JS_DIR;
  if (!fs::exists(modules / "vega" / "package.json") || !fs::exists(modules / "vega-lite" / "package.json"))
    throw std::runtime_error("cannot render the figures: vega and vega-lite are missing from " +
                             modules.string() + " (run scripts/setup.sh, which runs npm ci)");
  std::string tmpl = (fs::temp_directory_path() / "beamride-figures-XXXXXX").string();
  if (!::mkdtemp(tmpl.data())) throw std::runtime_error("cannot create a temporary directory in " + tmpl);
  const fs::path dir = tmpl;
  struct Cleanup {
    fs::path d;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(d, ec);
    }
  } cleanup{dir};
  {
    std::ofstream(dir / "render.js") << kRenderScript;
    std::ofstream(dir / "specs.json") << json(specs).dump();
  }
  const std::string cmd = "node " + shell_quote((dir / "render.js").string()) + " " +
                          shell_quote(modules.string()) + " " + shell_quote((dir / "specs.json").string()) +
                          " " + shell_quote((dir / "svgs.json").string()) + " 2>" +
                          shell_quote((dir / "err.txt").string());
  const int status = std::system(cmd.c_str());
  if (status != 0)
    throw std::runtime_error("rendering the figures with node (vega " + modules.string() + ") failed: " +
                             (fs::exists(dir / "err.txt") ? read_all(dir / "err.txt") : "node did not run"));
  const json out = json::parse(read_all(dir / "svgs.json"), nullptr, false);
  if (!out.is_array() || out.size() != specs.size())
    throw std::runtime_error("rendering the figures with node gave no SVG for every figure");
  std::vector<std::string> svgs;
  for (const auto& s : out) svgs.push_back(s.get<std::string>());
  return svgs;
}

}  // namespace beamride::reports
