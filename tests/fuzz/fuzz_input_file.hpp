#pragma once
// The fuzzers' inputs go to the readers as files, the way users hand them over.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace mpapic::fuzz {

// A file holding the input, under $TMPDIR, named with the extension the reader expects;
// removed when this goes out of scope.
class InputFile {
 public:
  InputFile(const std::uint8_t* data, std::size_t size, const std::string& extension) {
    path_ = std::filesystem::temp_directory_path() / ("mpapic_fuzz_" + std::to_string(::getpid()) + extension);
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
