#pragma once
// The fuzzers' inputs go to the readers as files, the way users hand them over.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace mpapic::fuzz {

// A directory of this process under $TMPDIR whose name has the same length in every run:
// the readers' messages quote the path, and a path that varied (the PID's digits) changed
// the coverage libFuzzer steers by, so a seeded gate run explored differently each time.
inline const std::filesystem::path& input_directory() {
  struct Directory {
    std::filesystem::path path;
    Directory() {
      std::string name = (std::filesystem::temp_directory_path() / "mpapic_fuzz_XXXXXX").string();
      path = ::mkdtemp(name.data()) ? std::filesystem::path(name) : std::filesystem::temp_directory_path();
    }
    ~Directory() {
      std::error_code ec;
      if (path != std::filesystem::temp_directory_path()) std::filesystem::remove_all(path, ec);
    }
  };
  static const Directory d;
  return d.path;
}

// The input as a file named with the extension the reader expects; removed when this goes
// out of scope.
class InputFile {
 public:
  InputFile(const std::uint8_t* data, std::size_t size, const std::string& extension)
      : path_(input_directory() / ("input" + extension)) {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (f) {
      std::fwrite(data, 1, size, f);
      std::fclose(f);
    }
  }
  ~InputFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace mpapic::fuzz
