#include "data_formats/foam_dictionary.hpp"
#include "data_formats/file_write.hpp"

#include <cctype>
#include <charconv>
#include <cstring>
#include <iomanip>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mpapic {

namespace {

// Shortest text that reads back to the same double (OpenFOAM parses it with strtod).
std::string number_text(double x) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

std::string pad(int indent) { return std::string(4 * indent, ' '); }

void write_value(std::ostringstream& s, const FoamValue& v, int indent);

void write_list(std::ostringstream& s, const FoamValue& v, int indent) {
  if (!v.text.empty()) s << v.text << (v.one_per_line ? "\n" + pad(indent) : " ");
  if (!v.one_per_line) {
    s << "(";
    for (std::size_t i = 0; i < v.items.size(); ++i) {
      if (i) s << ' ';
      write_value(s, v.items[i], indent);
    }
    s << ")";
    return;
  }
  s << "(\n";
  for (auto& item : v.items) {
    s << pad(indent + 1);
    write_value(s, item, indent + 1);
    s << "\n";
  }
  s << pad(indent) << ")";
}

void write_value(std::ostringstream& s, const FoamValue& v, int indent) {
  switch (v.kind) {
    case FoamValue::Kind::tokens: s << v.text; break;
    case FoamValue::Kind::list: write_list(s, v, indent); break;
    case FoamValue::Kind::dictionary:
      if (!v.text.empty()) s << v.text << "\n" << pad(indent);
      s << "{\n" << v.dict->body(indent + 1) << pad(indent) << "}";
      break;
  }
}

}  // namespace

FoamValue::FoamValue(double x) : text(number_text(x)) {}

namespace foam {

FoamValue vector(const std::array<double, 3>& v) {
  return FoamValue("(" + number_text(v[0]) + " " + number_text(v[1]) + " " + number_text(v[2]) + ")");
}

FoamValue list(std::vector<FoamValue> items, bool one_per_line) {
  FoamValue v;
  v.kind = FoamValue::Kind::list;
  v.items = std::move(items);
  v.one_per_line = one_per_line;
  return v;
}

FoamValue named(const std::string& name, const FoamDictionary& d) {
  FoamValue v;
  v.kind = FoamValue::Kind::dictionary;
  v.text = name;
  v.dict = std::make_shared<FoamDictionary>(d);
  return v;
}

FoamValue uniform(const FoamValue& v) { return FoamValue("uniform " + v.text); }

FoamValue vector_field(const std::vector<std::array<double, 3>>& values) {
  std::vector<FoamValue> items;
  items.reserve(values.size());
  for (auto& x : values) items.push_back(vector(x));
  FoamValue v = list(std::move(items), true);
  v.text = "nonuniform List<vector> " + std::to_string(values.size());
  return v;
}

FoamValue scalar_field(const std::vector<double>& values) {
  std::vector<FoamValue> items(values.begin(), values.end());
  FoamValue v = list(std::move(items), true);
  v.text = "nonuniform List<scalar> " + std::to_string(values.size());
  return v;
}

FoamValue dimensions(const std::array<int, 7>& dims) {
  std::string s = "[";
  for (int i = 0; i < 7; ++i) s += (i ? " " : "") + std::to_string(dims[i]);
  return FoamValue(s + "]");
}

FoamValue dimensioned(const std::array<int, 7>& dims, double value) {
  return FoamValue(dimensions(dims).text + " " + number_text(value));
}

FoamValue ref(const std::string& name) { return FoamValue("$" + name); }

FoamValue join(const std::vector<FoamValue>& parts) {
  std::ostringstream s;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i) s << ' ';
    write_value(s, parts[i], 0);
  }
  return FoamValue(s.str());
}

}  // namespace foam

FoamDictionary& FoamDictionary::set(const std::string& key, FoamValue value) {
  for (auto& [k, v] : entries_)
    if (k == key) {
      v = std::move(value);
      return *this;
    }
  entries_.emplace_back(key, std::move(value));
  return *this;
}

FoamDictionary& FoamDictionary::sub(const std::string& key) {
  for (auto& [k, v] : entries_)
    if (k == key && v.kind == FoamValue::Kind::dictionary) return *v.dict;
  entries_.emplace_back(key, foam::named("", FoamDictionary{}));
  return *entries_.back().second.dict;
}

FoamDictionary& FoamDictionary::directive(const std::string& line) {
  entries_.emplace_back("", FoamValue(line));
  return *this;
}

bool FoamDictionary::contains(const std::string& key) const {
  for (auto& [k, v] : entries_)
    if (k == key) return true;
  return false;
}

const FoamValue& FoamDictionary::at(const std::string& key) const {
  for (auto& [k, v] : entries_)
    if (k == key) return v;
  throw std::out_of_range("no entry " + key);
}

std::string FoamDictionary::body(int indent) const {
  std::ostringstream s;
  for (auto& [key, v] : entries_) {
    if (key.empty()) {
      s << pad(indent) << v.text << "\n";
      continue;
    }
    s << pad(indent) << key;
    if (v.kind == FoamValue::Kind::dictionary && v.text.empty()) {
      s << "\n" << pad(indent) << "{\n" << v.dict->body(indent + 1) << pad(indent) << "}\n";
      continue;
    }
    // Keys are padded to a column as in OpenFOAM's own files.
    s << std::string(key.size() < 16 ? 16 - key.size() : 1, ' ');
    write_value(s, v, indent);
    s << ";\n";
  }
  return s.str();
}

std::string foam_file_text(const std::string& foam_class, const std::string& object, const FoamDictionary& dict,
                           const std::string& location) {
  FoamDictionary header;
  header.set("version", "2.0").set("format", "ascii").set("class", foam_class);
  if (!location.empty()) header.set("location", "\"" + location + "\"");
  header.set("object", object);
  std::ostringstream s;
  s << "/*--------------------------------*- C++ -*----------------------------------*\\\n"
       "  Written by mpapic (mpapic foam) from the case file; OpenFOAM v1912 syntax.\n"
       "\\*---------------------------------------------------------------------------*/\n"
    << "FoamFile\n{\n" << header.body(1) << "}\n"
    << "// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n\n"
    << dict.body(0)
    << "\n// ************************************************************************* //\n";
  return s.str();
}

void write_foam_file(const std::filesystem::path& file, const std::string& foam_class, const std::string& object,
                     const FoamDictionary& dict, const std::string& location) {
  std::filesystem::create_directories(file.parent_path());
  write_text_file(file, foam_file_text(foam_class, object, dict, location));
}

// ---- reading fields back -------------------------------------------------------------

namespace {

// Tokens of an OpenFOAM ascii file: punctuation ( ) { } ; [ ] and words; comments dropped.
std::vector<std::string> tokenize(const std::string& s) {
  std::vector<std::string> out;
  std::size_t i = 0, n = s.size();
  while (i < n) {
    char c = s[i];
    if (std::isspace(static_cast<unsigned char>(c))) { ++i; continue; }
    if (c == '/' && i + 1 < n && s[i + 1] == '/') { while (i < n && s[i] != '\n') ++i; continue; }
    if (c == '/' && i + 1 < n && s[i + 1] == '*') {
      std::size_t e = s.find("*/", i + 2);
      i = e == std::string::npos ? n : e + 2;
      continue;
    }
    if (std::string("(){};[]").find(c) != std::string::npos) { out.emplace_back(1, c); ++i; continue; }
    if (c == '"') {
      std::size_t e = s.find('"', i + 1);
      e = e == std::string::npos ? n : e + 1;
      out.push_back(s.substr(i, e - i));
      i = e;
      continue;
    }
    std::size_t b = i;
    while (i < n && !std::isspace(static_cast<unsigned char>(s[i])) && std::string("(){};[]\"").find(s[i]) == std::string::npos) ++i;
    out.push_back(s.substr(b, i - b));
  }
  return out;
}

struct FieldParser {
  const std::vector<std::string>& t;
  std::size_t p = 0;
  std::string file;

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(file + ": cannot read the field: " + what);
  }
  const std::string& peek() const {
    if (p >= t.size()) fail("unexpected end of file");
    return t[p];
  }
  std::string next() { std::string s = peek(); ++p; return s; }
  void expect(const std::string& s) {
    if (next() != s) fail("expected '" + s + "' near token " + std::to_string(p));
  }
  double number(const std::string& s) const {
    try { return std::stod(s); } catch (...) { fail("expected a number, got '" + s + "'"); }
  }
  // One value: a scalar or "(x y z)".
  std::array<double, 3> item() {
    if (peek() == "(") {
      ++p;
      std::array<double, 3> v{0, 0, 0};
      for (int i = 0; i < 3; ++i) v[i] = number(next());
      expect(")");
      return v;
    }
    return {number(next()), 0, 0};
  }
  // After "uniform" or "nonuniform List<T>": the values; returns whether uniform.
  bool values(std::vector<std::array<double, 3>>& out) {
    std::string kind = next();
    if (kind == "uniform") { out = {item()}; return true; }
    if (kind != "nonuniform") fail("expected uniform or nonuniform, got '" + kind + "'");
    next();  // List<vector> / List<scalar>
    std::size_t count = static_cast<std::size_t>(number(next()));
    out.clear();
    if (peek() == "{") {  // N{value}: every element the same
      ++p;
      auto v = item();
      expect("}");
      out.assign(count, v);
      return false;
    }
    expect("(");
    out.reserve(count);
    while (peek() != ")") out.push_back(item());
    ++p;
    if (out.size() != count) fail("list announces " + std::to_string(count) + " values, holds " + std::to_string(out.size()));
    return false;
  }
  // Skips one entry value up to its ';' (or a sub-dictionary).
  void skip_entry() {
    int depth = 0;
    while (true) {
      std::string s = next();
      if (s == "(" || s == "{" || s == "[") ++depth;
      if (s == ")" || s == "}" || s == "]") --depth;
      if (depth == 0 && (s == ";" || s == "}")) return;
    }
  }
};

// A field written with `writeFormat binary` keeps its header and keywords as text but
// holds each `List<scalar>` / `List<vector>` as raw little-endian doubles between the
// parentheses (header arch "LSB;label=32;scalar=64"). Those lists are rewritten as the
// ascii lists the tokenizer reads; other binary lists are refused.
std::string binary_lists_as_text(const std::string& text, const std::string& file) {
  const auto header = text.find("FoamFile");
  const auto header_end = header == std::string::npos ? header : text.find('}', header);
  if (header_end == std::string::npos) return text;
  const std::string head = text.substr(header, header_end - header);
  const auto format = head.find("format");
  if (format == std::string::npos || head.find("binary", format) > head.find(';', format)) return text;
  auto fail = [&](const std::string& what) -> std::runtime_error {
    return std::runtime_error(file + ": cannot read the binary field: " + what);
  };
  if (const auto arch = head.find("arch"); arch != std::string::npos) {
    const auto open = head.find('"', arch), close = open == std::string::npos ? open : head.find('"', open + 1);
    const std::string a = close == std::string::npos ? "" : head.substr(open + 1, close - open - 1);
    if (a.find("LSB") == std::string::npos || a.find("scalar=64") == std::string::npos)
      throw fail("arch: expected \"LSB;label=32;scalar=64\" (little-endian doubles)");
  }
  std::string out = text.substr(0, header_end);
  std::ostringstream values;
  values << std::setprecision(17);
  std::size_t at = header_end;
  for (std::size_t list; (list = text.find("List<", at)) != std::string::npos;) {
    const auto close = text.find('>', list);
    if (close == std::string::npos) throw fail("List< without >");
    const std::string type = text.substr(list + 5, close - list - 5);
    const int components = type == "scalar" ? 1 : type == "vector" ? 3 : 0;
    if (components == 0) throw fail("List<" + type + ">: expected List<scalar> or List<vector>");
    std::size_t i = close + 1;
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    std::size_t count = 0, digits = 0;
    for (; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); ++i, ++digits) {
      count = count * 10 + std::size_t(text[i] - '0');
      if (count > text.size()) throw fail("a list longer than the file");
    }
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    if (digits == 0 || i >= text.size() || text[i] != '(') throw fail("List<" + type + "> without its count and '('");
    const std::size_t bytes = count * components * sizeof(double);
    if (text.size() - i - 1 < bytes + 1 || text[i + 1 + bytes] != ')')
      throw fail("List<" + type + "> of " + std::to_string(count) + " values: the data do not end in ')'");
    values.str("");
    values << type << "> " << count << " (";
    for (std::size_t k = 0; k < count; ++k) {
      double v[3];
      std::memcpy(v, text.data() + i + 1 + k * components * sizeof(double), components * sizeof(double));
      if (components == 1) values << ' ' << v[0];
      else values << " (" << v[0] << ' ' << v[1] << ' ' << v[2] << ')';
    }
    values << " )";
    out.append(text, at, list + 5 - at);
    out += values.str();
    at = i + 2 + bytes;
  }
  return out + text.substr(at);
}

}  // namespace

FoamFieldValues read_foam_field(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  std::stringstream buf;
  buf << in.rdbuf();
  auto tokens = tokenize(binary_lists_as_text(buf.str(), file.string()));
  FieldParser f{tokens, 0, file.string()};
  FoamFieldValues out;
  bool have_internal = false;
  while (f.p < tokens.size()) {
    std::string key = f.next();
    if (key == "internalField") {
      out.uniform = f.values(out.internal);
      f.expect(";");
      have_internal = true;
    } else if (key == "boundaryField") {
      f.expect("{");
      while (f.peek() != "}") {
        std::string patch = f.next();
        f.expect("{");
        while (f.peek() != "}") {
          std::string k = f.next();
          if (k == "value") {
            f.values(out.patches[patch]);
            f.expect(";");
          } else {
            f.skip_entry();
          }
        }
        f.expect("}");
      }
      f.expect("}");
    } else {
      f.skip_entry();
    }
  }
  if (!have_internal) f.fail("no internalField");
  return out;
}

}  // namespace mpapic
