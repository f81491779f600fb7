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

}  // namespace mpapic
