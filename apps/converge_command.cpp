// mpapic converge CASE.toml --levels 3 --out DIR: a mesh-convergence study. One child
// `mpapic pair` per level into DIR/level<i>_<cells>, the case's domain.cells times 2^i
// (h, h/2, h/4, ...); then DIR/convergence.json (each metric's observed order, Richardson
// estimate and GCI; the test runs' distance from OpenFOAM per level:
// compare/convergence.hpp) and the report DIR/report/index.html.
// Exit 0: every level compared; 1: a level failed (the others are still used); 2: bad input.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "compare/convergence.hpp"
#include "compare/run_inputs.hpp"
#include "process/child_process.hpp"
#include "data_formats/case_file.hpp"
#include "data_formats/json_file.hpp"
#include "data_formats/metrics.hpp"
#include "data_formats/provenance.hpp"

namespace mpapic::apps {

namespace {
// `mpapic ARGS` as a child of this very build (/proc/self/exe: a relink meanwhile changes nothing).
ChildResult run_self(const std::vector<std::string>& args, const std::filesystem::path& log,
                     const std::function<void(const std::string&)>& on_line) {
  ChildSpec spec = self_child_spec(args);
  spec.log = log;
  spec.on_line = on_line;
  return ChildProcess(std::move(spec)).wait();
}
}  // namespace
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Options {
  std::string case_file, out, mesh;
  std::vector<std::string> nu_t{"0", "0.01"}, overrides;
  int levels = 3;
  bool quiet = false;
};

std::string cells_text(const std::array<int, 3>& c, int dim, const char* sep) {
  std::string s;
  for (int a = 0; a < dim; ++a) s += (a ? sep : "") + std::to_string(c[a]);
  return s;
}

int run_converge(const Options& opt) {
  if (opt.levels < 2) throw CaseError("--levels: expected an integer >= 2 (3 for an observed order)");
  json provenance = provenance_block();
  const Case base = load_case(opt.case_file, opt.overrides);
  const fs::path out = opt.out;
  fs::create_directories(out / "logs");
  std::string nus;
  for (const auto& v : opt.nu_t) nus += (nus.empty() ? "" : ",") + v;

  json levels = json::array();
  std::string reference;
  bool failed = false;
  for (int i = 0; i < opt.levels; ++i) {
    std::array<int, 3> cells = base.domain.cells;
    for (int a = 0; a < base.domain.dim; ++a) cells[a] <<= i;
    const std::string tag = "level" + std::to_string(i) + "_" + cells_text(cells, base.domain.dim, "x");
    const fs::path dir = out / tag;
    std::vector<std::string> args{"pair", opt.case_file, "--out", dir.string(), "--nu-t", nus};
    for (const auto& s : opt.overrides) args.insert(args.end(), {"--set", s});
    args.insert(args.end(), {"--set", "domain.cells=[" + cells_text(cells, base.domain.dim, ",") + "]"});
    if (!opt.mesh.empty()) args.insert(args.end(), {"--mesh", opt.mesh});
    if (opt.quiet) args.push_back("--quiet");
    std::cout << "[converge " << i + 1 << "/" << opt.levels << " " << tag << "] start\n" << std::flush;
    const fs::path log = out / "logs" / (tag + ".log");
    fs::remove(log);
    const ChildResult r = run_self(args, log, [&](const std::string& line) {
      if (!opt.quiet || line.rfind("[pair", 0) == 0) std::cout << "[converge " << tag << "] " << line << "\n" << std::flush;
    });
    json level = {{"cells", std::vector<int>(cells.begin(), cells.begin() + base.domain.dim)},
                  {"h", base.domain.size[0] / cells[0]}, {"dir", tag}, {"log", "logs/" + tag + ".log"},
                  {"seconds", r.seconds}, {"status", r.ok() ? "ok" : "failed"}};
    const fs::path metrics = dir / "compare" / "metrics.json";
    if (fs::exists(metrics)) {
      json doc;
      try {
        doc = read_metrics_json(metrics);
      } catch (const std::runtime_error& e) {
        throw compare::InputError(e.what());  // names the file; exit 2
      }
      level["metrics"] = doc["metrics"];
      if (doc.contains("reference") && doc["reference"].contains("label")) reference = doc["reference"]["label"].get<std::string>();
      if (!r.ok()) level["status"] = "partial";  // a run failed; the rest was compared
    } else {
      level["metrics"] = json::object();
      level["status"] = "failed";
    }
    if (!r.ok()) level["failure"] = r.describe(), failed = true;
    std::cout << "[converge " << i + 1 << "/" << opt.levels << " " << tag << "] " << level["status"].get<std::string>()
              << " after " << std::lround(r.seconds) << " s\n" << std::flush;
    levels.push_back(level);
  }

  json compared = json::array();
  for (auto& l : levels)
    if (!l["metrics"].empty()) compared.push_back(l);
  json doc;
  doc["schema"] = "mpapic.convergence";
  doc["case"] = base.name;
  doc["case_file"] = fs::absolute(opt.case_file).lexically_normal().string();
  doc["overrides"] = opt.overrides;
  doc["nu_t"] = opt.nu_t;
  doc["refinement_ratio"] = 2;
  doc["reference"] = reference;
  finish_provenance(provenance);
  doc["provenance"] = provenance;
  doc["levels"] = levels;
  const bool all = compared.size() == levels.size();
  doc["metrics"] = all ? compare::convergence_table(compared) : json::array();
  doc["distance"] = all ? compare::distance_table(compared, reference) : json::array();
  write_json_file(doc, out / "convergence.json");
  std::cout << "[converge] wrote " << (out / "convergence.json").string() << "\n";

  const ChildResult r = run_self({"report", out.string()}, out / "logs" / "report.log",
                               [](const std::string& line) { std::cout << line << "\n"; });
  if (!r.ok()) failed = true;
  return failed ? 1 : 0;
}

}  // namespace

void add_converge_command(CLI::App& app) {
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "converge", "Mesh convergence: mpapic pair at h, h/2, h/4...; observed order, Richardson, GCI; distance per level");
  cmd->add_option("CASE", opt->case_file, "case file (TOML); its domain.cells is the coarsest level")->required();
  cmd->add_option("--out", opt->out, "study directory: DIR/level<i>_<cells>/, DIR/convergence.json, DIR/report/")->required();
  cmd->add_option("--levels", opt->levels, "number of levels, each twice as fine (default 3)");
  cmd->add_option("--nu-t", opt->nu_t, "micropolar nu_t values per level (default 0,0.01)")->delimiter(',');
  cmd->add_option("--mesh", opt->mesh, "OpenFOAM mesh: matched | bodyfitted (default: the case's)");
  cmd->add_option("--set", opt->overrides, "override a case key at every level: --set time.end=1");
  cmd->add_flag("--quiet", opt->quiet, "only step lines (full output in DIR/logs and each level's logs)");
  returns_code(cmd, [opt] { return run_converge(*opt); });  // CaseError: exit 2 (main.cpp)
}

}  // namespace mpapic::apps
