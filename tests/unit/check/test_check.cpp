// mpapic check: the gate CI relies on. Each test writes hand-made metrics and reference
// files and asserts the verdict, so a check that passes a value outside its tolerance,
// fails one inside, or silently skips a missing metric makes a test fail.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "check/check.hpp"

namespace fs = std::filesystem;
using namespace mpapic;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("mpapic_check_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return path / name;
  }
};

const char* metrics_text = R"({
  "schema": "mpapic.metrics", "schema_version": 2,
  "case": {"name": "vortex_sheet_2d"},
  "provenance": {"version": "0.1.0", "git_revision": "abc"},
  "metrics": {
    "openfoam.enstrophy": 100.0,
    "apic_nut0.01.ratio_enstrophy": 1.30,
    "apic_nut0.01.high_k_energy": 0.0021,
    "openfoam.strouhal": 0.300,
    "apic_nut0.ratio_vortex_count": 1.0
  }
})";

const char* reference_text = R"({
  "metrics": {
    "openfoam.enstrophy": {"value": 104.0, "tolerance": "relative", "amount": 0.05},
    "apic_nut0.01.ratio_enstrophy": {"value": 1.25, "tolerance": "absolute", "amount": 0.1},
    "openfoam.strouhal": {"value": 0.3, "tolerance": "interval", "min": 0.295, "max": 0.305,
                          "note": "Schaefer-Turek 2D-2"}
  }
})";

CheckStatus status_of(const std::vector<CheckRow>& rows, const std::string& key) {
  for (const auto& r : rows)
    if (r.metric == key) return r.status;
  ADD_FAILURE() << "no row for " << key;
  return CheckStatus::fail;
}

}  // namespace

// The three tolerance kinds at and across their edges; NaN is never a pass.
TEST(CheckTolerance, KindsAtTheirEdges) {
  Tolerance abs{ToleranceKind::absolute, 0.1, 0, 0};
  EXPECT_TRUE(abs.admits(1.1, 1.0 + 1e-12));
  EXPECT_TRUE(abs.admits(0.9, 1.0));
  EXPECT_FALSE(abs.admits(1.1001, 1.0));
  Tolerance rel{ToleranceKind::relative, 0.05, 0, 0};
  EXPECT_TRUE(rel.admits(-104.9, -100.0));  // relative to |ref|, sign kept
  EXPECT_FALSE(rel.admits(-105.1, -100.0));
  EXPECT_FALSE(rel.admits(100.0, -100.0));
  EXPECT_FALSE(rel.admits(1e-300, 0.0));    // zero reference: only an exact match
  EXPECT_TRUE(rel.admits(0.0, 0.0));
  Tolerance iv{ToleranceKind::interval, 0, 0.295, 0.305};
  EXPECT_TRUE(iv.admits(0.295, std::nullopt));
  EXPECT_TRUE(iv.admits(0.305, 99.0));      // the reference value does not matter
  EXPECT_FALSE(iv.admits(0.3051, 0.3));
  EXPECT_FALSE(abs.admits(std::numeric_limits<double>::quiet_NaN(), 1.0));
  EXPECT_FALSE(iv.admits(std::numeric_limits<double>::infinity(), 0.3));
}

TEST(Check, AllInsideTolerancePass) {
  TempDir d;
  const auto m = read_metrics_file(d.write("metrics.json", metrics_text));
  const auto ref = read_reference(d.write("ref.json", reference_text));
  const auto rows = check_metrics(m, ref);
  ASSERT_EQ(rows.size(), 3u);  // one row per reference entry; extra metrics are not checked
  for (const auto& r : rows) EXPECT_TRUE(r.passed()) << r.metric;
  const std::string table = format_check_table(rows);
  EXPECT_NE(table.find("openfoam.enstrophy"), std::string::npos);
  EXPECT_NE(table.find("rel 5%"), std::string::npos);
  EXPECT_NE(table.find("[0.295, 0.305]"), std::string::npos);
}

TEST(Check, OutsideToleranceFailsOnlyThatMetric) {
  TempDir d;
  std::string text = metrics_text;
  text.replace(text.find("1.30"), 4, "1.36");     // 0.11 from 1.25: outside absolute 0.1
  text.replace(text.find("0.300"), 5, "0.3060");  // above the published interval
  const auto rows = check_metrics(read_metrics_file(d.write("m.json", text)),
                                  read_reference(d.write("ref.json", reference_text)));
  EXPECT_EQ(status_of(rows, "apic_nut0.01.ratio_enstrophy"), CheckStatus::fail);
  EXPECT_EQ(status_of(rows, "openfoam.strouhal"), CheckStatus::fail);
  EXPECT_EQ(status_of(rows, "openfoam.enstrophy"), CheckStatus::pass);
}

TEST(Check, MissingAndNullMetricsAreBadInputNotPass) {
  TempDir d;
  std::string text = metrics_text;
  text.replace(text.find("\"openfoam.enstrophy\": 100.0"), 27, "\"openfoam.enstrophy\": null");
  text.replace(text.find("\"openfoam.strouhal\""), 19, "\"openfoam.st\"");
  const auto rows = check_metrics(read_metrics_file(d.write("m.json", text)),
                                  read_reference(d.write("ref.json", reference_text)));
  EXPECT_EQ(status_of(rows, "openfoam.enstrophy"), CheckStatus::not_a_number);
  EXPECT_EQ(status_of(rows, "openfoam.strouhal"), CheckStatus::missing);
  for (const auto& r : rows)
    if (r.metric != "apic_nut0.01.ratio_enstrophy") {
      EXPECT_TRUE(r.bad_input()) << r.metric;
    }
}

// A template entry (value null, from a hand-written reference) cannot pass before --update.
TEST(Check, TemplateEntryWithoutValueFails) {
  TempDir d;
  const auto rows = check_metrics(
      read_metrics_file(d.write("m.json", metrics_text)),
      read_reference(d.write("r.json", R"({"metrics": {"openfoam.enstrophy": {"value": null,
        "tolerance": "relative", "amount": 0.5}}})")));
  EXPECT_EQ(status_of(rows, "openfoam.enstrophy"), CheckStatus::no_reference_value);
}

// Bad reference files: the error names the file and the key that is wrong.
TEST(Check, BadReferenceNamesFileAndKey) {
  TempDir d;
  auto expect_error = [&](const std::string& text, const std::string& must_contain) {
    const auto file = d.write("bad.json", text);
    try {
      read_reference(file);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const ReferenceError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(file.string()), std::string::npos) << what;
      EXPECT_NE(what.find(must_contain), std::string::npos) << what;
    }
  };
  expect_error(R"({"metrics": {"a.x": {"value": 1, "tolerance": "percent", "amount": 1}}})", "metrics.a.x.tolerance");
  expect_error(R"({"metrics": {"a.x": {"value": 1, "tolerance": "relative"}}})", "amount");
  expect_error(R"({"metrics": {"a.x": {"value": 1, "tolerance": "absolute", "amount": -1}}})", "a.x.amount");
  expect_error(R"({"metrics": {"a.x": {"value": 1, "tolerance": "interval", "min": 2, "max": 1}}})", "min > max");
  expect_error(R"({"metrics": {"a.x": {"value": "1", "tolerance": "absolute", "amount": 1}}})", "a.x.value");
  expect_error(R"({"metric": {}})", "metrics");
  expect_error(R"({"metrics": {)", "not valid JSON");
  EXPECT_THROW(read_reference(d.path / "absent.json"), ReferenceError);
  EXPECT_THROW(read_metrics_file(d.write("nometrics.json", R"({"schema": "mpapic.metrics", "schema_version": 2})")),
               ReferenceError);
  EXPECT_THROW(read_metrics_file(d.write("otherschema.json", R"({"schema": "x", "metrics": {}})")), ReferenceError);
}

TEST(Check, ParseToleranceText) {
  EXPECT_EQ(parse_tolerance("relative:0.1").kind, ToleranceKind::relative);
  EXPECT_DOUBLE_EQ(parse_tolerance("absolute:0.05").amount, 0.05);
  const Tolerance iv = parse_tolerance("interval:0.29:0.31");
  EXPECT_DOUBLE_EQ(iv.min, 0.29);
  EXPECT_DOUBLE_EQ(iv.max, 0.31);
  EXPECT_THROW(parse_tolerance("relative:ten"), ReferenceError);
  EXPECT_THROW(parse_tolerance("gaussian:1"), ReferenceError);
  EXPECT_THROW(parse_tolerance("interval:0.3"), ReferenceError);
}

// --update: values from the metrics file, tolerances and notes kept, provenance written;
// the written file reads back and the same metrics then pass exactly.
TEST(Check, UpdateKeepsTolerancesAndRecordsProvenance) {
  TempDir d;
  const auto mfile = d.write("metrics.json", metrics_text);
  const auto m = read_metrics_file(mfile);
  const auto old = read_reference(d.write("ref.json", reference_text));
  const auto up = updated_reference(old, m, update_provenance(m));
  ASSERT_TRUE(up.refused.empty());  // every row passes: re-centred without a reason
  write_reference(d.path / "ref.json", up.reference);
  const auto back = read_reference(d.path / "ref.json");
  ASSERT_EQ(back.metrics.size(), 3u);
  EXPECT_DOUBLE_EQ(*back.metrics.at("openfoam.enstrophy").value, 100.0);
  EXPECT_EQ(back.metrics.at("openfoam.enstrophy").tolerance.kind, ToleranceKind::relative);
  EXPECT_DOUBLE_EQ(back.metrics.at("openfoam.enstrophy").tolerance.amount, 0.05);
  EXPECT_DOUBLE_EQ(back.metrics.at("openfoam.strouhal").tolerance.max, 0.305);
  EXPECT_EQ(back.metrics.at("openfoam.strouhal").note, "Schaefer-Turek 2D-2");
  for (const char* k : {"mpapic_version", "git_revision", "time", "host", "metrics_file"})
    EXPECT_TRUE(back.provenance.contains(k)) << k;
  EXPECT_NE(back.provenance["metrics_file"].get<std::string>().find("metrics.json"), std::string::npos);
  EXPECT_EQ(back.provenance["metrics_provenance"]["git_revision"], "abc");
  for (const auto& r : check_metrics(m, back)) EXPECT_TRUE(r.passed()) << r.metric;

  std::string text = metrics_text;
  text.replace(text.find("\"openfoam.strouhal\""), 19, "\"openfoam.st\"");
  EXPECT_THROW(updated_reference(old, read_metrics_file(d.write("m2.json", text)), {}), ReferenceError);
}

// --update may not carry a reference past its own gate: a failing row is refused (nothing
// to write) until a reason is given, which the row then keeps with the old and new values;
// an interval's band is refused even with a reason. The accepted record reads back.
TEST(Check, UpdateRefusesFailingRowsUnlessAccepted) {
  TempDir d;
  std::string text = metrics_text;
  text.replace(text.find("1.30"), 4, "1.36");  // 0.11 from 1.25: outside absolute 0.1
  const auto m = read_metrics_file(d.write("m.json", text));
  const auto old = read_reference(d.write("ref.json", reference_text));

  const auto refused = updated_reference(old, m, update_provenance(m));
  ASSERT_EQ(refused.refused.size(), 1u);
  EXPECT_EQ(refused.refused[0].rfind("apic_nut0.01.ratio_enstrophy: ", 0), 0u) << refused.refused[0];

  const auto up = updated_reference(old, m, update_provenance(m), "transfer kernel changed");
  ASSERT_TRUE(up.refused.empty());
  ASSERT_EQ(up.accepted, std::vector<std::string>{"apic_nut0.01.ratio_enstrophy"});
  write_reference(d.path / "accepted.json", up.reference);
  const auto back = read_reference(d.path / "accepted.json");
  const auto& row = back.metrics.at("apic_nut0.01.ratio_enstrophy");
  EXPECT_DOUBLE_EQ(*row.value, 1.36);
  ASSERT_EQ(row.accepted.size(), 1u);
  EXPECT_EQ(row.accepted[0].reason, "transfer kernel changed");
  EXPECT_DOUBLE_EQ(*row.accepted[0].previous_value, 1.25);
  EXPECT_DOUBLE_EQ(row.accepted[0].value, 1.36);
  EXPECT_EQ(row.accepted[0].git_revision, "abc");  // the revision that produced the metrics
  EXPECT_EQ(row.accepted[0].time.size(), 20u);     // 2026-12-13T01:45:00Z
  EXPECT_TRUE(back.metrics.at("openfoam.enstrophy").accepted.empty());  // it passed: no record
  for (const auto& r : check_metrics(m, back)) EXPECT_TRUE(r.passed()) << r.metric;

  // A second accepted change keeps the first record (oldest first).
  std::string later = text;
  later.replace(later.find("1.36"), 4, "1.50");
  const auto again = updated_reference(back, read_metrics_file(d.write("m3.json", later)), {}, "second change");
  ASSERT_TRUE(again.refused.empty());
  const auto& twice = again.reference.metrics.at("apic_nut0.01.ratio_enstrophy").accepted;
  ASSERT_EQ(twice.size(), 2u);
  EXPECT_EQ(twice[0].reason, "transfer kernel changed");
  EXPECT_EQ(twice[1].reason, "second change");

  std::string outside = metrics_text;
  outside.replace(outside.find("0.300"), 5, "0.3060");  // above the published interval
  const auto band = updated_reference(old, read_metrics_file(d.write("m2.json", outside)), {}, "any reason");
  ASSERT_EQ(band.refused.size(), 1u);
  EXPECT_NE(band.refused[0].find("openfoam.strouhal"), std::string::npos);
  EXPECT_NE(band.refused[0].find("band"), std::string::npos);
}

// An accepted record without its reason is bad input naming the row.
TEST(Check, AcceptedRecordWithoutReasonIsBadInput) {
  TempDir d;
  const auto file = d.write("r.json", R"({"metrics": {"a.x": {"value": 1, "tolerance": "absolute", "amount": 1,
    "accepted": [{"time": "2026-12-24T00:00:00Z", "git_revision": "abc", "value": 1}]}}})");
  try {
    read_reference(file);
    ADD_FAILURE() << "accepted a record without a reason";
  } catch (const ReferenceError& e) {
    EXPECT_NE(std::string(e.what()).find("metrics.a.x.accepted[0].reason"), std::string::npos) << e.what();
  }
}

// Student t quantiles: exact for 1 and 2 degrees of freedom (Cauchy: tan(pi (p - 1/2));
// dof 2: (2p - 1) / sqrt(2 p (1 - p))), the printed tables elsewhere, and symmetric.
TEST(CheckEnsemble, StudentTQuantiles) {
  const double pi = std::acos(-1.0);
  for (double p : {0.6, 0.975, 0.9995}) {
    EXPECT_NEAR(student_t_quantile(p, 1), std::tan(pi * (p - 0.5)), 1e-9 * std::tan(pi * (p - 0.5))) << p;
    EXPECT_NEAR(student_t_quantile(p, 2), (2 * p - 1) / std::sqrt(2 * p * (1 - p)), 1e-9 * (2 * p - 1) / std::sqrt(2 * p * (1 - p)))
        << p;
  }
  EXPECT_NEAR(student_t_quantile(0.975, 4), 2.7764, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.995, 9), 3.2498, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.95, 30), 1.6973, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.975, 100000), 1.95996, 1e-4);  // the normal's
  EXPECT_DOUBLE_EQ(student_t_quantile(0.025, 4), -student_t_quantile(0.975, 4));
  EXPECT_THROW(student_t_quantile(1.0, 4), std::invalid_argument);
}

namespace {
// A member of an ensemble: the reference's metrics with the given values.
MetricsFile member(const TempDir& d, int seed, double enstrophy_ratio, double foam_enstrophy, double strouhal,
                   const std::string& revision = "abc") {
  nlohmann::json doc = {{"schema", "mpapic.metrics"}, {"schema_version", 2},
                        {"provenance", {{"git_revision", revision}}},
                        {"metrics", {{"apic_nut0.01.ratio_enstrophy", enstrophy_ratio},
                                     {"openfoam.enstrophy", foam_enstrophy},
                                     {"openfoam.strouhal", strouhal}}}};
  return read_metrics_file(d.write("seed" + std::to_string(seed) + ".json", doc.dump()));
}
}  // namespace

// check --ensemble: a row the seed moves gets value = the members' mean and the absolute
// tolerance k s sqrt(1 + 1/N), k = t(1 - alpha / (2 M), N - 1); a row the seed does not move
// (OpenFOAM's) keeps its tolerance; an interval keeps its band. A new run inside the
// prediction interval passes and one just outside fails, so the gate is as tight as the
// spread; a mean outside the old gate is a change, refused without --accept.
TEST(CheckEnsemble, TolerancesFromTheSpreadOfSeeds) {
  TempDir d;
  const auto old = read_reference(d.write("ref.json", reference_text));
  const std::vector<double> ratio{1.26, 1.22, 1.30, 1.24, 1.28};  // mean 1.26, sample sd 0.0316228
  std::vector<MetricsFile> members;
  for (int i = 0; i < 5; ++i) members.push_back(member(d, i + 1, ratio[i], 103.0, 0.300));
  const auto up = ensemble_reference(old, members, 0.01, {});
  ASSERT_TRUE(up.refused.empty());
  EXPECT_EQ(up.gated, std::vector<std::string>{"apic_nut0.01.ratio_enstrophy"});
  EXPECT_EQ(up.deterministic, std::vector<std::string>{"openfoam.enstrophy"});
  const double sd = std::sqrt(0.004 / 4);
  const double k = student_t_quantile(1 - 0.01 / 2, 4);  // one gated row
  EXPECT_NEAR(up.k, 4.6041, 1e-4);                         // t(0.995, 4) from the tables
  const auto& row = up.reference.metrics.at("apic_nut0.01.ratio_enstrophy");
  EXPECT_DOUBLE_EQ(*row.value, 1.26);
  EXPECT_EQ(row.tolerance.kind, ToleranceKind::absolute);
  EXPECT_NEAR(row.tolerance.amount, k * sd * std::sqrt(1.2), 1e-12);
  ASSERT_TRUE(row.ensemble.has_value());
  EXPECT_EQ(row.ensemble->members, 5);
  EXPECT_NEAR(row.ensemble->stdev, sd, 1e-12);
  EXPECT_EQ(row.ensemble->replaced, "abs 0.1");  // the hand tolerance it replaced
  EXPECT_NE(row.note.find("ensemble of 5 seeds"), std::string::npos) << row.note;
  const auto& foam = up.reference.metrics.at("openfoam.enstrophy");
  EXPECT_EQ(foam.tolerance.kind, ToleranceKind::relative);
  EXPECT_DOUBLE_EQ(foam.tolerance.amount, 0.05);
  EXPECT_FALSE(foam.ensemble.has_value());
  EXPECT_DOUBLE_EQ(up.reference.metrics.at("openfoam.strouhal").tolerance.max, 0.305);

  // Written and read back, the gate admits the prediction interval and nothing beyond it.
  write_reference(d.path / "ensemble.json", up.reference);
  const auto back = read_reference(d.path / "ensemble.json");
  ASSERT_TRUE(back.metrics.at("apic_nut0.01.ratio_enstrophy").ensemble.has_value());
  const double half = k * sd * std::sqrt(1.2);
  EXPECT_EQ(status_of(check_metrics(member(d, 10, 1.26 + 0.99 * half, 103.0, 0.3), back), "apic_nut0.01.ratio_enstrophy"),
            CheckStatus::pass);
  EXPECT_EQ(status_of(check_metrics(member(d, 11, 1.26 + 1.01 * half, 103.0, 0.3), back), "apic_nut0.01.ratio_enstrophy"),
            CheckStatus::fail);

  // A second ensemble keeps what the first replaced.
  const auto again = ensemble_reference(back, members, 0.01, {});
  EXPECT_EQ(again.reference.metrics.at("apic_nut0.01.ratio_enstrophy").ensemble->replaced, "abs 0.1");

  // Members whose mean left the old gate (1.25 +- 0.1): refused, unless accepted.
  std::vector<MetricsFile> moved;
  for (int i = 0; i < 5; ++i) moved.push_back(member(d, 20 + i, ratio[i] + 0.2, 103.0, 0.300));
  EXPECT_EQ(ensemble_reference(old, moved, 0.01, {}).refused.size(), 1u);
  EXPECT_TRUE(ensemble_reference(old, moved, 0.01, {}, "kernel changed").refused.empty());

  // Not an ensemble of one build, too few members, a bad probability: bad input.
  auto mixed = members;
  mixed.back() = member(d, 30, 1.26, 103.0, 0.3, "def");
  EXPECT_THROW(ensemble_reference(old, mixed, 0.01, {}), ReferenceError);
  EXPECT_THROW(ensemble_reference(old, {members[0], members[1]}, 0.01, {}), ReferenceError);
  EXPECT_THROW(ensemble_reference(old, members, 1.5, {}), ReferenceError);
}

// An interval narrower than the members' own spread would fail a run of the same physics
// by chance: ensemble_reference names it (the band itself is never moved).
TEST(CheckEnsemble, NamesAnIntervalNarrowerThanTheSpread) {
  TempDir d;
  const auto old = read_reference(d.write("ref.json", reference_text));
  std::vector<MetricsFile> members;
  for (int i = 0; i < 4; ++i) members.push_back(member(d, i + 1, 1.25, 103.0, 0.296 + 0.003 * i));
  const auto up = ensemble_reference(old, members, 0.01, {});
  ASSERT_EQ(up.bands.size(), 1u);  // every interval, with the ensemble's interval beside it
  EXPECT_EQ(up.bands[0], up.band_too_narrow.at(0));
  ASSERT_EQ(up.band_too_narrow.size(), 1u);
  EXPECT_EQ(up.band_too_narrow[0].rfind("openfoam.strouhal: ", 0), 0u) << up.band_too_narrow[0];
  EXPECT_DOUBLE_EQ(up.reference.metrics.at("openfoam.strouhal").tolerance.min, 0.295);
}
