// mpapic check METRICS.json --reference REF.json [--update [--accept "reason"]]: gate CI on
// stored metrics. Exit 0: all pass (or the reference rewritten); 1: some metric outside its
// tolerance (with --update: a failing row not accepted, nothing written); 2: bad input.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "compare/report/check.hpp"

namespace mpapic::apps {

namespace {

int run_check(const std::string& metrics_path, const std::string& reference_path, bool update,
              const std::string& default_tolerance, const std::string& accept_reason) {
  MetricsFile m;
  try {
    m = read_metrics_file(metrics_path);
  } catch (const std::exception& e) {  // a wrong type inside: name the file
    const std::string what = e.what();
    throw ReferenceError(what.starts_with(metrics_path) ? what : metrics_path + ": " + what);
  }
  ReferenceMetrics ref;
  const bool exists = std::filesystem::exists(reference_path);
  if (exists) {
    ref = read_reference(reference_path);
  } else if (update && !default_tolerance.empty()) {
    // A first reference: every numeric metric, one tolerance; edit the file to refine.
    const Tolerance t = parse_tolerance(default_tolerance);
    for (const auto& [k, v] : m.metrics)
      if (v.is_number()) ref.metrics[k] = ReferenceEntry{std::nullopt, t, ""};
  } else {
    throw ReferenceError(reference_path + ": cannot open the reference file" +
                         (update ? " (to create one, add --default-tolerance relative:0.1)" : ""));
  }
  if (ref.metrics.empty()) throw ReferenceError(reference_path + ": metrics: names no metric");

  const auto rows = check_metrics(m, ref);
  std::cout << "mpapic check " << metrics_path << " against " << reference_path
            << (update ? " (as it was before --update)" : "") << "\n"
            << format_check_table(rows);
  int failed = 0, bad = 0;
  for (const auto& r : rows) {
    if (r.bad_input()) {
      ++bad;
      std::cerr << "error: " << metrics_path << ": metrics." << r.metric << ": "
                << (r.status == CheckStatus::missing ? "missing (named in " + reference_path + ")"
                                                     : std::string("not a number (null or text)"))
                << "\n";
    } else if (!r.passed()) {
      ++failed;
    }
  }
  if (bad) return 2;
  if (update) {
    const ReferenceUpdate up = updated_reference(ref, m, update_provenance(m), accept_reason);
    if (!up.refused.empty()) {
      std::cerr << "error: " << reference_path << ": not updated (left as it was): " << up.refused.size()
                << " row(s) fail their gate:\n";
      for (const auto& why : up.refused) std::cerr << "  " << why << "\n";
      return 1;
    }
    write_reference(reference_path, up.reference);
    std::cout << "wrote " << reference_path << " (" << ref.metrics.size()
              << " metrics, tolerances kept, values from " << metrics_path << ")\n";
    for (const auto& k : up.accepted) std::cout << "  accepted " << k << ": \"" << accept_reason << "\"\n";
    return 0;
  }
  std::cout << (failed ? std::to_string(failed) + " of " + std::to_string(rows.size()) + " metrics FAIL\n"
                       : "all " + std::to_string(rows.size()) + " metrics pass\n");
  return failed ? 1 : 0;
}

}  // namespace

void add_check_command(CLI::App& app) {
  struct Options {
    std::string metrics, reference, default_tolerance, accept;
    bool update = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "check", "Check a metrics.json against a stored reference (exit 0 pass, 1 fail, 2 bad input)");
  cmd->add_option("METRICS", opt->metrics, "metrics.json written by mpapic compare")->required();
  cmd->add_option("--reference", opt->reference, "reference file, e.g. tests/reference/NAME.json")->required();
  CLI::Option* update = cmd->add_flag("--update", opt->update,
                                      "write the reference anew from METRICS (values and provenance; tolerances kept); "
                                      "refused if a row fails, unless --accept");
  cmd->add_option("--accept", opt->accept,
                  "with --update: move failing rows too, recording this reason, the time and the git revision in each")
      ->needs(update)
      ->check([](const std::string& s) {
        return s.find_first_not_of(" \t") == std::string::npos ? std::string("expected a reason, got an empty text")
                                                               : std::string();
      });
  cmd->add_option("--default-tolerance", opt->default_tolerance,
                  "with --update on a new file: tolerance for every metric, e.g. relative:0.1, "
                  "absolute:0.05, interval:0.29:0.31");
  returns_code(cmd, [opt] {
    try {
      return run_check(opt->metrics, opt->reference, opt->update, opt->default_tolerance, opt->accept);
    } catch (const std::filesystem::filesystem_error& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 2;
    }
  });
}

}  // namespace mpapic::apps
