#include "metrics/plot.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include "io/error.hpp"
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
  std::string terminal;
  if (ext == ".png") terminal = "pngcairo size 1000,600 font ',11'";
  else if (ext == ".svg") terminal = "svg size 1000,600 dynamic font ',11'";
  else throw UsageError(spec.output + ": plot file must end in .png or .svg");

  size_t xi = column_index(table, spec.x), yi = column_index(table, spec.y);
  bool bars = !spec.y_low.empty();
  size_t lo = bars ? column_index(table, spec.y_low) : 0, hi = bars ? column_index(table, spec.y_high) : 0;
  std::vector<size_t> si;
  for (const auto& s : spec.series) si.push_back(column_index(table, s));

  // One data block per series, in first-seen order so colours are stable between runs.
  std::vector<std::string> names;
  std::map<std::string, std::string> blocks;
  for (const auto& row : table.rows) {
    std::string name;
    for (size_t i : si) name += (name.empty() ? "" : " ") + row[i].text(false);
    if (name.empty()) name = spec.y;
    if (!blocks.count(name)) names.push_back(name);
    std::string& b = blocks[name];
    b += row[xi].text(true) + " " + row[yi].text(true);
    if (bars) b += " " + row[lo].text(true) + " " + row[hi].text(true);
    b += "\n";
  }

  std::string temp_dir = fs::temp_directory_path() / ("wheely-plot-" + std::to_string(::getpid()));
  fs::create_directories(temp_dir);
  std::string data = temp_dir + "/data.txt";
  {
    std::ofstream d(data);
    for (const auto& n : names) d << blocks[n] << "\n\n";
  }
  // gnuplot draws into our private directory; the figure then goes out through OutputFile like every output.
  std::string temp_out = temp_dir + "/figure" + ext;
  std::string script = "set terminal " + terminal + "\nset output " + quote(temp_out) + "\n";
  script += "set title " + quote(spec.title) + " noenhanced\nset xlabel " + quote(spec.xlabel) + " noenhanced\n";
  script += "set ylabel " + quote(spec.ylabel) + " noenhanced\nset grid\nset key outside right noenhanced\n";
  if (spec.y_unit_range) script += "set yrange [0:1.05]\n";
  script += "plot ";
  for (size_t i = 0; i < names.size(); ++i) {
    if (i) script += ", \\\n  ";
    std::string idx = " index " + std::to_string(i);
    if (bars) {
      script += quote(data) + idx + " using 1:2:3:4 with yerrorlines title " + quote(names[i]);
    } else {
      script += quote(data) + idx + " using 1:2 with lines lw 1.5 title " + quote(names[i]);
    }
  }
  if (names.empty()) script += "NaN notitle";
  script += "\n";
  std::string script_path = temp_dir + "/plot.gp";
  std::ofstream(script_path) << script;

  std::string cmd = "gnuplot " + quote(script_path) + " 2>" + quote(temp_dir + "/err.txt");
  int rc = std::system(cmd.c_str());
  std::string err, figure;
  {
    std::ifstream e(temp_dir + "/err.txt");
    std::getline(e, err);
    std::ifstream f(temp_out, std::ios::binary);
    figure.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  const bool drawn = fs::exists(temp_out);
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
