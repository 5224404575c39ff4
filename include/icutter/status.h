// Error reporting for the whole library: every function that can reject its input
// throws icutter::Error carrying a Status, so callers (CLI, server, tests) can react to
// the kind of failure and print its message. Nothing returns a silently wrong answer.
#pragma once

#include <stdexcept>
#include <string>

namespace icutter {

enum class Status {
  Ok = 0,
  FileNotFound,       // the path does not exist or cannot be opened
  UnsupportedFormat,  // the file extension names no format we read or write
  ParseError,         // the file is malformed or truncated
  EmptyMesh,          // no vertices or no usable triangle
  NonFiniteVertex,    // a coordinate is NaN or infinite
  IndexOutOfRange,    // a face refers to a vertex that does not exist
  TooLarge,           // the input exceeds a configured limit
  InvalidCutFile,     // the cut file (FORMATS.md) has a wrong key, type or value
  InvalidCamera,      // the camera is degenerate (singular matrix, zero field of view, ...)
  StrokeMissesMesh,   // no foreground/background pair survived sampling
  NoUsableIsoline,    // the field has no isoline that splits the segment
  NumericalFailure,   // the factorization or a solve failed
  IoError,            // a write failed
};

// A short stable name for a status ("NonFiniteVertex"), for JSON and tests.
const char* status_name(Status status);

class Error : public std::runtime_error {
 public:
  Error(Status status, const std::string& message) : std::runtime_error(message), status_(status) {}
  Status status() const { return status_; }

 private:
  Status status_;
};

}  // namespace icutter
