// Result tables rendered for people (aligned text, Markdown) and for programs (CSV, JSON Lines).
#include "metrics/table.hpp"

#include <cmath>
#include <cstdio>

#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "io/json.hpp"

namespace wh::metrics {

Format parse_format(const std::string& s) {
  if (s == "table") return Format::Table;
  if (s == "csv") return Format::Csv;
  if (s == "md" || s == "markdown") return Format::Markdown;
  if (s == "json") return Format::Json;
  throw BadValue("format", s, "expected table, csv, md or json");
}

std::string Cell::text(bool full_precision) const {
  if (const auto* s = std::get_if<std::string>(&value)) return *s;
  char buf[64];
  if (const auto* i = std::get_if<long long>(&value)) {
    std::snprintf(buf, sizeof buf, "%lld", *i);
    return buf;
  }
  double d = std::get<double>(value);
  if (!std::isfinite(d)) return full_precision ? "" : "-";
  if (full_precision) return number_text(d, 10);
  std::snprintf(buf, sizeof buf, "%.*f", decimals, d);
  return buf;
}

void Table::add(std::vector<Cell> row) {
  if (row.size() != columns.size()) throw Error("internal: table row has " + std::to_string(row.size()) + " cells for " +
                                                std::to_string(columns.size()) + " columns");
  rows.push_back(std::move(row));
}

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string Table::render(Format f) const {
  std::string out;
  switch (f) {
    case Format::Csv:
      for (size_t c = 0; c < columns.size(); ++c) out += (c ? "," : "") + csv_field(columns[c]);
      out += "\n";
      for (const auto& r : rows) {
        for (size_t c = 0; c < r.size(); ++c) out += (c ? "," : "") + csv_field(r[c].text(true));
        out += "\n";
      }
      return out;
    case Format::Json:
      for (const auto& r : rows) {
        out += "{";
        for (size_t c = 0; c < r.size(); ++c) {
          if (c) out += ",";
          io::json_string(out, columns[c]);
          out += ":";
          if (r[c].is_text()) io::json_string(out, r[c].text(true));
          else {
            std::string t = r[c].text(true);
            out += t.empty() ? "null" : t;
          }
        }
        out += "}\n";
      }
      return out;
    case Format::Markdown:
    case Format::Table: {
      std::vector<size_t> width(columns.size());
      std::vector<std::vector<std::string>> text;
      for (size_t c = 0; c < columns.size(); ++c) width[c] = columns[c].size();
      for (const auto& r : rows) {
        std::vector<std::string> t;
        for (size_t c = 0; c < r.size(); ++c) {
          t.push_back(r[c].text(false));
          width[c] = std::max(width[c], t.back().size());
        }
        text.push_back(std::move(t));
      }
      auto line = [&](const std::vector<std::string>& cells, const std::vector<bool>& right) {
        std::string l = f == Format::Markdown ? "| " : "";
        for (size_t c = 0; c < cells.size(); ++c) {
          std::string pad(width[c] - cells[c].size(), ' ');
          l += right[c] ? pad + cells[c] : cells[c] + pad;
          if (c + 1 < cells.size()) l += f == Format::Markdown ? " | " : "  ";
        }
        if (f == Format::Markdown) l += " |";
        while (f == Format::Table && !l.empty() && l.back() == ' ') l.pop_back();
        return l + "\n";
      };
      std::vector<bool> right(columns.size(), false);
      if (!rows.empty())
        for (size_t c = 0; c < columns.size(); ++c) right[c] = !rows[0][c].is_text();
      out += line(columns, right);
      if (f == Format::Markdown) {
        out += "|";
        for (size_t c = 0; c < columns.size(); ++c) out += std::string(width[c] + 1, '-') + (right[c] ? ":|" : "-|");
        out += "\n";
      }
      for (const auto& t : text) out += line(t, right);
      return out;
    }
  }
  return out;
}

}  // namespace wh::metrics
