// The exit-code table of data_formats/exit_code.hpp is the one policy: main.cpp maps
// exceptions onto it, the batch executors name children's statuses from it, and the
// README's table must say the same (a status added, renumbered or reworded on one side only
// fails here).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "data_formats/exit_code.hpp"

namespace mpapic {
namespace {

struct Row {
  std::string status, name, meaning;
};

// The rows of the README table headed "| status | name | meaning |".
std::vector<Row> readme_rows() {
  std::ifstream in(std::filesystem::path(MPAPIC_SOURCE_DIR) / "README.md");
  std::vector<Row> rows;
  std::string line;
  bool in_table = false;
  auto cell = [](const std::string& l, std::size_t& at) {
    const std::size_t end = l.find(" |", at);
    std::string c = l.substr(at, end - at);
    at = end + 3;
    return c;
  };
  while (std::getline(in, line)) {
    if (line == "| status | name | meaning |") in_table = true;
    else if (in_table && line.rfind("|---", 0) == 0) continue;
    else if (in_table && line.rfind("| ", 0) == 0) {
      std::size_t at = 2;
      Row r;
      r.status = cell(line, at);
      r.name = cell(line, at);
      r.meaning = cell(line, at);
      rows.push_back(r);
    } else if (in_table) break;
  }
  return rows;
}

TEST(ExitCodes, TheReadmeTableIsThisTable) {
  const auto rows = readme_rows();
  const auto& table = exit_code_meanings();
  ASSERT_EQ(rows.size(), table.size()) << "README.md's exit-status table has " << rows.size() << " rows";
  for (std::size_t i = 0; i < table.size(); ++i) {
    EXPECT_EQ(rows[i].status, std::to_string(exit_status(table[i].code)));
    EXPECT_EQ(rows[i].name, table[i].name);
    EXPECT_EQ(rows[i].meaning, table[i].meaning);
  }
}

// A child's status in logs and pair.json is named from the same table (batch::failure_text;
// tests/integration/pair_batch.sh reads "exit 3 (blow-up)" from a pair's summary).
TEST(ExitCodes, EveryStatusHasOneName) {
  EXPECT_EQ(exit_code_name(2), "bad input");
  EXPECT_EQ(exit_code_name(3), "blow-up");
  EXPECT_EQ(exit_code_name(5), "running");
  EXPECT_EQ(exit_code_name(42), "");
  for (std::size_t i = 0; i < exit_code_meanings().size(); ++i)
    EXPECT_EQ(exit_status(exit_code_meanings()[i].code), static_cast<int>(i)) << "statuses are 0, 1, 2, ... in order";
}

}  // namespace
}  // namespace mpapic
