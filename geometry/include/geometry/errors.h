#pragma once
// Error types shared by all modules. An InputError is the user's to fix (a file, a flag);
// the command line maps it to exit code 2.

#include <stdexcept>
#include <string>

namespace cellplan::geometry {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace cellplan::geometry
