// probes.csv / forces.csv are appended row by row while a run goes; a run killed with
// kill -9 can leave its last row cut anywhere. That row is dropped with a warning (before:
// the whole file was refused, so compare stopped on every killed run). A malformed row
// that was written whole is still an error naming the file and line, and metrics.json's
// schema_version must be an integer (1.5 used to be read as 1).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "data_formats/metrics.hpp"
#include "data_formats/time_series_csv.hpp"
#include "tests/support/error_message.hpp"

namespace mpapic {
namespace {

namespace fs = std::filesystem;

fs::path write_file(const std::string& name, const std::string& text) {
  const fs::path d = fs::path(MPAPIC_BINARY_DIR) / "test_output" / "time_series_csv";
  fs::create_directories(d);
  std::ofstream(d / name, std::ios::binary) << text;
  return d / name;
}

using mpapic::testing::message_of;

const std::string complete = "time,a_ux,a_p\n0.1,1.5,-2\n0.2,1.25,-3\n";

TEST(TimeSeriesCsv, CompleteFileReadsEveryRow) {
  const TimeSeriesTable t = read_time_series_csv(write_file("complete.csv", complete));
  ASSERT_EQ(t.columns, (std::vector<std::string>{"a_ux", "a_p"}));
  EXPECT_EQ(t.time, (std::vector<double>{0.1, 0.2}));
  EXPECT_EQ(t.values[1], (std::vector<double>{-2, -3}));
  EXPECT_TRUE(t.warning.empty()) << t.warning;
}

// Cut after every byte of a third row: each prefix that ends inside the row must read as
// the two complete rows plus a warning naming the file and the line, never an error and
// never a third sample (a cut "-37" reads as the number -3: it must not count).
TEST(TimeSeriesCsv, UnterminatedLastRowOfAKilledRunIsDroppedWithAWarning) {
  const std::string third = "0.3,1.125,-37";
  for (std::size_t cut = 1; cut <= third.size(); ++cut) {
    const fs::path f = write_file("cut.csv", complete + third.substr(0, cut));
    TimeSeriesTable t;
    ASSERT_EQ(message_of([&] { t = read_time_series_csv(f); }), "") << "cut after " << cut << " bytes";
    EXPECT_EQ(t.time.size(), 2u) << "cut after " << cut;
    EXPECT_EQ(t.values[0].size(), 2u);
    EXPECT_NE(t.warning.find(f.string() + ":4"), std::string::npos) << t.warning;
    EXPECT_NE(t.warning.find("dropped"), std::string::npos) << t.warning;
  }
  // The same row with its line end is whole: read.
  const TimeSeriesTable whole = read_time_series_csv(write_file("whole.csv", complete + third + "\n"));
  EXPECT_EQ(whole.time.size(), 3u);
  EXPECT_EQ(whole.values[1].back(), -37);
  EXPECT_TRUE(whole.warning.empty());
}

TEST(TimeSeriesCsv, MalformedCompleteRowIsAnErrorNamingFileAndLine) {
  const fs::path short_row = write_file("short.csv", "time,a_ux,a_p\n0.1,1.5,-2\n0.2,1.25\n0.3,1,2\n");
  std::string m = message_of([&] { read_time_series_csv(short_row); });
  EXPECT_NE(m.find(short_row.string() + ":3: expected 3 columns, got 2"), std::string::npos) << m;
  const fs::path word = write_file("word.csv", "time,a_ux,a_p\n0.1,1.5,-2\n0.2,1.25,x\n0.3,1,2");
  m = message_of([&] { read_time_series_csv(word); });
  EXPECT_NE(m.find(word.string() + ":3: column a_p: expected a number, got \"x\""), std::string::npos) << m;
  // Malformed and last, but with its line end: written whole, so still an error.
  const fs::path last = write_file("last.csv", complete + "0.3,1\n");
  m = message_of([&] { read_time_series_csv(last); });
  EXPECT_NE(m.find(last.string() + ":4"), std::string::npos) << m;
}

TEST(MetricsJson, SchemaVersionMustBeTheInteger) {
  auto doc = [](const std::string& version) {
    return R"({"schema": "mpapic.metrics", )" + version + R"("metrics": {"a.x": 1}})";
  };
  const std::string now = std::to_string(metrics_schema_version);
  EXPECT_EQ(flat_metrics(read_metrics_json(write_file("ok.json", doc("\"schema_version\": " + now + ", ")))).at("a.x"), 1);
  for (const std::string& bad : std::vector<std::string>{"\"schema_version\": 1.5, ", "\"schema_version\": " + now + ".5, ",
                                "\"schema_version\": " + now + ".0, ", "\"schema_version\": \"" + now + "\", ",
                                "\"schema_version\": 1, ", "\"schema_version\": null, ", std::string()}) {
    const fs::path f = write_file("bad.json", doc(bad));
    const std::string m = message_of([&] { read_metrics_json(f); });
    EXPECT_NE(m.find(f.string() + ": schema_version: expected the integer " + now), std::string::npos) << bad << " -> " << m;
  }
  const fs::path f = write_file("schema.json", R"({"schema": 5, "schema_version": 2, "metrics": {}})");
  const std::string m = message_of([&] { read_metrics_json(f); });
  EXPECT_NE(m.find(f.string() + ": schema: expected \"mpapic.metrics\", got 5"), std::string::npos) << m;
}

}  // namespace
}  // namespace mpapic
