#pragma once
// One exception family for every user-facing failure. The CLI maps any lspbd::Error to exit code 3
// ("bad input") and anything else to 1 ("internal error").
#include <stdexcept>
#include <string>

namespace lspbd {

//! Base of every error lspbd reports; what() is a message a user can act on.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! A file or its contents cannot be used (names file, line, column and the reason).
class InputError : public Error {
 public:
  using Error::Error;
};

//! A parameter or argument is out of its valid range, or dimensions do not match.
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

//! A numerical step failed (e.g. the kernel system is not positive definite for sigma and C).
class NumericalError : public Error {
 public:
  using Error::Error;
};

}  // namespace lspbd
