#pragma once
// The message of the std::exception a call throws, "" when it throws none: tests assert
// that an error names the file, the key and what was expected.
#include <exception>
#include <string>

namespace mpapic::testing {

template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace mpapic::testing
