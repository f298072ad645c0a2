// A small result table rendered as aligned text, CSV, Markdown or JSON Lines: the one output path of metrics.
#pragma once
#include <string>
#include <variant>
#include <vector>

namespace wh::metrics {

enum class Format { Table, Csv, Markdown, Json };
Format parse_format(const std::string& s);  // throws UsageError

// A cell is text or a number; numbers carry their own precision so CSV and JSON keep full values.
struct Cell {
  std::variant<std::string, double, long long> value;
  int decimals = 3;  // for aligned text and Markdown only
  Cell(std::string s) : value(std::move(s)) {}
  Cell(const char* s) : value(std::string(s)) {}
  Cell(double d, int dec = 3) : value(d), decimals(dec) {}
  Cell(long long i) : value(i), decimals(0) {}
  Cell(int i) : value(static_cast<long long>(i)), decimals(0) {}
  bool is_text() const { return std::holds_alternative<std::string>(value); }
  std::string text(bool full_precision) const;
};

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<Cell>> rows;
  void add(std::vector<Cell> row);
  std::string render(Format f) const;
};

}  // namespace wh::metrics
