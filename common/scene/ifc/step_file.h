// The STEP physical file (ISO 10303-21) an IFC model is written in, checked before the IFC
// library reads it: the library drops a malformed record or a dangling reference without
// saying where, so the structure is checked here with line numbers (docs/ifc-import.md).
//
// Checked: the ISO-10303-21 header, FILE_SCHEMA (IFC4 only), every DATA record of the form
// `#id = NAME(...);` with balanced parentheses and closed strings, ids defined once, every
// `#n` reference naming a record of the file.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>

#include "common/base/error.h"

namespace ca {

struct StepFile {
  std::string file;    // as named in messages
  std::string schema;  // as FILE_SCHEMA gives it, e.g. "IFC4"
  struct Record {
    int line = 0;      // where the record starts
    std::string type;  // upper case, e.g. "IFCWALL"
  };
  std::map<int, Record> records;  // by entity id

  FileLoc loc(int entity_id) const;  // the record's line, or the file
};

// Throws InputError "file:line: what" for the first structural fault.
StepFile scan_step_file(const std::filesystem::path& file, std::string_view text);

}  // namespace ca
