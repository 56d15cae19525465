// The part of the IFC import that talks to the IFC library (IFC++): parsing the checked STEP
// text into entities, and from them the length unit, site, north, the building elements as
// meshes with their materials and the spaces as rooms. Only this file includes IFC++ (its
// headers are heavy); common/scene/ifc/ifc_import.h is the interface.
#pragma once

#include <string>

#include "common/scene/ifc/ifc_import.h"
#include "common/scene/ifc/step_file.h"

namespace ca {

// Fills `import` (all but `file` and `schema`) from the STEP text `scan` has checked.
void read_ifc_entities(const StepFile& scan, std::string text, IfcImport* import);

}  // namespace ca
