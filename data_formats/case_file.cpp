#include "data_formats/case_file.hpp"
#include "data_formats/case_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include <unistd.h>

#include <climits>

#include <toml++/toml.h>

namespace mpapic {

const char* to_string(SideType t) {
  switch (t) {
    case SideType::periodic: return "periodic";
    case SideType::no_slip: return "no-slip";
    case SideType::free_slip: return "free-slip";
    case SideType::inflow: return "inflow";
    case SideType::outflow: return "outflow";
  }
  return "?";
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

bool valid_utf8(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const unsigned c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      ++i;
      continue;
    }
    int n = 0;
    unsigned lo = 0x80, hi = 0xBF;  // the second byte's range: no overlong forms, no surrogates
    if (c >= 0xC2 && c <= 0xDF) n = 1;
    else if (c >= 0xE0 && c <= 0xEF) n = 2, lo = c == 0xE0 ? 0xA0 : lo, hi = c == 0xED ? 0x9F : hi;
    else if (c >= 0xF0 && c <= 0xF4) n = 3, lo = c == 0xF0 ? 0x90 : lo, hi = c == 0xF4 ? 0x8F : hi;
    else return false;
    if (i + n >= s.size()) return false;
    const unsigned d = static_cast<unsigned char>(s[i + 1]);
    if (d < lo || d > hi) return false;
    for (int k = 2; k <= n; ++k)
      if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return false;
    i += n + 1;
  }
  return true;
}

std::uint64_t machine_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? std::uint64_t(pages) * std::uint64_t(page) : 0;
}

std::uint64_t estimated_run_bytes(const Case& c) {
  // Peak resident memory of `mpapic run`, measured per cell (grid fields, the pressure
  // solver's levels) and per particle (position, channels, affine matrices): 2D 487 + 88 ppc
  // bytes, 3D 584 + 216 ppc (one-step runs at 512^2 / 64^3, ppc 1 and 16 / 8), with a
  // quarter more for what longer runs add (vector growth, the boundary fix-up).
  const bool three = c.domain.dim == 3;
  const double per_cell = three ? 730.0 : 610.0, per_particle = three ? 270.0 : 110.0;
  double cells = 1;
  for (int a = 0; a < c.domain.dim; ++a) cells *= c.domain.cells[a];
  const double bytes = cells * (per_cell + per_particle * c.apic.particles_per_cell) + 64e6;  // + the program
  return bytes > 1.8e19 ? UINT64_MAX : static_cast<std::uint64_t>(bytes);
}

namespace {

std::string bytes_text(double b) {
  std::ostringstream s;
  s.precision(3);
  if (b >= 1e12) s << b / 1e12 << " TB";
  else if (b >= 1e9) s << b / 1e9 << " GB";
  else s << b / 1e6 << " MB";
  return s.str();
}

std::string where(const toml::source_region& src, const std::string& fallback) {
  std::string file = src.path ? *src.path : fallback;
  if (src.begin.line == 0) return file;
  return file + ":" + std::to_string(src.begin.line);
}

std::string describe(const toml::node& n) {
  std::ostringstream s;
  switch (n.type()) {
    case toml::node_type::string: s << "the string \"" << *n.value<std::string>() << "\""; break;
    case toml::node_type::integer: s << "the integer " << *n.value<std::int64_t>(); break;
    case toml::node_type::floating_point: s << "the number " << *n.value<double>(); break;
    case toml::node_type::boolean: s << (*n.value<bool>() ? "true" : "false"); break;
    case toml::node_type::array: s << "an array of " << n.as_array()->size(); break;
    case toml::node_type::table: s << "a table"; break;
    default: s << "a date/time"; break;
  }
  return s.str();
}

// Where each overridden key came from ("--set micropolar.nu_t=-1"), by dotted path;
// toml++ does not keep source positions on copied nodes. Set for the duration of parse_case.
thread_local const std::map<std::string, std::string>* override_origin = nullptr;

// Reads one table: every access names the key; finish() rejects keys nobody asked for.
class TableReader {
 public:
  TableReader(const toml::table& t, std::string prefix, std::string file)
      : t_(t), prefix_(std::move(prefix)), file_(std::move(file)) {}

  bool has(const std::string& key) { known_.insert(key); return t_.contains(key); }
  std::string path(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }

  // Where `key` was given: file:line, or the --set that set it.
  std::string location(const std::string& key) const {
    const toml::node* n = t_.get(key);
    if (override_origin && override_origin->count(path(key))) return override_origin->at(path(key));
    return n ? where(n->source(), file_) : where(t_.source(), file_);
  }

  [[noreturn]] void fail(const std::string& key, const std::string& expected) const {
    const toml::node* n = t_.get(key);
    std::string got = n ? ", got " + describe(*n) : " (missing)";
    throw CaseError(location(key) + ": " + path(key) + ": expected " + expected + got);
  }

  double number(const std::string& key, std::optional<double> def, const std::string& expected = "a number",
                std::function<bool(double)> ok = {}) {
    known_.insert(key);
    const toml::node* n = t_.get(key);
    if (!n) {
      if (def) return *def;
      fail(key, expected);
    }
    auto v = n->value<double>();  // integers convert
    if (!v || !n->is_number() || !std::isfinite(*v) || (ok && !ok(*v))) fail(key, expected);
    return *v;
  }
  double positive(const std::string& key, std::optional<double> def) {
    return number(key, def, "a number > 0", [](double x) { return x > 0; });
  }
  double non_negative(const std::string& key, std::optional<double> def) {
    return number(key, def, "a number >= 0", [](double x) { return x >= 0; });
  }
  std::int64_t integer(const std::string& key, std::optional<std::int64_t> def, const std::string& expected,
                       std::function<bool(std::int64_t)> ok = {}) {
    known_.insert(key);
    const toml::node* n = t_.get(key);
    if (!n) {
      if (def) return *def;
      fail(key, expected);
    }
    auto v = n->value_exact<std::int64_t>();
    if (!v || (ok && !ok(*v))) fail(key, expected);
    return *v;
  }
  std::string string(const std::string& key, std::optional<std::string> def) {
    known_.insert(key);
    const toml::node* n = t_.get(key);
    if (!n) {
      if (def) return *def;
      fail(key, "a string");
    }
    auto v = n->value_exact<std::string>();
    if (!v) fail(key, "a string");
    if (!valid_utf8(*v)) fail(key, "a string of valid UTF-8");
    return *v;
  }
  // A name that becomes part of a CSV column header ("NAME_ux") and of file contents.
  std::string csv_name(const std::string& key, const std::string& def) {
    const std::string v = string(key, def);
    const bool ok = !v.empty() && std::none_of(v.begin(), v.end(), [](char ch) {
      return ch == ',' || ch == '"' || ch == '\'' || static_cast<unsigned char>(ch) < 0x20 || ch == 0x7F;
    });
    if (!ok) fail(key, "a non-empty name without commas, quotes or control characters (it heads CSV columns)");
    return v;
  }
  // An integer narrowed to int: the range is checked on the 64-bit value first, so
  // 2147483648 is refused rather than wrapped to -2147483648.
  int bounded(const std::string& key, std::optional<std::int64_t> def, std::int64_t lo, std::int64_t hi,
              std::function<bool(std::int64_t)> ok = {}, const std::string& expected = "") {
    const std::string what = !expected.empty() ? expected
                                               : "an integer from " + std::to_string(lo) + " to " + std::to_string(hi);
    return static_cast<int>(integer(key, def, what, [&](std::int64_t v) { return v >= lo && v <= hi && (!ok || ok(v)); }));
  }
  template <class E>
  E choice(const std::string& key, std::optional<E> def, const std::vector<std::pair<const char*, E>>& options) {
    std::string expected = "one of";
    for (std::size_t i = 0; i < options.size(); ++i) expected += (i ? ", \"" : " \"") + std::string(options[i].first) + "\"";
    known_.insert(key);
    const toml::node* n = t_.get(key);
    if (!n) {
      if (def) return *def;
      fail(key, expected);
    }
    auto v = n->value_exact<std::string>();
    if (v)
      for (auto& [name, e] : options)
        if (*v == name) return e;
    fail(key, expected);
  }
  std::vector<double> numbers(const std::string& key, std::optional<std::vector<double>> def, std::size_t count,
                              const std::string& expected) {
    known_.insert(key);
    const toml::node* n = t_.get(key);
    if (!n) {
      if (def) return *def;
      fail(key, expected);
    }
    const toml::array* a = n->as_array();
    if (!a || (count && a->size() != count)) fail(key, expected);
    std::vector<double> out;
    for (auto& e : *a) {
      auto v = e.value<double>();
      if (!v || !e.is_number() || !std::isfinite(*v)) fail(key, expected);
      out.push_back(*v);
    }
    return out;
  }
  Vec3d vec(const std::string& key, std::optional<Vec3d> def, int dim) {
    std::optional<std::vector<double>> d;
    if (def) d = std::vector<double>(def->begin(), def->begin() + dim);
    auto v = numbers(key, d, dim, "an array of " + std::to_string(dim) + " numbers");
    Vec3d out{0, 0, 0};
    std::copy(v.begin(), v.end(), out.begin());
    return out;
  }
  const toml::table* table(const std::string& key) {
    known_.insert(key);
    const toml::node* n = t_.get(key);
    if (!n) return nullptr;
    if (!n->as_table()) fail(key, "a table");
    return n->as_table();
  }
  const toml::table& raw() const { return t_; }
  const std::string& file() const { return file_; }

  void finish() const {
    for (auto&& [k, v] : t_) {
      std::string key(k.str());
      if (known_.count(key)) continue;
      std::string best;
      std::size_t best_d = 1000;
      for (auto& cand : known_) {
        std::size_t d = edit_distance(key, cand);
        if (d < best_d) best_d = d, best = cand;
      }
      std::string msg = where(v.source(), file_) + ": unknown key " + path(key);
      if (!best.empty() && best_d <= std::max<std::size_t>(3, key.size() / 2)) msg += " (did you mean " + path(best) + "?)";
      else if (!known_.empty()) {
        msg += " (known keys:";
        for (auto& c : known_) msg += " " + c;
        msg += ")";
      }
      throw CaseError(msg);
    }
  }

 private:
  const toml::table& t_;
  std::string prefix_, file_;
  std::set<std::string> known_;
};

// Applies "a.b.c=value" to the document. Array-of-tables elements are addressed by index.
void apply_override(toml::table& root, const std::string& spec, std::map<std::string, std::string>& origins) {
  auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0)
    throw CaseError("--set " + spec + ": expected key=value, e.g. micropolar.nu_t=0.02");
  std::string key = spec.substr(0, eq), value = spec.substr(eq + 1);
  std::vector<std::string> parts;
  std::stringstream ks(key);
  for (std::string p; std::getline(ks, p, '.');) parts.push_back(p);
  std::string origin = "--set " + spec;
  if (key.back() == '.' || std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); }))
    throw CaseError(origin + ": the key \"" + key + "\" has an empty part; expected names joined by dots, e.g. micropolar.nu_t");
  if (!valid_utf8(spec)) throw CaseError(origin + ": expected valid UTF-8");
  std::string dotted;  // the path as TableReader names it: obstacle[0].radius
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value, origin);
  } catch (const toml::parse_error&) {
    parsed = toml::table{{"v", value}};  // a bare word is a string: --set initial.type=rest
  }
  toml::table* t = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = t->get(parts[i]);
    if (n && n->is_array()) {
      char* end = nullptr;
      long idx = std::strtol(parts[i + 1].c_str(), &end, 10);
      toml::array* a = n->as_array();
      if (*end || idx < 0 || static_cast<std::size_t>(idx) >= a->size() || !a->get(idx)->is_table())
        throw CaseError(origin + ": " + parts[i] + " has " + std::to_string(a->size()) +
                        " entries; expected an index from 0 to " + std::to_string(a->size() ? a->size() - 1 : 0));
      t = a->get(idx)->as_table();
      dotted += (dotted.empty() ? "" : ".") + parts[i] + "[" + std::to_string(idx) + "]";
      ++i;
      if (i + 1 >= parts.size()) throw CaseError(origin + ": expected a key after the index");
      continue;
    }
    if (!n) n = &t->insert_or_assign(parts[i], toml::table{}).first->second;
    if (!n->is_table()) throw CaseError(origin + ": " + parts[i] + " is not a table");
    t = n->as_table();
    dotted += (dotted.empty() ? "" : ".") + parts[i];
  }
  origins[(dotted.empty() ? "" : dotted + ".") + parts.back()] = origin;
  parsed.get("v")->visit([&](auto& node) { t->insert_or_assign(parts.back(), node); });
}

SideType parse_side(TableReader& r, const std::string& key) {
  return r.choice<SideType>(key, std::nullopt,
                            {{"periodic", SideType::periodic}, {"no-slip", SideType::no_slip},
                             {"free-slip", SideType::free_slip}, {"inflow", SideType::inflow},
                             {"outflow", SideType::outflow}});
}

void read_domain(TableReader& root, Case& c) {
  const toml::table* t = root.table("domain");
  if (!t) root.fail("domain", "a [domain] table with dim, size, cells and boundary");
  TableReader r(*t, "domain", root.file());
  auto& d = c.domain;
  d.dim = r.bounded("dim", std::nullopt, 2, 3, {}, "2 or 3");
  d.origin = r.vec("origin", Vec3d{0, 0, 0}, d.dim);
  d.size = r.vec("size", std::nullopt, d.dim);
  for (int a = 0; a < d.dim; ++a)
    if (d.size[a] <= 0) r.fail("size", "positive lengths");
  const std::string cells_expected = "an array of " + std::to_string(d.dim) + " integers from 4 to 2^31 - 1";
  auto cells = r.numbers("cells", std::nullopt, d.dim, cells_expected);
  for (int a = 0; a < d.dim; ++a) {
    if (cells[a] != std::floor(cells[a]) || cells[a] < 4 || cells[a] > INT_MAX) r.fail("cells", cells_expected);
    d.cells[a] = static_cast<int>(cells[a]);
  }

  double h = d.size[0] / d.cells[0];
  for (int a = 1; a < d.dim; ++a)
    if (std::abs(d.size[a] / d.cells[a] - h) > 1e-9 * h)
      r.fail("cells", "square cells: size/cells equal on every axis (h = " + std::to_string(h) + " along x)");
  const toml::table* b = r.table("boundary");
  if (!b) r.fail("boundary", "a table of sides, e.g. { x_min = \"periodic\", ... }");
  TableReader br(*b, "domain.boundary", root.file());
  d.boundary.fill(SideType::periodic);
  for (int s = 0; s < 2 * d.dim; ++s) d.boundary[s] = parse_side(br, side_names[s]);
  br.finish();
  if (const toml::table* wv = r.table("wall_velocity")) {
    TableReader wr(*wv, "domain.wall_velocity", root.file());
    for (int s = 0; s < 2 * d.dim; ++s) {
      if (!wv->contains(side_names[s])) { wr.has(side_names[s]); continue; }
      if (d.boundary[s] != SideType::no_slip) wr.fail(side_names[s], "a velocity only on a \"no-slip\" side");
      d.wall_velocity[s] = wr.vec(side_names[s], std::nullopt, d.dim);
      if (d.wall_velocity[s][s / 2] != 0) wr.fail(side_names[s], "a velocity tangential to the wall (normal component 0)");
    }
    wr.finish();
  }
  for (int a = 0; a < d.dim; ++a)
    if ((d.boundary[2 * a] == SideType::periodic) != (d.boundary[2 * a + 1] == SideType::periodic))
      br.fail(side_names[2 * a], std::string("periodic on both ") + side_names[2 * a] + " and " + side_names[2 * a + 1] +
                                     " or on neither");
  r.finish();
}

// apic.splitting and apic.predictor, the two choices of the pressure-transport splitting.
// An old five-way name of apic.splitting sets both, with a note; beside it apic.predictor
// would say the predictor twice, so it is refused.
void read_splitting(TableReader& r, ApicSpec& a, std::vector<std::string>& notes) {
  const toml::node* n = r.raw().get("splitting");
  const std::optional<std::string> given = n ? n->value_exact<std::string>() : std::nullopt;
  for (const auto& old : old_splitting_names()) {
    if (!given || *given != old.name) continue;
    r.has("splitting");
    if (r.has("predictor"))
      r.fail("predictor", std::string("no apic.predictor beside apic.splitting = \"") + old.name +
                              "\", the old name that sets it (write apic.splitting = \"" +
                              enum_name(splitting_names(), old.splitting) + "\" and apic.predictor)");
    a.splitting = old.splitting;
    a.predictor = old.predictor;
    notes.push_back(r.location("splitting") + ": apic.splitting = \"" + old.name +
                    "\" is the old name of apic.splitting = \"" + enum_name(splitting_names(), old.splitting) +
                    "\" with apic.predictor = \"" + enum_name(pressure_predictor_names(), old.predictor) + "\"");
    return;
  }
  a.splitting = r.choice<Splitting>("splitting", a.splitting, splitting_names());
  a.predictor = r.choice<PressurePredictor>("predictor", a.predictor, pressure_predictor_names());
}

void read_sections(TableReader& root, Case& c) {
  const int dim = c.domain.dim;
  if (const toml::table* t = root.table("case")) {
    TableReader r(*t, "case", root.file());
    c.name = r.string("name", c.name);
    c.description = r.string("description", "");
    r.finish();
  }
  if (const toml::table* t = root.table("fluid")) {
    TableReader r(*t, "fluid", root.file());
    c.fluid.nu = r.non_negative("nu", 0.0);
    c.fluid.density = r.positive("density", 1.0);
    c.fluid.gravity = r.vec("gravity", Vec3d{0, 0, 0}, dim);
    r.finish();
  }
  if (const toml::table* t = root.table("micropolar")) {
    TableReader r(*t, "micropolar", root.file());
    auto& m = c.micropolar;
    m.model = r.choice<MicropolarModel>("model", m.model, {{"graphics", MicropolarModel::graphics}, {"eringen", MicropolarModel::eringen}});
    m.nu_t = r.non_negative("nu_t", m.nu_t);
    m.theta = r.positive("theta", m.theta);
    m.gamma = r.non_negative("gamma", m.gamma);
    m.scheme = r.choice<ExchangeScheme>("scheme", m.scheme, exchange_scheme_names());
    m.exchange_on = r.choice<ExchangeOn>("exchange_on", m.exchange_on, {{"grid", ExchangeOn::grid}, {"particle", ExchangeOn::particle}});
    m.wall = r.choice<WallMicrorotation>("wall_microrotation", m.wall,
                                         {{"no-spin", WallMicrorotation::no_spin},
                                          {"half-vorticity", WallMicrorotation::half_vorticity},
                                          {"rigid", WallMicrorotation::rigid}});
    if (m.exchange_on == ExchangeOn::particle && m.scheme != ExchangeScheme::explicit_euler &&
        m.scheme != ExchangeScheme::semi_implicit)
      r.fail("scheme", "explicit or semi-implicit with exchange_on = \"particle\" (the coupled schemes solve on the grid)");
    r.finish();
  }
  c.apic.particles_per_cell = dim == 2 ? 4 : 8;
  if (const toml::table* t = root.table("apic")) {
    TableReader r(*t, "apic", root.file());
    auto& a = c.apic;
    a.kernel = r.choice<Kernel>("kernel", a.kernel, {{"linear", Kernel::linear}, {"quadratic", Kernel::quadratic}});
    a.particles_per_cell = r.bounded("particles_per_cell", a.particles_per_cell, 1, 64);
    a.seed = static_cast<std::uint64_t>(r.integer("seed", 1, "an integer >= 0", [](auto v) { return v >= 0; }));
    a.advection = r.choice<Advection>("advection", a.advection, {{"rk2", Advection::rk2}, {"rk3", Advection::rk3}});
    read_splitting(r, a, c.notes);
    a.force = r.choice<ForceMeasure>("force", a.force, {{"surface", ForceMeasure::surface}, {"control-volume", ForceMeasure::control_volume}});
    r.finish();
  }
  if (const toml::table* t = root.table("pressure")) {
    TableReader r(*t, "pressure", root.file());
    auto& p = c.pressure;
    p.tolerance = r.number("tolerance", p.tolerance, "a number in (0, 0.1]", [](double x) { return x > 0 && x <= 0.1; });
    p.max_iterations = r.bounded("max_iterations", p.max_iterations, 1, INT_MAX);
    p.solids = r.choice<SolidMethod>("solids", p.solids, {{"fractions", SolidMethod::fractions}, {"voxels", SolidMethod::voxels}});
    r.finish();
  }
  if (const toml::table* t = root.table("viscosity")) {
    TableReader r(*t, "viscosity", root.file());
    auto& v = c.viscosity;
    v.tolerance = r.number("tolerance", v.tolerance, "a number in (0, 0.1]", [](double x) { return x > 0 && x <= 0.1; });
    r.finish();
  }
  {
    const toml::table* t = root.table("time");
    if (!t) root.fail("time", "a [time] table with end and output_interval");
    TableReader r(*t, "time", root.file());
    auto& tm = c.time;
    tm.end = r.positive("end", std::nullopt);
    tm.cfl = r.number("cfl", tm.cfl, "a number in (0, 10]", [](double x) { return x > 0 && x <= 10; });
    tm.output_interval = r.positive("output_interval", std::nullopt);
    tm.max_dt = r.non_negative("max_dt", 0.0);
    tm.blowup_cfl = r.number("blowup_cfl", std::max(5.0, 5 * tm.cfl), "a number > time.cfl", [&](double x) { return x > tm.cfl; });
    tm.checkpoint_interval = r.non_negative("checkpoint_interval", 0.0);
    r.finish();
  }
  if (const toml::table* t = root.table("initial")) {
    TableReader r(*t, "initial", root.file());
    auto& in = c.initial;
    in.type = r.choice<InitialType>("type", std::nullopt,
                                    {{"rest", InitialType::rest}, {"uniform", InitialType::uniform},
                                     {"taylor_green", InitialType::taylor_green}, {"shear_layer", InitialType::shear_layer},
                                     {"double_shear_layer", InitialType::double_shear_layer},
                                     {"abc", InitialType::abc}, {"taylor_green_vortex", InitialType::taylor_green_vortex}});
    in.velocity = r.number("velocity", 1.0);
    in.microrotation = r.number("microrotation", 0.0);
    in.direction = r.vec("direction", Vec3d{1, 0, 0}, dim);
    double len = std::sqrt(in.direction[0] * in.direction[0] + in.direction[1] * in.direction[1] + in.direction[2] * in.direction[2]);
    if (len == 0) r.fail("direction", "a non-zero vector");
    for (double& x : in.direction) x /= len;
    in.plane = r.choice<std::string>("plane", std::string("xy"), {{"xy", "xy"}, {"yz", "yz"}, {"zx", "zx"}});
    if (dim == 2 && in.plane != "xy") r.fail("plane", "\"xy\" in 2D");
    in.abc = r.vec("abc", Vec3d{1, 1, 1}, 3);
    in.thickness = r.positive("thickness", in.thickness);
    in.perturbation = r.non_negative("perturbation", in.perturbation);
    in.modes = r.bounded("modes", 1, 1, INT_MAX);
    in.modes_z = r.bounded("modes_z", 0, 0, INT_MAX);
    if (dim == 2 && in.modes_z != 0) r.fail("modes_z", "0 in 2D (it modulates the shear layer's perturbation along z)");
    if (in.type == InitialType::abc && dim != 3) r.fail("type", "\"abc\" only in 3D (domain.dim = 3)");
    if (in.type == InitialType::taylor_green_vortex && dim != 3)
      r.fail("type", "\"taylor_green_vortex\" only in 3D (domain.dim = 3; the 2D vortex is \"taylor_green\")");
    // The 3D vortex has no exact microrotation partner: it starts with w = 0, so a B(0) would be ignored.
    if (in.type == InitialType::taylor_green_vortex && in.microrotation != 0)
      r.fail("microrotation", "0 with type \"taylor_green_vortex\" (it starts without microrotation)");
    r.finish();
  }
  if (const toml::table* t = root.table("inflow")) {
    TableReader r(*t, "inflow", root.file());
    c.inflow.given = true;
    c.inflow.profile = r.choice<InflowProfile>("profile", std::nullopt, {{"uniform", InflowProfile::uniform}, {"parabolic", InflowProfile::parabolic}});
    c.inflow.max_velocity = r.positive("max_velocity", std::nullopt);
    r.finish();
  }
  for (int s = 0; s < 2 * dim; ++s)
    if (c.domain.boundary[s] == SideType::inflow && !c.inflow.given)
      root.fail("inflow", std::string("an [inflow] table (profile, max_velocity) because domain.boundary.") + side_names[s] +
                              " is \"inflow\"");
}

bool inside_domain(const DomainSpec& d, const Vec3d& x, double margin) {
  for (int a = 0; a < d.dim; ++a)
    if (x[a] - margin <= d.origin[a] || x[a] + margin >= d.origin[a] + d.size[a]) return false;
  return true;
}

void read_obstacles(TableReader& root, Case& c) {
  const int dim = c.domain.dim;
  root.has("obstacle");
  const toml::node* n = root.raw().get("obstacle");
  if (!n) return;
  const toml::array* arr = n->as_array();
  if (!arr) root.fail("obstacle", "an array of tables ([[obstacle]])");
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::table* t = arr->get(i)->as_table();
    std::string prefix = "obstacle[" + std::to_string(i) + "]";
    if (!t) throw CaseError(where(arr->get(i)->source(), root.file()) + ": " + prefix + ": expected a table");
    TableReader r(*t, prefix, root.file());
    ObstacleSpec o;
    o.name = r.csv_name("name", "obstacle" + std::to_string(i));
    o.shape = r.choice<ObstacleShape>("shape", std::nullopt,
                                      {{"disc", ObstacleShape::disc}, {"sphere", ObstacleShape::sphere},
                                       {"cylinder", ObstacleShape::cylinder}, {"box", ObstacleShape::box}});
    if (dim == 2 && o.shape != ObstacleShape::disc && o.shape != ObstacleShape::box) r.fail("shape", "\"disc\" or \"box\" in 2D");
    if (dim == 3 && o.shape == ObstacleShape::disc) r.fail("shape", "\"sphere\", \"cylinder\" or \"box\" in 3D");
    o.center = r.vec("center", std::nullopt, dim);
    double extent = 0;
    if (o.shape == ObstacleShape::box) {
      o.size = r.vec("size", std::nullopt, dim);
      for (int a = 0; a < dim; ++a) {
        if (o.size[a] <= 0) r.fail("size", "positive edge lengths");
        extent = std::max(extent, 0.5 * o.size[a]);
      }
    } else {
      o.radius = r.positive("radius", std::nullopt);
      extent = o.radius;
    }
    o.axis = dim == 3 ? r.vec("axis", Vec3d{0, 0, 1}, 3) : Vec3d{0, 0, 1};
    double len = std::sqrt(o.axis[0] * o.axis[0] + o.axis[1] * o.axis[1] + o.axis[2] * o.axis[2]);
    if (len == 0) r.fail("axis", "a non-zero vector");
    for (double& x : o.axis) x /= len;
    o.angular_velocity = r.number("angular_velocity", 0.0);
    o.reference_length = o.shape == ObstacleShape::box ? o.size[1] : 2 * o.radius;
    // The flow's own speed scale, so that a changed inflow.max_velocity keeps c_D right.
    o.reference_velocity = c.inflow.given ? inflow_mean_speed(c) : 1.0;
    if (const toml::table* ref = r.table("reference")) {
      TableReader rr(*ref, prefix + ".reference", root.file());
      o.reference_velocity_given = rr.has("velocity");
      o.reference_velocity = rr.positive("velocity", o.reference_velocity);
      o.reference_length = rr.positive("length", o.reference_length);
      rr.finish();
    }
    // An obstacle wider than the domain: say so on its own size, not only on its centre.
    double smallest = 1e300;
    for (int a = 0; a < dim; ++a)
      if (o.shape != ObstacleShape::cylinder || std::abs(o.axis[a]) <= 0.999) smallest = std::min(smallest, c.domain.size[a]);
    if (2 * extent >= smallest)
      r.fail(o.shape == ObstacleShape::box ? "size" : "radius",
             "an obstacle smaller than the domain (its extent " + std::to_string(2 * extent) + " >= the domain's " +
                 std::to_string(smallest) + ")");
    // A cylinder spans the domain along its axis; only its cross-section must fit.
    DomainSpec cross = c.domain;
    if (o.shape == ObstacleShape::cylinder)
      for (int a = 0; a < 3; ++a)
        if (std::abs(o.axis[a]) > 0.999) cross.size[a] = 1e300, cross.origin[a] = -5e299;
    if (!inside_domain(cross, o.center, extent))
      r.fail("center", "an obstacle that lies inside the domain with fluid around it (centre " + std::to_string(extent) +
                           " or more from every side)");
    r.finish();
    c.obstacles.push_back(o);
  }
}

void read_probes(TableReader& root, Case& c) {
  root.has("probe");
  const toml::node* n = root.raw().get("probe");
  if (!n) return;
  const toml::array* arr = n->as_array();
  if (!arr) root.fail("probe", "an array of tables ([[probe]])");
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::table* t = arr->get(i)->as_table();
    std::string prefix = "probe[" + std::to_string(i) + "]";
    if (!t) throw CaseError(where(arr->get(i)->source(), root.file()) + ": " + prefix + ": expected a table");
    TableReader r(*t, prefix, root.file());
    ProbeSpec p;
    p.name = r.csv_name("name", "probe" + std::to_string(i));
    p.position = r.vec("position", std::nullopt, c.domain.dim);
    if (!inside_domain(c.domain, p.position, 0)) r.fail("position", "a point inside the domain");
    r.finish();
    c.probes.push_back(p);
  }
}

void read_tools(TableReader& root, Case& c) {
  if (const toml::table* t = root.table("openfoam")) {
    TableReader r(*t, "openfoam", root.file());
    auto& f = c.openfoam;
    f.mesh = r.choice<FoamMesh>("mesh", f.mesh, {{"matched", FoamMesh::matched}, {"bodyfitted", FoamMesh::bodyfitted}});
    f.solver = r.choice<std::string>("solver", f.solver, {{"pimpleFoam", "pimpleFoam"}, {"icoFoam", "icoFoam"}});
    f.max_courant = r.number("max_courant", f.max_courant, "a number in (0, 5]", [](double x) { return x > 0 && x <= 5; });
    f.np = r.bounded("np", 1, 1, 65536);
    f.far_field_at_grid = r.choice<bool>("far_field", f.far_field_at_grid, {{"graded", false}, {"grid", true}});
    // far_field = "grid" sets the O-grid's face count and far cell from h: one source for each.
    for (const char* key : {"obstacle_faces", "far_cell"})
      if (f.far_field_at_grid && r.has(key))
        r.fail(key, std::string("no ") + key + " with far_field = \"grid\" (that sizes the O-grid from domain.cells; "
                        "remove the key or set far_field = \"graded\")");
    f.obstacle_faces = r.bounded("obstacle_faces", f.obstacle_faces, 16, 1 << 20, [](auto v) { return v % 4 == 0; },
                                 "a multiple of 4 from 16 to 1048576");
    f.wall_cell = r.non_negative("wall_cell", f.wall_cell);
    f.far_cell = r.non_negative("far_cell", f.far_cell);
    f.convection = r.choice<std::string>("convection", f.convection,
                                         {{"linear", "linear"}, {"linearUpwind", "linearUpwind"}});
    f.time_scheme = r.choice<std::string>("time_scheme", f.time_scheme, {{"backward", "backward"}, {"Euler", "Euler"}});
    f.decomposition = r.choice<std::string>("decomposition", f.decomposition,
                                            {{"auto", "auto"}, {"scotch", "scotch"}, {"hierarchical", "hierarchical"}, {"simple", "simple"}});
    f.write_format = r.choice<std::string>("write_format", f.write_format, {{"ascii", "ascii"}, {"binary", "binary"}});
    r.finish();
  }
  c.limits.memory_bytes = machine_memory_bytes();
  if (const toml::table* t = root.table("limits")) {
    TableReader r(*t, "limits", root.file());
    const double gb = r.positive("memory_gb", std::nullopt);
    c.limits.memory_bytes = gb * 1e9 >= 1.8e19 ? UINT64_MAX : static_cast<std::uint64_t>(gb * 1e9);
    c.limits.memory_given = true;
    r.finish();
  }
  if (const toml::table* t = root.table("compare")) {
    TableReader r(*t, "compare", root.file());
    auto& cm = c.compare;
    cm.high_k_fraction = r.number("high_k_fraction", cm.high_k_fraction, "a number in (0, 1)", [](double x) { return x > 0 && x < 1; });
    cm.average_from = r.non_negative("average_from", 0.0);
    cm.window = r.numbers("window", std::vector<double>{}, 0, "an array [x0, x1, y0, y1(, z0, z1)]");
    if (!cm.window.empty() && cm.window.size() != static_cast<std::size_t>(2 * c.domain.dim))
      r.fail("window", "an array of " + std::to_string(2 * c.domain.dim) + " numbers [lo, hi] per axis");
    cm.wall_band = static_cast<int>(r.integer("wall_band", cm.wall_band, "an integer >= 0 (cells)", [](auto v) { return v >= 0; }));
    cm.mask_taper = r.number("mask_taper", cm.mask_taper, "a number of cells in [0, 32]", [](double x) { return x >= 0 && x <= 32; });
    cm.q_threshold = r.number("q_threshold", cm.q_threshold, "a number > 0", [](double x) { return x > 0; });
    r.finish();
  }
  if (const toml::table* t = root.table("benchmark")) {
    TableReader r(*t, "benchmark", root.file());
    for (const char* key : {"strouhal", "cd_max", "cl_max", "cd_mean", "cl_amplitude"}) {
      if (!t->contains(key)) { r.has(key); continue; }
      auto v = r.numbers(key, std::nullopt, 2, "an interval [low, high]");
      if (v[0] > v[1]) r.fail(key, "an interval [low, high] with low <= high");
      c.benchmark[key] = {v[0], v[1]};
    }
    r.finish();
  }
}

// Before anything is allocated: a grid the machine cannot hold is bad input (exit 2), not
// an abort minutes later.
void check_limits(TableReader& root, const Case& c) {
  TableReader r(*root.table("domain"), "domain", root.file());
  const std::uint64_t need = estimated_run_bytes(c);
  if (c.limits.memory_bytes > 0 && need > c.limits.memory_bytes) {
    std::string grid;
    for (int a = 0; a < c.domain.dim; ++a) grid += (a ? " x " : "") + std::to_string(c.domain.cells[a]);
    r.fail("cells", "a grid that fits in memory: " + grid + " cells with apic.particles_per_cell = " +
                        std::to_string(c.apic.particles_per_cell) + " need about " + bytes_text(double(need)) +
                        " (estimate), over the limit of " + bytes_text(double(c.limits.memory_bytes)) +
                        (c.limits.memory_given ? " (limits.memory_gb)" : " (this machine's memory; [limits] memory_gb sets another)"));
  }
  double total = 1;
  for (int a = 0; a < c.domain.dim; ++a) total *= c.domain.cells[a];
  if (total > INT_MAX) r.fail("cells", "at most 2^31 - 1 cells in total (the solver's grid index)");
}

}  // namespace

Case parse_case(const std::string& toml_text, const std::string& source_name, const std::vector<std::string>& overrides) {
  toml::table doc;
  try {
    doc = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& e) {
    throw CaseError(where(e.source(), source_name) + ": " + std::string(e.description()));
  }
  std::map<std::string, std::string> origins;
  for (auto& o : overrides) apply_override(doc, o, origins);
  override_origin = &origins;
  struct Reset { ~Reset() { override_origin = nullptr; } } reset;

  Case c;
  c.source = source_name;
  c.name = std::filesystem::path(source_name).stem().string();
  c.overrides = overrides;
  TableReader root(doc, "", source_name);
  read_domain(root, c);
  read_sections(root, c);
  read_obstacles(root, c);
  read_probes(root, c);
  read_tools(root, c);
  root.finish();
  check_limits(root, c);
  for (double t : {c.time.output_interval})
    if (t > c.time.end) throw CaseError(source_name + ": time.output_interval: expected at most time.end");
  std::ostringstream s;
  s << doc;
  c.resolved_toml = s.str();
  return c;
}

Case load_case(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  std::ifstream in(file);
  if (!in) throw CaseError(file.string() + ": cannot open the case file");
  std::stringstream buf;
  buf << in.rdbuf();
  Case c = parse_case(buf.str(), file.string(), overrides);
  c.source = file;
  return c;
}

}  // namespace mpapic
