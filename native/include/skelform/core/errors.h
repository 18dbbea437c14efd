// Typed errors of the Skelform core. Every failure the core can detect is one of these; the
// Python layer maps each type one-to-one onto a Python exception (see native/python).
#pragma once

#include <stdexcept>
#include <string>

namespace skelform {

// Base of every Skelform error.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The caller passed something unusable: empty mesh, NaN coordinates, index out of range,
// resolution outside its bounds... The message says what and how to fix it. -> ValueError.
class InvalidInputError : public Error {
 public:
  using Error::Error;
};

// A file or string could not be parsed, or has an unknown major version. -> ValueError.
class FormatError : public Error {
 public:
  using Error::Error;
};

// The work would need more memory (or other resource) than the configured cap. -> MemoryError.
class ResourceLimitError : public Error {
 public:
  using Error::Error;
};

// The operation was cancelled through its CancelToken. -> skelform CancelledError.
class CancelledError : public Error {
 public:
  CancelledError() : Error("operation cancelled") {}
};

}  // namespace skelform
