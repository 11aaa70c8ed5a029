// Errors raised by the library.
//
// Conventions: user errors (bad files, bad values, frames that cannot
// calibrate) are thrown as monocap::InputError whose message names the file,
// frame, joint or value and what was expected. Programmer errors (violated
// preconditions inside the library) are MONOCAP_CHECK failures that throw
// std::logic_error. The CLI maps InputError to exit code 3, usage errors to 2.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace monocap {

// A problem with what the user gave us: a file, a value, a frame.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// The run was stopped (signal) before it finished; the CLI exits with
// exit_code (128 + the signal's number: 130 for Ctrl-C, 143 for SIGTERM).
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(const std::string& message, int exit_code = 130)
      : std::runtime_error(message), exit_code_(exit_code) {}
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

// The arguments as one string, each as `operator<<` writes it (the text of
// error messages and of Check() results).
template <typename... Args>
std::string StrCat(const Args&... args) {
  std::ostringstream out;
  (out << ... << args);
  return out.str();
}

template <typename... Args>
[[noreturn]] void ThrowInputError(const Args&... args) {
  throw InputError(StrCat(args...));
}

}  // namespace monocap

#define MONOCAP_CHECK(cond, ...)                                                   \
  do {                                                                             \
    if (!(cond)) {                                                                 \
      throw std::logic_error(::monocap::StrCat(                         \
          __FILE__, ":", __LINE__, ": check failed: " #cond " ", ##__VA_ARGS__));  \
    }                                                                              \
  } while (0)
