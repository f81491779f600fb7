// mpapic forces FORCES.csv [--obstacle NAME] [--from T] [--to T] [--window W] [--force shared|surface|cv]
// [--json]: one obstacle's c_D and c_L statistics, St and the lift's noise floor
// (compare/force_statistics.hpp). Exit 2 on bad input, naming the file and the column.
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>

#include "apps/commands.hpp"
#include "compare/force_statistics.hpp"
#include "compare/run_inputs.hpp"

namespace mpapic::apps {

namespace {
struct Options {
  std::string file, obstacle, force = "shared";
  double from = -std::numeric_limits<double>::infinity(), to = std::numeric_limits<double>::infinity();
  double window = 0.02, psd_fmax = compare::default_psd_fmax;
  std::optional<double> length, velocity;
  bool json = false, series = false;
};

int run_forces(const Options& a) {
  using namespace compare;
  const TimeSeriesTable table = reading(a.file, [&] { return read_time_series_csv(a.file); });
  if (!table.warning.empty()) std::cerr << "warning: " << table.warning << "\n";
  ForceStatisticsOptions o;
  try {
    o.force = force_kind_from_name(a.force);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--") + e.what());
  }
  o.obstacle = a.obstacle;
  if (o.obstacle.empty())  // the first obstacle the file has
    for (const std::string& c : table.columns)
      if (c.size() > 3 && c.ends_with("_cd")) {
        o.obstacle = c.substr(0, c.size() - 3);
        break;
      }
  if (o.obstacle.empty()) throw InputError(a.file + ": no column <obstacle>_cd (is this a forces.csv?)");
  o.from = a.from, o.to = a.to, o.window = a.window, o.psd_fmax = a.psd_fmax;
  // St's U and L: the file's own head (what its coefficients were scaled by); the options
  // only for a file without one, so a number never silently disagrees with its scale.
  const auto head = read_forces_head(a.file);
  if (auto it = head.find(o.obstacle); it != head.end()) {
    if (a.length || a.velocity) {
      char b[200];
      std::snprintf(b, sizeof b, ": its head states U = %.9g, L = %.9g for ", it->second.velocity, it->second.length);
      throw InputError(a.file + b + o.obstacle + "; --length and --velocity are only for files without one");
    }
    o.scale = it->second;
  } else if (a.length && a.velocity) {
    o.scale = ForceScale{*a.velocity, *a.length, "--velocity, --length"};
  } else if (a.length || a.velocity) {
    throw InputError(a.file + ": states no U, L for " + o.obstacle + "; give both --length and --velocity");
  }
  const ForceStatistics s = force_statistics(table, a.file, o);
  if (a.json) {
    nlohmann::json j = force_statistics_json(s, a.series);
    j["file"] = a.file;
    j["force"] = a.force;
    std::cout << j.dump(1) << "\n";
  } else {
    std::cout << force_statistics_text(s);
  }
  return 0;
}
}  // namespace

void add_forces_command(CLI::App& app) {
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("forces", "Summarise a forces.csv: c_D, c_L (raw and filtered), St, the lift PSD's noise floor");
  cmd->add_option("FORCES", opt->file, "forces.csv of either solver")->required();
  cmd->add_option("--obstacle", opt->obstacle, "obstacle name (default: the first <name>_cd column)");
  cmd->add_option("--from", opt->from, "first time of the window (default: the first sample)");
  cmd->add_option("--to", opt->to, "last time of the window (default: the last sample)");
  cmd->add_option("--window", opt->window, "centred moving average's width, time units (default 0.02)");
  cmd->add_option("--force", opt->force, "shared (<o>_cd), surface (<o>_cd_surface) or cv (<o>_cd_cv)");
  cmd->add_option("--psd-fmax", opt->psd_fmax, "top of the noise floor's band, 1 / time (default 100)");
  cmd->add_option("--length", opt->length, "St's L, only for a file whose head states none");
  cmd->add_option("--velocity", opt->velocity, "St's U, only for a file whose head states none");
  cmd->add_flag("--json", opt->json, "print JSON (compare/benchmarks.md) instead of text");
  cmd->add_flag("--series", opt->series, "with --json: also the curves over the window and the lift PSD");
  returns_code(cmd, [opt] { return run_forces(*opt); });
}

}  // namespace mpapic::apps
