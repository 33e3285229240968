#pragma once

// Two kinds of error. InputError: bad input (a file, a flag, a planner's
// output); every message says where (file, field path, index) and what,
// e.g. "scene.json: objects[3].states[2].t: times must increase".
// ProgrammerError: code called against its contract (Check); a bug here,
// never the user's input.

#include <stdexcept>
#include <string>

namespace gtrs::core {

class InputError : public std::runtime_error {
 public:
  InputError(const std::string& where, const std::string& what)
      : std::runtime_error(where.empty() ? what : where + ": " + what),
        where_(where),
        what_(what) {}

  const std::string& where() const { return where_; }
  const std::string& problem() const { return what_; }

 private:
  std::string where_;
  std::string what_;
};

// Throws InputError(where, what) unless cond holds.
inline void Require(bool cond, const std::string& where, const std::string& what) {
  if (!cond) throw InputError(where, what);
}

// A broken precondition: the caller's bug, not bad input.
class ProgrammerError : public std::logic_error {
 public:
  explicit ProgrammerError(const std::string& what) : std::logic_error(what) {}
};

// Throws ProgrammerError(what) unless cond holds.
inline void Check(bool cond, const std::string& what) {
  if (!cond) throw ProgrammerError(what);
}

}  // namespace gtrs::core
