// mpapic check METRICS.json --reference REF.json [--update [--accept "reason"]]: gate CI on
// stored metrics. Exit 0: all pass (or the reference rewritten); 1: some metric outside its
// tolerance (with --update: a failing row not accepted, nothing written); 2: bad input.
// mpapic check M1.json M2.json ... --reference REF.json --ensemble: tolerances from the
// spread of runs that differ only in apic.seed (check/check.hpp).
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <vector>

#include "apps/commands.hpp"
#include "check/check.hpp"

namespace mpapic::apps {

namespace {

MetricsFile read_named(const std::string& metrics_path) {
  try {
    return read_metrics_file(metrics_path);
  } catch (const std::exception& e) {  // a wrong type inside: name the file
    const std::string what = e.what();
    throw ReferenceError(what.starts_with(metrics_path) ? what : metrics_path + ": " + what);
  }
}

int refused(const std::string& reference_path, const std::vector<std::string>& why) {
  std::cerr << "error: " << reference_path << ": not updated (left as it was): " << why.size()
            << " row(s) fail their gate:\n";
  for (const auto& w : why) std::cerr << "  " << w << "\n";
  return 1;
}

int run_ensemble(const std::vector<std::string>& paths, const std::string& reference_path, double false_failure,
                 const std::string& accept_reason) {
  std::vector<MetricsFile> members;
  for (const auto& p : paths) members.push_back(read_named(p));
  const ReferenceMetrics ref = read_reference(reference_path);
  nlohmann::json provenance = update_provenance(members.front());
  provenance["written_by"] = "mpapic check --ensemble";
  for (const auto& m : members) provenance["ensemble_members"].push_back(std::filesystem::absolute(m.path).lexically_normal().string());
  const EnsembleUpdate up = ensemble_reference(ref, members, false_failure, provenance, accept_reason);
  if (!up.refused.empty()) return refused(reference_path, up.refused);
  write_reference(reference_path, up.reference);
  std::cout << "wrote " << reference_path << ": " << up.gated.size() << " rows gated by the spread of " << members.size()
            << " members (+-" << up.k << " spreads x sqrt(1 + 1/" << members.size() << "), chance of a false failure "
            << false_failure << ")\n";
  for (const auto& k : up.gated) {
    const auto& e = up.reference.metrics.at(k);
    std::cout << "  " << k << ": " << e.ensemble->mean << " +- " << e.tolerance.amount << " (spread " << e.ensemble->stdev
              << "; was " << e.ensemble->replaced.substr(0, e.ensemble->replaced.find(':')) << ")\n";
  }
  for (const auto& k : up.deterministic) std::cout << "  " << k << ": the seed does not move it; tolerance kept\n";
  for (const auto& b : up.bands) std::cout << "  " << b << " (band kept)\n";
  for (const auto& w : up.band_too_narrow) std::cerr << "warning: " << reference_path << ": " << w << " (fails by chance alone)\n";
  for (const auto& k : up.accepted) std::cout << "  accepted " << k << ": \"" << accept_reason << "\"\n";
  return 0;
}

int run_check(const std::string& metrics_path, const std::string& reference_path, bool update,
              const std::string& default_tolerance, const std::string& accept_reason) {
  const MetricsFile m = read_named(metrics_path);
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
    if (!up.refused.empty()) return refused(reference_path, up.refused);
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
    std::vector<std::string> metrics;
    std::string reference, default_tolerance, accept;
    bool update = false, ensemble = false;
    double false_failure = 0.01;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "check", "Check a metrics.json against a stored reference (exit 0 pass, 1 fail, 2 bad input)");
  cmd->add_option("METRICS", opt->metrics, "metrics.json written by mpapic compare (with --ensemble: one per seed)")->required();
  cmd->add_option("--reference", opt->reference, "reference file, e.g. tests/reference/NAME.json")->required();
  CLI::Option* update = cmd->add_flag("--update", opt->update,
                                      "write the reference anew from METRICS (values and provenance; tolerances kept); "
                                      "refused if a row fails, unless --accept");
  cmd->add_option("--accept", opt->accept,
                  "with --update: move failing rows too, recording this reason, the time and the git revision in each")
      ->check([](const std::string& s) {
        return s.find_first_not_of(" \t") == std::string::npos ? std::string("expected a reason, got an empty text")
                                                               : std::string();
      });
  CLI::Option* ensemble = cmd->add_flag(
      "--ensemble", opt->ensemble,
      "METRICS are runs differing only in apic.seed: write each row's tolerance from their spread (Student t "
      "prediction interval) and its value as their mean; rows the seed does not move and intervals keep theirs");
  cmd->add_option("--false-failure", opt->false_failure,
                  "with --ensemble: chance that a run of the same physics fails some row (default 0.01)")
      ->needs(ensemble);
  ensemble->excludes(update);
  cmd->add_option("--default-tolerance", opt->default_tolerance,
                  "with --update on a new file: tolerance for every metric, e.g. relative:0.1, "
                  "absolute:0.05, interval:0.29:0.31");
  returns_code(cmd, [opt] {
    try {
      if (!opt->accept.empty() && !opt->update && !opt->ensemble) {
        std::cerr << "error: --accept: needs --update or --ensemble (it moves failing rows of a reference being written)\n";
        return 2;
      }
      if (opt->ensemble) return run_ensemble(opt->metrics, opt->reference, opt->false_failure, opt->accept);
      if (opt->metrics.size() != 1) {
        std::cerr << "error: METRICS: expected one metrics.json (several only with --ensemble), got " << opt->metrics.size() << "\n";
        return 2;
      }
      return run_check(opt->metrics.front(), opt->reference, opt->update, opt->default_tolerance, opt->accept);
    } catch (const std::filesystem::filesystem_error& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 2;
    }
  });
}

}  // namespace mpapic::apps
