#include "icutter/status.h"

namespace icutter {

const char* status_name(Status status) {
  switch (status) {
    case Status::Ok: return "Ok";
    case Status::FileNotFound: return "FileNotFound";
    case Status::UnsupportedFormat: return "UnsupportedFormat";
    case Status::ParseError: return "ParseError";
    case Status::EmptyMesh: return "EmptyMesh";
    case Status::NonFiniteVertex: return "NonFiniteVertex";
    case Status::IndexOutOfRange: return "IndexOutOfRange";
    case Status::TooLarge: return "TooLarge";
    case Status::InvalidCutFile: return "InvalidCutFile";
    case Status::InvalidCamera: return "InvalidCamera";
    case Status::StrokeMissesMesh: return "StrokeMissesMesh";
    case Status::NoUsableIsoline: return "NoUsableIsoline";
    case Status::NumericalFailure: return "NumericalFailure";
    case Status::IoError: return "IoError";
  }
  return "Unknown";
}

}  // namespace icutter
