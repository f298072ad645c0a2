// Plots by gnuplot: a table's columns and the script piped to it, its PNG or SVG checked and written atomically.
#include "metrics/plot.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <map>
#include <sstream>

#include "core/error.hpp"
#include "io/input_file.hpp"
#include "io/output_file.hpp"

namespace wh::metrics {

namespace {

size_t column_index(const Table& t, const std::string& name) {
  for (size_t i = 0; i < t.columns.size(); ++i)
    if (t.columns[i] == name) return i;
  throw Error("plot: no column '" + name + "' in the table");
}

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "''";
    else out += c;
  }
  return out + "'";
}

// Whether gnuplot finished the figure: it exits 0 even when a full disk cut the file short.
bool figure_complete(const std::string& bytes, const std::string& ext) {
  if (ext == ".png") {
    static const std::string kIend("IEND\xae\x42\x60\x82", 8);
    return bytes.size() >= kIend.size() && bytes.compare(bytes.size() - kIend.size(), kIend.size(), kIend) == 0;
  }
  size_t end = bytes.rfind("</svg>");
  return end != std::string::npos && bytes.find_first_not_of(" \r\n", end + 6) == std::string::npos;
}

}  // namespace

void plot(const Table& table, const PlotSpec& spec) {
  namespace fs = std::filesystem;
  std::string ext = fs::path(spec.output).extension().string();
  if (ext != ".png" && ext != ".svg") throw UsageError(spec.output + ": plot file must end in .png or .svg");
  // gnuplot's own words for an empty figure ("all points undefined") would read as a failure of gnuplot's.
  if (table.rows.empty()) throw Error(spec.output + ": nothing to plot: the inputs gave no rows");

  size_t xi = column_index(table, spec.x), yi = column_index(table, spec.y);
  bool bars = !spec.y_low.empty();
  size_t lo = bars ? column_index(table, spec.y_low) : 0, hi = bars ? column_index(table, spec.y_high) : 0;
  std::vector<size_t> si;
  for (const auto& s : spec.series) si.push_back(column_index(table, s));
  const bool panelled = !spec.panel.empty();
  const size_t pi = panelled ? column_index(table, spec.panel) : 0;

  // One data block per panel and series, in first-seen order so colours and panels are stable between runs;
  // a series keeps its colour in every panel.
  std::vector<std::string> panels, names;
  std::map<std::string, std::map<std::string, std::string>> blocks;  // panel -> series -> data
  for (const auto& row : table.rows) {
    std::string panel = panelled ? row[pi].text(false) : "";
    std::string name;
    for (size_t i : si) name += (name.empty() ? "" : " ") + row[i].text(false);
    if (name.empty()) name = spec.y;
    if (!blocks.count(panel)) panels.push_back(panel);
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    // A missing number (NaN, which the table prints as nothing) must stay a column for gnuplot.
    auto num = [](const Cell& c) {
      std::string t = c.text(true);
      return t.empty() ? std::string("NaN") : t;
    };
    std::string& b = blocks[panel][name];
    b += num(row[xi]) + " " + num(row[yi]);
    if (bars) b += " " + num(row[lo]) + " " + num(row[hi]);
    b += "\n";
  }
  if (panels.empty()) panels.push_back("");

  // Panels in a grid of at most four columns, each panel 500 x 380 pixels (one panel: 1000 x 600).
  const size_t n = panels.size(), cols = n == 1 ? 1 : std::min<size_t>(4, n <= 4 ? n : (n + 1) / 2);
  const size_t rows = (n + cols - 1) / cols;
  const int width = n == 1 ? 1000 : static_cast<int>(cols) * 500, height = n == 1 ? 600 : static_cast<int>(rows) * 380;
  const std::string size = "size " + std::to_string(width) + "," + std::to_string(height);
  std::string terminal = ext == ".png" ? "pngcairo " + size + " font ',11'" : "svg " + size + " dynamic font ',11'";

  std::string temp_dir = fs::temp_directory_path() / ("wheely-plot-" + std::to_string(::getpid()));
  fs::create_directories(temp_dir);
  std::string data = temp_dir + "/data.txt";
  // Every (panel, series) pair gets a block, empty where the series has no row there, so indices are fixed.
  {
    std::ofstream d(data);
    for (const auto& p : panels)
      for (const auto& nm : names) d << (blocks[p].count(nm) ? blocks[p][nm] : "NaN NaN" + std::string(bars ? " NaN NaN" : "") + "\n") << "\n\n";
  }
  // gnuplot draws into our private directory; the figure then goes out through OutputFile like every output.
  std::string temp_out = temp_dir + "/figure" + ext;
  std::string script = "set terminal " + terminal + "\nset output " + quote(temp_out) + "\n";
  script += "set grid\nset key " + std::string(n == 1 ? "outside right" : "bottom left") + " noenhanced\n";
  script += "set ylabel " + quote(spec.ylabel) + " noenhanced\n";
  if (spec.y_range) script += "set yrange [" + std::to_string(spec.y_min) + ":" + std::to_string(spec.y_max) + "]\n";
  if (!spec.y_tics.empty()) {
    script += "set ytics (";
    for (size_t i = 0; i < spec.y_tics.size(); ++i) script += (i ? ", " : "") + quote(spec.y_tics[i]) + " " + std::to_string(i);
    script += ") noenhanced\nset yrange [-0.5:" + std::to_string(static_cast<double>(spec.y_tics.size()) - 0.5) + "]\n";
  }
  if (n > 1)
    script += "set multiplot layout " + std::to_string(rows) + "," + std::to_string(cols) + " title " + quote(spec.title) +
              " noenhanced\n";
  const std::string style = spec.steps ? "steps" : "lines";
  for (size_t p = 0; p < n; ++p) {
    auto xl = spec.panel_xlabel.find(panels[p]);
    script += "set xlabel " + quote(xl == spec.panel_xlabel.end() ? spec.xlabel : xl->second) + " noenhanced\n";
    script += "set title " + quote(n == 1 ? spec.title : panels[p]) + " noenhanced\n";
    if (p > 0) script += "unset key\n";  // the first panel's key names every series
    script += "plot ";
    for (size_t i = 0; i < names.size(); ++i) {
      if (i) script += ", \\\n  ";
      std::string idx = " index " + std::to_string(p * names.size() + i);
      std::string lt = " lt " + std::to_string(i + 1);
      if (bars) script += quote(data) + idx + " using 1:2:3:4 with yerrorlines" + lt + " title " + quote(names[i]);
      else script += quote(data) + idx + " using 1:2 with " + style + lt + " lw 1.5 title " + quote(names[i]);
    }
    if (names.empty()) script += "NaN notitle";
    script += "\n";
  }
  if (n > 1) script += "unset multiplot\n";
  std::string script_path = temp_dir + "/plot.gp";
  std::ofstream(script_path) << script;

  std::string cmd = "gnuplot " + quote(script_path) + " 2>" + quote(temp_dir + "/err.txt");
  int rc = std::system(cmd.c_str());
  std::string err, figure;
  {
    std::istringstream e(io::read_whole_file(temp_dir + "/err.txt", "gnuplot's messages"));
    std::getline(e, err);
  }
  const bool drawn = fs::exists(temp_out);
  if (drawn) figure = io::read_whole_file(temp_out, "gnuplot's figure");
  fs::remove_all(temp_dir);
  if (rc != 0 || !drawn) {
    if (WIFEXITED(rc) && WEXITSTATUS(rc) == 127)
      throw Error("plot: gnuplot not found: install the Debian package 'gnuplot-nox'");
    throw Error(spec.output + ": gnuplot failed" + (err.empty() ? std::string() : ": " + err));
  }
  if (!figure_complete(figure, ext))
    throw Error(spec.output + ": gnuplot wrote an incomplete figure (" + std::to_string(figure.size()) +
                " bytes; is the disk full?): the old file, if any, is kept");
  io::write_file(spec.output, figure);
}

}  // namespace wh::metrics
