#include "data_formats/time_series_csv.hpp"

#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mpapic {

const std::vector<double>* TimeSeriesTable::find(const std::string& column) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == column) return &values[i];
  return nullptr;
}

namespace {
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    auto b = cell.find_first_not_of(" \t\r");
    auto e = cell.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  return out;
}
}  // namespace

TimeSeriesTable read_time_series_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  std::string line;
  int lineno = 0;
  TimeSeriesTable t;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    auto head = split(line);
    if (head.empty() || head[0] != "time")
      throw std::runtime_error(file.string() + ":" + std::to_string(lineno) + ": expected a header starting with \"time\"");
    t.columns.assign(head.begin() + 1, head.end());
    break;
  }
  if (t.columns.empty() && lineno == 0) throw std::runtime_error(file.string() + ": empty file");
  t.values.resize(t.columns.size());
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line == "\r" || line[0] == '#') continue;
    if (in.eof()) {
      // No newline after it: the writer was stopped mid-row (kill -9 of a run appending
      // samples). Even if it parses, its last number may be cut short: drop it, say so.
      t.warning = file.string() + ":" + std::to_string(lineno) +
                  ": last row has no line end (the run was stopped while writing it); dropped it, read " +
                  std::to_string(t.time.size()) + " complete rows";
      break;
    }
    auto cells = split(line);
    if (cells.size() != t.columns.size() + 1)
      throw std::runtime_error(file.string() + ":" + std::to_string(lineno) + ": expected " +
                               std::to_string(t.columns.size() + 1) + " columns, got " + std::to_string(cells.size()));
    for (std::size_t c = 0; c < cells.size(); ++c) {
      double v;
      try {
        std::size_t used = 0;
        v = std::stod(cells[c], &used);
        if (used != cells[c].size()) throw std::invalid_argument("trailing");
      } catch (const std::exception&) {
        throw std::runtime_error(file.string() + ":" + std::to_string(lineno) + ": column " +
                                 (c == 0 ? std::string("time") : t.columns[c - 1]) + ": expected a number, got \"" + cells[c] + "\"");
      }
      (c == 0 ? t.time : t.values[c - 1]).push_back(v);
    }
  }
  return t;
}

std::vector<std::string> forces_csv_columns(const Case& c) {
  std::vector<std::string> cols;
  for (const auto& o : c.obstacles) {
    for (int a = 0; a < c.domain.dim; ++a) cols.push_back(o.name + "_f" + "xyz"[a]);
    cols.push_back(o.name + "_cd");
    cols.push_back(o.name + "_cl");
  }
  return cols;
}

std::vector<std::string> probes_csv_columns(const Case& c, bool with_microrotation) {
  std::vector<std::string> cols;
  const int dim = c.domain.dim;
  for (const auto& p : c.probes) {
    for (int a = 0; a < dim; ++a) cols.push_back(p.name + "_u" + "xyz"[a]);
    cols.push_back(p.name + "_p");
    // Microrotation: one component (about z) in 2D, three in 3D.
    if (with_microrotation)
      for (int a = dim == 2 ? 2 : 0; a < 3; ++a) cols.push_back(p.name + "_w" + "xyz"[a]);
  }
  return cols;
}

std::string csv_header_line(const std::vector<std::string>& columns) {
  std::string s = "time";
  for (const auto& col : columns) s += "," + col;
  return s + "\n";
}

namespace {
void append_number(std::string& s, double v) {
  char buf[40];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, end);
}
}  // namespace

std::string csv_row_line(double time, const std::vector<double>& values) {
  std::string s;
  append_number(s, time);
  for (double v : values) s += ',', append_number(s, v);
  return s + "\n";
}

}  // namespace mpapic
