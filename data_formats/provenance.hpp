#pragma once
// Provenance stamps written into run records, metrics and reference files.
#include <unistd.h>

#include <ctime>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "mpapic_version.hpp"

namespace mpapic {

// UTC now, ISO 8601: 2026-12-13T01:45:00Z.
inline std::string utc_timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return stamp;
}

inline std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

// The CPU's model name from /proc/cpuinfo ("unknown" where there is none).
inline std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  return "unknown";
}

// This process's command line from /proc/self/cmdline, its words joined by spaces (a word
// with a space or a quote in it single-quoted), "" where there is none.
inline std::string process_command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string line, word;
  auto flush = [&] {
    const bool quote = word.find_first_of(" '\"\t$") != std::string::npos;
    if (!line.empty()) line.push_back(' ');
    if (quote) line.push_back('\'');
    line.append(word);
    if (quote) line.push_back('\'');
    word.clear();
  };
  for (char ch : raw) {
    if (ch == '\0') flush();
    else word += ch;
  }
  if (!word.empty()) flush();
  return line;
}

// The one provenance block of every record mpapic writes (run.json, foam_run.json,
// metrics.json, pair.json, convergence.json: the "provenance" key of each, the same keys in
// the same spellings): version, git revision, build flags, host, CPU model, the command and
// its start. finish_provenance adds the end. Keys: data_formats/metrics.md "provenance".
inline nlohmann::json provenance_block() {
  return {{"version", mpapic::version},
          {"git_revision", mpapic::git_revision},
          {"build_flags", std::string(mpapic::build_compiler) + ", " + mpapic::build_flags},
          {"host", host_name()},
          {"cpu_model", cpu_model()},
          {"command", process_command_line()},
          {"started", utc_timestamp()}};
}
inline void finish_provenance(nlohmann::json& block) { block["finished"] = utc_timestamp(); }

}  // namespace mpapic
