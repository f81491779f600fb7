#include "batch/pair_plan.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

namespace mpapic {

namespace {
double parse_number(const std::string& text, const std::string& option) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw CaseError(option + ": expected a number, got \"" + text + "\"");
}
}  // namespace

std::vector<PairRun> plan_runs(const std::vector<std::string>& nu_t,
                               const std::vector<std::string>& theta) {
  if (nu_t.empty()) throw CaseError("--nu-t: expected at least one value, e.g. --nu-t 0,0.01,0.02");
  for (const auto& v : nu_t)
    if (parse_number(v, "--nu-t") < 0) throw CaseError("--nu-t: expected values >= 0, got " + v);
  for (const auto& t : theta)
    if (!(parse_number(t, "--theta") > 0)) throw CaseError("--theta: expected values > 0, got " + t);
  const std::vector<std::string> thetas = theta.empty() ? std::vector<std::string>{""} : theta;
  std::vector<PairRun> runs;
  std::set<std::string> seen;
  for (const auto& t : thetas) {
    for (const auto& v : nu_t) {
      PairRun r;
      r.nu_t = v;
      r.theta = t;
      r.label = "apic_nut" + v + (thetas.size() > 1 ? "_theta" + t : "");
      r.overrides.push_back("micropolar.nu_t=" + v);
      if (!t.empty()) r.overrides.push_back("micropolar.theta=" + t);
      if (!seen.insert(r.label).second) throw CaseError("--nu-t/--theta: " + r.label + " given twice");
      runs.push_back(r);
    }
  }
  return runs;
}

std::string foam_reference_text(const Case& c, const std::string& mesh, int np) {
  static const std::set<std::string> ignored = {"micropolar", "apic", "compare", "benchmark"};
  std::istringstream in(c.resolved_toml);
  std::ostringstream out;
  bool skipping = false;
  for (std::string line; std::getline(in, line);) {
    const auto first = line.find_first_not_of(" \t");
    if (first != std::string::npos && line[first] == '[') {
      // A table header: [name], [name.sub] or [[name]]; skip the ignored ones wholly.
      std::string name = line.substr(first);
      name.erase(0, name.find_first_not_of('['));
      name = name.substr(0, name.find_first_of(".]"));
      skipping = ignored.count(name) > 0;
    }
    if (!skipping) out << line << "\n";
  }
  out << "# foam options\nmesh = " << mesh << "\nnp = " << np << "\n";
  return out.str();
}

std::string foam_reference_key(const Case& c, const std::string& mesh, int np) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : foam_reference_text(c, mesh, np)) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

}  // namespace mpapic
