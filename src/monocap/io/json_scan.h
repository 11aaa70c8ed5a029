// The top level of a JSON text, read without building it (SAX): whether it
// is an array or an object, an object's keys, and whether the text is one
// whole JSON value. Nesting is only counted, never built, so any depth costs
// nothing but the scan. Used to tell formats apart before reading a file.
#pragma once

#include <istream>
#include <set>
#include <string>

namespace monocap {

struct JsonTopLevel {
  bool array = false;     // the text starts an array
  bool object = false;    // the text starts an object
  bool complete = false;  // the text is one whole JSON value (false after an array: see below)
  std::set<std::string> keys;  // an object's top-level keys, as far as the scan went
};

// Stops at a top-level array (enough to tell; `complete` stays false) or at
// the first error (the readers that follow report it).
JsonTopLevel ScanJsonTopLevel(std::istream& in);
JsonTopLevel ScanJsonTopLevel(const std::string& text);

}  // namespace monocap
