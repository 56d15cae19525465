#include "common/scene/ifc/ifc_reader.h"

// IFC++ (Debian's libifcplusplus) and its CSG kernel Carve; system headers, so our warnings
// stay ours.
#include <ifcpp/IFC4/include/IfcBuildingStorey.h>
#include <ifcpp/IFC4/include/IfcColourOrFactor.h>
#include <ifcpp/IFC4/include/IfcColourRgb.h>
#include <ifcpp/IFC4/include/IfcCompoundPlaneAngleMeasure.h>
#include <ifcpp/IFC4/include/IfcConversionBasedUnit.h>
#include <ifcpp/IFC4/include/IfcDirection.h>
#include <ifcpp/IFC4/include/IfcElement.h>
#include <ifcpp/IFC4/include/IfcFeatureElementSubtraction.h>
#include <ifcpp/IFC4/include/IfcGeometricRepresentationContext.h>
#include <ifcpp/IFC4/include/IfcGloballyUniqueId.h>
#include <ifcpp/IFC4/include/IfcIdentifier.h>
#include <ifcpp/IFC4/include/IfcLabel.h>
#include <ifcpp/IFC4/include/IfcLengthMeasure.h>
#include <ifcpp/IFC4/include/IfcMaterial.h>
#include <ifcpp/IFC4/include/IfcMaterialConstituent.h>
#include <ifcpp/IFC4/include/IfcMaterialConstituentSet.h>
#include <ifcpp/IFC4/include/IfcMaterialDefinitionRepresentation.h>
#include <ifcpp/IFC4/include/IfcMaterialLayer.h>
#include <ifcpp/IFC4/include/IfcMaterialLayerSet.h>
#include <ifcpp/IFC4/include/IfcMaterialLayerSetUsage.h>
#include <ifcpp/IFC4/include/IfcMaterialList.h>
#include <ifcpp/IFC4/include/IfcMaterialProfile.h>
#include <ifcpp/IFC4/include/IfcMaterialProfileSet.h>
#include <ifcpp/IFC4/include/IfcMaterialProfileSetUsage.h>
#include <ifcpp/IFC4/include/IfcMeasureWithUnit.h>
#include <ifcpp/IFC4/include/IfcNormalisedRatioMeasure.h>
#include <ifcpp/IFC4/include/IfcPositiveRatioMeasure.h>
#include <ifcpp/IFC4/include/IfcPresentationStyleAssignment.h>
#include <ifcpp/IFC4/include/IfcProject.h>
#include <ifcpp/IFC4/include/IfcPropertySet.h>
#include <ifcpp/IFC4/include/IfcPropertySetDefinitionSet.h>
#include <ifcpp/IFC4/include/IfcPropertySingleValue.h>
#include <ifcpp/IFC4/include/IfcRatioMeasure.h>
#include <ifcpp/IFC4/include/IfcReal.h>
#include <ifcpp/IFC4/include/IfcRelAggregates.h>
#include <ifcpp/IFC4/include/IfcRelAssociatesMaterial.h>
#include <ifcpp/IFC4/include/IfcRelDefinesByProperties.h>
#include <ifcpp/IFC4/include/IfcRelDefinesByType.h>
#include <ifcpp/IFC4/include/IfcRelVoidsElement.h>
#include <ifcpp/IFC4/include/IfcSIPrefix.h>
#include <ifcpp/IFC4/include/IfcSIUnit.h>
#include <ifcpp/IFC4/include/IfcSIUnitName.h>
#include <ifcpp/IFC4/include/IfcSite.h>
#include <ifcpp/IFC4/include/IfcSpace.h>
#include <ifcpp/IFC4/include/IfcStyledItem.h>
#include <ifcpp/IFC4/include/IfcStyledRepresentation.h>
#include <ifcpp/IFC4/include/IfcSurfaceStyle.h>
#include <ifcpp/IFC4/include/IfcSurfaceStyleRendering.h>
#include <ifcpp/IFC4/include/IfcSurfaceStyleShading.h>
#include <ifcpp/IFC4/include/IfcTypeObject.h>
#include <ifcpp/IFC4/include/IfcUnitAssignment.h>
#include <ifcpp/IFC4/include/IfcUnitEnum.h>
#include <ifcpp/IFC4/include/IfcWindow.h>
#include <ifcpp/geometry/Carve/GeometryConverter.h>
#include <ifcpp/model/BuildingModel.h>
#include <ifcpp/reader/ReaderSTEP.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>
#include <unordered_map>

#include "common/base/messages.h"
#include "common/colour/colour.h"

namespace ca {

namespace {

// "#57". (Built without `"#" + std::to_string`, on which GCC 12 warns falsely, -Wrestrict.)
std::string entity_ref(long long id) {
  std::string s = std::to_string(id);
  s.insert(s.begin(), '#');
  return s;
}

// ---- small helpers ----

std::string utf8(const std::wstring& w) {
  std::string s;
  for (const wchar_t wc : w) {
    const auto c = static_cast<std::uint32_t>(wc);
    if (c < 0x80) {
      s += static_cast<char>(c);
    } else if (c < 0x800) {
      s += static_cast<char>(0xC0 | (c >> 6));
      s += static_cast<char>(0x80 | (c & 0x3F));
    } else if (c < 0x10000) {
      s += static_cast<char>(0xE0 | (c >> 12));
      s += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      s += static_cast<char>(0x80 | (c & 0x3F));
    } else {
      s += static_cast<char>(0xF0 | (c >> 18));
      s += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
      s += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      s += static_cast<char>(0x80 | (c & 0x3F));
    }
  }
  return s;
}

template <class T>
std::string text_of(const shared_ptr<T>& label) {
  return label ? utf8(label->m_value) : std::string();
}

template <class T>
std::vector<shared_ptr<T>> locked(const std::vector<weak_ptr<T>>& weak) {
  std::vector<shared_ptr<T>> out;
  for (const weak_ptr<T>& w : weak)
    if (shared_ptr<T> s = w.lock()) out.push_back(s);
  return out;
}

std::string entity(const BuildingEntity& e) {
  return std::string(e.className()) + " #" + std::to_string(e.m_entity_id);
}

// ---- parsing, with the library's own complaints collected ----

struct LibraryMessages {
  std::vector<ImportNote> notes;
  static void receive(void* self, shared_ptr<StatusCallback::Message> m) {
    if (m->m_message_type != StatusCallback::MESSAGE_TYPE_WARNING &&
        m->m_message_type != StatusCallback::MESSAGE_TYPE_ERROR)
      return;
    ImportNote note;
    if (m->m_entity) {
      note.entity_id = m->m_entity->m_entity_id;
      note.ifc_class = m->m_entity->className();
    }
    note.what = utf8(m->m_message_text);
    while (!note.what.empty() && std::isspace(static_cast<unsigned char>(note.what.back())))
      note.what.pop_back();
    static_cast<LibraryMessages*>(self)->notes.push_back(std::move(note));
  }
};

// ---- the length unit ----

double si_prefix_factor(const shared_ptr<IfcSIPrefix>& prefix) {
  if (!prefix) return 1;
  switch (prefix->m_enum) {
    case IfcSIPrefix::ENUM_EXA:
      return 1e18;
    case IfcSIPrefix::ENUM_PETA:
      return 1e15;
    case IfcSIPrefix::ENUM_TERA:
      return 1e12;
    case IfcSIPrefix::ENUM_GIGA:
      return 1e9;
    case IfcSIPrefix::ENUM_MEGA:
      return 1e6;
    case IfcSIPrefix::ENUM_KILO:
      return 1e3;
    case IfcSIPrefix::ENUM_HECTO:
      return 1e2;
    case IfcSIPrefix::ENUM_DECA:
      return 1e1;
    case IfcSIPrefix::ENUM_DECI:
      return 1e-1;
    case IfcSIPrefix::ENUM_CENTI:
      return 1e-2;
    case IfcSIPrefix::ENUM_MILLI:
      return 1e-3;
    case IfcSIPrefix::ENUM_MICRO:
      return 1e-6;
    case IfcSIPrefix::ENUM_NANO:
      return 1e-9;
    case IfcSIPrefix::ENUM_PICO:
      return 1e-12;
    case IfcSIPrefix::ENUM_FEMTO:
      return 1e-15;
    case IfcSIPrefix::ENUM_ATTO:
      return 1e-18;
  }
  return 1;
}

const char* si_prefix_name(const shared_ptr<IfcSIPrefix>& prefix) {
  const double f = si_prefix_factor(prefix);
  if (f == 1e-3) return "milli";
  if (f == 1e-2) return "centi";
  if (f == 1e-1) return "deci";
  if (f == 1e3) return "kilo";
  return f == 1 ? "" : "(prefixed) ";
}

double number_of(const shared_ptr<IfcValue>& value) {
  if (auto v = dynamic_pointer_cast<IfcLengthMeasure>(value)) return v->m_value;
  if (auto v = dynamic_pointer_cast<IfcRatioMeasure>(value)) return v->m_value;
  if (auto v = dynamic_pointer_cast<IfcPositiveRatioMeasure>(value)) return v->m_value;
  if (auto v = dynamic_pointer_cast<IfcNormalisedRatioMeasure>(value)) return v->m_value;
  if (auto v = dynamic_pointer_cast<IfcReal>(value)) return v->m_value;
  return std::nan("");
}

// Metres per unit of a length unit: an SI unit with its prefix, or a conversion-based unit
// (FOOT, INCH) through its factor, recursively. Throws for anything else.
double metres_per(const shared_ptr<IfcUnit>& unit, const StepFile& scan, int depth = 0) {
  if (auto si = dynamic_pointer_cast<IfcSIUnit>(unit)) {
    if (!si->m_Name || si->m_Name->m_enum != IfcSIUnitName::ENUM_METRE)
      throw InputError(scan.loc(si->m_entity_id),
                       entity_ref(si->m_entity_id) + ": the length unit is not a metre");
    return si_prefix_factor(si->m_Prefix);
  }
  if (auto cb = dynamic_pointer_cast<IfcConversionBasedUnit>(unit)) {
    const shared_ptr<IfcMeasureWithUnit>& f = cb->m_ConversionFactor;
    const double value = f ? number_of(f->m_ValueComponent) : std::nan("");
    if (!f || !std::isfinite(value) || !(value > 0) || depth > 4)
      throw InputError(scan.loc(cb->m_entity_id),
                       entity_ref(cb->m_entity_id) + ": conversion-based length unit " +
                           quote(text_of(cb->m_Name)) + " has no usable conversion factor");
    return value * metres_per(f->m_UnitComponent, scan, depth + 1);
  }
  const int id = unit ? dynamic_pointer_cast<BuildingEntity>(unit)
                            ? dynamic_pointer_cast<BuildingEntity>(unit)->m_entity_id
                            : 0
                      : 0;
  throw InputError(scan.loc(id), entity_ref(id) + ": a length unit of a kind not read");
}

void read_length_unit(const shared_ptr<IfcProject>& project, const StepFile& scan,
                      IfcImport* import) {
  if (project && project->m_UnitsInContext) {
    for (const shared_ptr<IfcUnit>& unit : project->m_UnitsInContext->m_Units) {
      auto named = dynamic_pointer_cast<IfcNamedUnit>(unit);
      if (!named || !named->m_UnitType || named->m_UnitType->m_enum != IfcUnitEnum::ENUM_LENGTHUNIT)
        continue;
      import->metres_per_unit = metres_per(unit, scan);
      if (auto si = dynamic_pointer_cast<IfcSIUnit>(unit)) {
        import->length_unit = std::string(si_prefix_name(si->m_Prefix)) + "metre (IfcSIUnit #" +
                              std::to_string(si->m_entity_id) + ")";
      } else {
        auto cb = dynamic_pointer_cast<IfcConversionBasedUnit>(unit);
        import->length_unit =
            quote(text_of(cb->m_Name)) + " = " + format_number(import->metres_per_unit) +
            " m (IfcConversionBasedUnit #" + std::to_string(cb->m_entity_id) + ")";
      }
      return;
    }
  }
  // IFC requires the unit; without it nothing says what a coordinate means.
  throw InputError(FileLoc{scan.file, project ? scan.loc(project->m_entity_id).line : 0},
                   "the project (IfcProject) assigns no length unit (IfcUnitAssignment with a "
                   "LENGTHUNIT); coordinates would be of unknown size");
}

// ---- site and north ----

double degrees_of(const shared_ptr<IfcCompoundPlaneAngleMeasure>& a) {
  // Degrees, minutes, seconds, millionths of a second; all share the sign.
  const std::vector<int>& v = a->m_vec;
  const double scale[4] = {1, 1.0 / 60, 1.0 / 3600, 1.0 / 3600e6};
  double d = 0;
  for (std::size_t i = 0; i < v.size() && i < 4; ++i) d += v[i] * scale[i];
  return d;
}

void read_site_and_north(const shared_ptr<IfcProject>& project,
                         const std::vector<shared_ptr<IfcSite>>& sites, const StepFile& scan,
                         IfcImport* import) {
  if (!sites.empty()) {
    const shared_ptr<IfcSite>& site = sites.front();
    if (site->m_RefLatitude) import->latitude = degrees_of(site->m_RefLatitude);
    if (site->m_RefLongitude) import->longitude = degrees_of(site->m_RefLongitude);
    if (site->m_RefElevation)
      import->elevation = site->m_RefElevation->m_value * import->metres_per_unit;
    if (sites.size() > 1)
      import->notes.push_back({site->m_entity_id, "IfcSite",
                               "the file has " + std::to_string(sites.size()) +
                                   " sites; latitude, longitude and elevation are the first's"});
  }
  import->north_from = "no TrueNorth in the model context: north is +y";
  if (!project) return;
  for (const shared_ptr<IfcRepresentationContext>& c : project->m_RepresentationContexts) {
    auto geo = dynamic_pointer_cast<IfcGeometricRepresentationContext>(c);
    if (!geo || !geo->m_TrueNorth) continue;
    const std::vector<shared_ptr<IfcReal>>& r = geo->m_TrueNorth->m_DirectionRatios;
    const double x = r.size() > 0 && r[0] ? r[0]->m_value : 0;
    const double y = r.size() > 1 && r[1] ? r[1]->m_value : 0;
    if (!(std::hypot(x, y) > 0))
      throw InputError(scan.loc(geo->m_TrueNorth->m_entity_id),
                       entity_ref(geo->m_TrueNorth->m_entity_id) +
                           ": TrueNorth of the model context is zero or vertical");
    import->north = glm::normalize(Vec3(x, y, 0));
    import->north_from =
        "TrueNorth #" + std::to_string(geo->m_TrueNorth->m_entity_id) + " of " + entity(*geo);
    return;
  }
}

// ---- materials and styles ----

struct StyleColour {
  int style_id = 0;
  std::string name;
  Rgb colour;               // linear reflectance (the IFC colour read as sRGB)
  double transparency = 0;  // IFC: 0 opaque, 1 transparent
};

std::optional<StyleColour> colour_of(const shared_ptr<IfcSurfaceStyle>& style) {
  if (!style) return std::nullopt;
  for (const shared_ptr<IfcSurfaceStyleElementSelect>& element : style->m_Styles) {
    auto shading = dynamic_pointer_cast<IfcSurfaceStyleShading>(element);
    if (!shading || !shading->m_SurfaceColour) continue;
    auto channel = [](const shared_ptr<IfcNormalisedRatioMeasure>& v) {
      return v ? std::clamp(v->m_value, 0.0, 1.0) : 0.0;
    };
    const shared_ptr<IfcColourRgb>& c = shading->m_SurfaceColour;
    double rgb[3] = {channel(c->m_Red), channel(c->m_Green), channel(c->m_Blue)};
    StyleColour out;
    out.style_id = style->m_entity_id;
    out.name = text_of(style->m_Name);
    if (shading->m_Transparency)
      out.transparency = std::clamp(shading->m_Transparency->m_value, 0.0, 1.0);
    if (auto rendering = dynamic_pointer_cast<IfcSurfaceStyleRendering>(shading)) {
      if (auto diffuse = dynamic_pointer_cast<IfcColourRgb>(rendering->m_DiffuseColour)) {
        rgb[0] = channel(diffuse->m_Red), rgb[1] = channel(diffuse->m_Green),
        rgb[2] = channel(diffuse->m_Blue);
      } else if (auto factor =
                     dynamic_pointer_cast<IfcNormalisedRatioMeasure>(rendering->m_DiffuseColour)) {
        for (double& v : rgb) v *= std::clamp(factor->m_value, 0.0, 1.0);
      }
    }
    out.colour = Rgb(srgb_decode(rgb[0]), srgb_decode(rgb[1]), srgb_decode(rgb[2]));
    return out;
  }
  return std::nullopt;
}

std::optional<StyleColour> colour_of_styled_item(const shared_ptr<IfcStyledItem>& item) {
  if (!item) return std::nullopt;
  for (const shared_ptr<IfcStyleAssignmentSelect>& s : item->m_Styles) {
    if (auto surface = dynamic_pointer_cast<IfcSurfaceStyle>(s)) {
      if (auto c = colour_of(surface)) return c;
    }
    if (auto assignment = dynamic_pointer_cast<IfcPresentationStyleAssignment>(s)) {
      for (const shared_ptr<IfcPresentationStyleSelect>& p : assignment->m_Styles)
        if (auto c = colour_of(dynamic_pointer_cast<IfcSurfaceStyle>(p))) return c;
    }
  }
  return std::nullopt;
}

std::optional<StyleColour> colour_of(const shared_ptr<IfcMaterial>& material) {
  for (const auto& def : locked(material->m_HasRepresentation_inverse))
    for (const shared_ptr<IfcRepresentation>& rep : def->m_Representations)
      if (rep)
        for (const shared_ptr<IfcRepresentationItem>& item : rep->m_Items)
          if (auto c = colour_of_styled_item(dynamic_pointer_cast<IfcStyledItem>(item))) return c;
  return std::nullopt;
}

// The IfcMaterial of an element: its own association, else its type's; of a layer set or
// list, the first. `parts` counts the materials it had to choose from.
shared_ptr<IfcMaterial> material_of(const shared_ptr<IfcMaterialSelect>& select, int* parts) {
  *parts = 1;
  if (auto m = dynamic_pointer_cast<IfcMaterial>(select)) return m;
  auto first = [&](auto&& items, auto&& get) -> shared_ptr<IfcMaterial> {
    *parts = static_cast<int>(items.size());
    for (const auto& i : items)
      if (i && get(i)) return get(i);
    return nullptr;
  };
  auto layer_set = dynamic_pointer_cast<IfcMaterialLayerSet>(select);
  if (auto usage = dynamic_pointer_cast<IfcMaterialLayerSetUsage>(select))
    layer_set = usage->m_ForLayerSet;
  if (layer_set)
    return first(layer_set->m_MaterialLayers, [](const auto& l) { return l->m_Material; });
  auto profile_set = dynamic_pointer_cast<IfcMaterialProfileSet>(select);
  if (auto usage = dynamic_pointer_cast<IfcMaterialProfileSetUsage>(select))
    profile_set = usage->m_ForProfileSet;
  if (profile_set)
    return first(profile_set->m_MaterialProfiles, [](const auto& p) { return p->m_Material; });
  if (auto list = dynamic_pointer_cast<IfcMaterialList>(select))
    return first(list->m_Materials, [](const auto& m) { return m; });
  if (auto set = dynamic_pointer_cast<IfcMaterialConstituentSet>(select))
    return first(set->m_MaterialConstituents, [](const auto& c) { return c->m_Material; });
  return nullptr;
}

shared_ptr<IfcMaterial> material_of(const shared_ptr<IfcObjectDefinition>& object, int* parts) {
  for (const auto& assoc : locked(object->m_HasAssociations_inverse))
    if (auto rel = dynamic_pointer_cast<IfcRelAssociatesMaterial>(assoc))
      if (auto m = material_of(rel->m_RelatingMaterial, parts)) return m;
  if (auto obj = dynamic_pointer_cast<IfcObject>(object))
    for (const auto& rel : locked(obj->m_IsTypedBy_inverse))
      if (rel->m_RelatingType)
        for (const auto& assoc : locked(rel->m_RelatingType->m_HasAssociations_inverse))
          if (auto r = dynamic_pointer_cast<IfcRelAssociatesMaterial>(assoc))
            if (auto m = material_of(r->m_RelatingMaterial, parts)) return m;
  return nullptr;
}

// Pset_DoorWindowGlazingType.VisibleLightTransmittance of an element or its type.
std::optional<double> light_transmittance(const shared_ptr<IfcObject>& object) {
  auto from_set = [](const shared_ptr<IfcPropertySetDefinition>& def) -> std::optional<double> {
    auto set = dynamic_pointer_cast<IfcPropertySet>(def);
    if (!set) return std::nullopt;
    for (const shared_ptr<IfcProperty>& p : set->m_HasProperties) {
      auto single = dynamic_pointer_cast<IfcPropertySingleValue>(p);
      if (!single || text_of(single->m_Name) != "VisibleLightTransmittance") continue;
      const double v = number_of(single->m_NominalValue);
      if (std::isfinite(v)) return v;
    }
    return std::nullopt;
  };
  for (const auto& rel : locked(object->m_IsDefinedBy_inverse)) {
    const shared_ptr<IfcPropertySetDefinitionSelect>& d = rel->m_RelatingPropertyDefinition;
    if (auto v = from_set(dynamic_pointer_cast<IfcPropertySetDefinition>(d))) return v;
    if (auto sets = dynamic_pointer_cast<IfcPropertySetDefinitionSet>(d))
      for (const auto& s : sets->m_vec)
        if (auto v = from_set(s)) return v;
  }
  for (const auto& rel : locked(object->m_IsTypedBy_inverse))
    if (rel->m_RelatingType)
      for (const auto& s : rel->m_RelatingType->m_HasPropertySets)
        if (auto v = from_set(s)) return v;
  return std::nullopt;
}

// ---- the materials of the import ----

struct MaterialKey {
  std::string name;
  bool glazing = false;
  double transmittance = 0;
  std::array<double, 3> colour{};
  auto tie() const { return std::tie(name, glazing, transmittance, colour); }
  bool operator<(const MaterialKey& o) const { return tie() < o.tie(); }
};

class MaterialTable {
 public:
  MaterialTable(const StepFile& scan, IfcImport* import) : scan_(scan), import_(import) {}

  std::uint32_t index(const MaterialKey& key, const ImportedMaterial& description, int element_id) {
    auto it = index_.find(key);
    if (it == index_.end()) {
      ImportedMaterial m = description;
      m.name = unique_name(key.name);
      it = index_.emplace(key, static_cast<std::uint32_t>(import_->materials.size())).first;
      import_->materials.push_back(m);
      import_->model.materials.push_back(m.name);
      import_->model.material_first_use.push_back(scan_.loc(element_id));
      MtlMaterial mtl;
      mtl.name = m.name;
      mtl.defined_at = scan_.loc(element_id);
      mtl.kd = m.reflectance;
      mtl.kd_at = mtl.defined_at;
      import_->model.library.push_back(mtl);
    }
    return it->second;
  }

  void count_element(std::uint32_t m) { ++import_->materials[m].elements; }

 private:
  // Names go into the MTL and OBJ (one line each, trimmed): no control characters, no blanks
  // at the ends.
  std::string unique_name(std::string base) {
    for (char& c : base)
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
    base.erase(0, base.find_first_not_of(' '));
    base.erase(base.find_last_not_of(' ') + 1);
    if (base.empty()) base = "unnamed";
    std::string name = base;
    for (int k = 2; used_.count(name); ++k) name = base + " (" + std::to_string(k) + ")";
    used_.insert(name);
    return name;
  }

  const StepFile& scan_;
  IfcImport* import_;
  std::map<MaterialKey, std::uint32_t> index_;
  std::set<std::string> used_;
};

// ---- meshes ----

// Representations that are the element's body; axes, footprints, boxes and annotations are not.
bool is_body(const RepresentationData& rep) {
  const std::string id = utf8(rep.m_representation_identifier);
  return id.empty() || id == "Body" || id == "Facetation" || id == "Body-FallBack";
}

struct ItemPolygons {
  std::vector<std::vector<Vec3>> polygons;  // world frame of the IFC, metres
};

// The library has applied the length unit already: its coordinates are metres.
void collect_polygons(const carve::mesh::MeshSet<3>& meshset, const carve::math::Matrix& m,
                      ItemPolygons* out) {
  for (const carve::mesh::Mesh<3>* mesh : meshset.meshes) {
    for (const carve::mesh::Face<3>* face : mesh->faces) {
      std::vector<Vec3> polygon;
      const carve::mesh::Edge<3>* e = face->edge;
      do {
        const carve::geom::vector<3> p = m * e->vert->v;
        polygon.emplace_back(p.x, p.y, p.z);
        e = e->next;
      } while (e != face->edge);
      if (polygon.size() >= 3) out->polygons.push_back(std::move(polygon));
    }
  }
}

std::optional<StyleColour> item_style(const ItemShapeData& item, const BuildingModel& model) {
  for (const shared_ptr<AppearanceData>& a : item.m_vec_item_appearances) {
    if (!a || a->m_apply_to_geometry_type == AppearanceData::GEOM_TYPE_CURVE) continue;
    const auto& entities = model.getMapIfcEntities();
    const auto it = entities.find(a->m_step_style_id);
    if (it == entities.end()) continue;
    if (auto c = colour_of(dynamic_pointer_cast<IfcSurfaceStyle>(it->second))) return c;
  }
  return std::nullopt;
}

// ---- spaces -> rooms ----

// The outline of the space's lowest downward-facing faces, as a plan polygon.
std::optional<RoomOutline> room_of(const std::vector<std::vector<Vec3>>& polygons) {
  double lo = 1e300, hi = -1e300;
  for (const auto& p : polygons)
    for (const Vec3& v : p) lo = std::min(lo, v.z), hi = std::max(hi, v.z);
  if (!(hi > lo)) return std::nullopt;
  // Boundary edges of the bottom faces: those not shared (reversed) with another bottom face.
  using Key = std::pair<std::pair<long long, long long>, std::pair<long long, long long>>;
  auto q = [](double v) { return std::llround(v * 1e6); };  // micrometres
  std::map<Key, int> edges;
  std::map<std::pair<long long, long long>, Vec2> where;
  for (const auto& p : polygons) {
    bool bottom = true;
    for (const Vec3& v : p) bottom = bottom && std::abs(v.z - lo) < 1e-6;
    if (!bottom) continue;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3 a = p[i], b = p[(i + 1) % p.size()];
      const std::pair<long long, long long> ka{q(a.x), q(a.y)}, kb{q(b.x), q(b.y)};
      where[ka] = Vec2(a.x, a.y), where[kb] = Vec2(b.x, b.y);
      if (ka == kb) continue;
      const auto rev = edges.find({kb, ka});
      if (rev != edges.end()) {
        if (--rev->second == 0) edges.erase(rev);
      } else {
        ++edges[{ka, kb}];
      }
    }
  }
  std::map<std::pair<long long, long long>, std::pair<long long, long long>> next;
  for (const auto& [k, n] : edges) next[k.first] = k.second;
  std::vector<Vec2> best;
  std::set<std::pair<long long, long long>> seen;
  for (const auto& [start, unused] : next) {
    if (seen.count(start)) continue;
    std::vector<Vec2> loop;
    auto at = start;
    while (!seen.count(at) && next.count(at)) {
      seen.insert(at);
      loop.push_back(where[at]);
      at = next[at];
    }
    if (at == start && std::abs(signed_area(loop)) > std::abs(signed_area(best))) best = loop;
  }
  best = simplified_outline(best);
  if (best.size() < 3 || !(std::abs(signed_area(best)) > 0)) return std::nullopt;
  RoomOutline room;
  room.footprint = best;
  room.floor_height = lo;
  room.height = hi - lo;
  return room;
}

std::string storey_of(const shared_ptr<IfcObjectDefinition>& object, int depth = 0) {
  for (const auto& rel : locked(object->m_Decomposes_inverse)) {
    const shared_ptr<IfcObjectDefinition>& parent = rel->m_RelatingObject;
    if (!parent) continue;
    if (auto storey = dynamic_pointer_cast<IfcBuildingStorey>(parent)) {
      const std::string name = text_of(storey->m_Name);
      return name.empty() ? entity(*storey) : name;
    }
    if (depth < 8) return storey_of(parent, depth + 1);
  }
  return {};
}

// The library's converter with the one member its constructor leaves uninitialised (the last
// progress reported, read by convertGeometry) set.
class Converter : public GeometryConverter {
 public:
  explicit Converter(shared_ptr<BuildingModel>& model) : GeometryConverter(model) {
    m_recent_progress = 0;
  }
};

// ---- the elements ----

bool is_not_geometry(const shared_ptr<IfcProduct>& p) {
  return dynamic_pointer_cast<IfcFeatureElementSubtraction>(p) ||
         dynamic_pointer_cast<IfcSpatialElement>(p) ||
         !dynamic_pointer_cast<IfcElement>(p);  // annotations, grids, ports, proxies of nothing
}

class ElementImporter {
 public:
  ElementImporter(const StepFile& scan, const BuildingModel& model, IfcImport* import)
      : scan_(scan), model_(model), import_(import), materials_(scan, import) {}

  void product(const shared_ptr<IfcProduct>& product, ProductShapeData& shape) {
    const std::string cls = product->className();
    const int id = product->m_entity_id;
    std::vector<std::pair<ItemPolygons, std::optional<StyleColour>>> items;
    const carve::math::Matrix m = shape.getTransform();
    for (const shared_ptr<RepresentationData>& rep : shape.m_vec_representations) {
      if (!rep || !is_body(*rep)) continue;
      for (const shared_ptr<ItemShapeData>& item : rep->m_vec_item_data) {
        ItemPolygons polygons;
        for (const auto& ms : item->m_meshsets) collect_polygons(*ms, m, &polygons);
        for (const auto& ms : item->m_meshsets_open) collect_polygons(*ms, m, &polygons);
        if (!polygons.polygons.empty())
          items.push_back({std::move(polygons), item_style(*item, model_)});
      }
    }
    if (auto space = dynamic_pointer_cast<IfcSpace>(product)) return add_space(space, items);
    if (is_not_geometry(product)) {
      if (product->m_Representation) ++import_->not_geometry[cls];
      return;
    }
    if (items.empty()) {
      if (product->m_Representation) {
        import_->not_imported.push_back({id, cls, "no geometry the library could convert"});
      } else if (product->m_IsDecomposedBy_inverse.empty()) {
        import_->not_imported.push_back({id, cls, "has no representation"});
      }
      return;
    }
    ++import_->imported[cls];
    add_element(product, cls, items);
  }

 private:
  void add_element(const shared_ptr<IfcProduct>& product, const std::string& cls,
                   const std::vector<std::pair<ItemPolygons, std::optional<StyleColour>>>& items) {
    const int id = product->m_entity_id;
    const bool window = dynamic_pointer_cast<IfcWindow>(product) != nullptr;
    if (window) ++import_->windows;
    int parts = 0;
    const shared_ptr<IfcMaterial> material = material_of(product, &parts);
    const std::optional<StyleColour> material_colour =
        material ? colour_of(material) : std::nullopt;
    if (material && parts > 1)
      import_->notes.push_back({id, cls,
                                "has " + std::to_string(parts) + " materials (layers or " +
                                    "a list); its surfaces take the first, " +
                                    quote(text_of(material->m_Name))});
    const std::optional<double> tau = light_transmittance(product);
    bool any_transparent = false;
    for (const auto& [polygons, style] : items) {
      const std::optional<StyleColour>& c = style ? style : material_colour;
      any_transparent = any_transparent || (c && c->transparency > 0);
    }
    if (window && !any_transparent)
      import_->notes.push_back({id, cls, "no part is transparent; the whole window is glazing"});
    std::set<std::uint32_t> used;
    for (const auto& [polygons, style] : items) {
      const std::optional<StyleColour>& c = style ? style : material_colour;
      const bool glazing = (c && c->transparency > 0) || (window && !any_transparent);
      ImportedMaterial d;
      MaterialKey key;
      if (material) {
        key.name = text_of(material->m_Name);
        d.source = "IfcMaterial #" + std::to_string(material->m_entity_id);
      } else if (c) {
        key.name = c->name.empty() ? "style " + std::to_string(c->style_id) : c->name;
        d.source = "IfcSurfaceStyle #" + std::to_string(c->style_id);
      } else {
        key.name = kDefaultMaterialName;
        d.source = "no material or style";
      }
      if (c) {
        d.reflectance = c->colour;
        if (material) d.source += ", colour from IfcSurfaceStyle #" + std::to_string(c->style_id);
      } else {
        d.reflectance = Rgb::gray(kDefaultImportGrey);
        d.colour_defaulted = true;
      }
      d.glazing = glazing;
      if (glazing) {
        d.transmittance = tau.value_or(kDefaultGlazingTransmittance);
        d.transmittance_defaulted = !tau;
        d.reflectance = Rgb{};
        d.colour_defaulted = false;
        key.transmittance = d.transmittance;
      }
      key.glazing = glazing;
      key.colour = {d.reflectance.r, d.reflectance.g, d.reflectance.b};
      const std::uint32_t mi = materials_.index(key, d, id);
      if (used.insert(mi).second) materials_.count_element(mi);
      for (const std::vector<Vec3>& polygon : polygons.polygons) add_polygon(polygon, mi, id);
      if (glazing) import_->glazing_polygons += static_cast<int>(polygons.polygons.size());
    }
    if (!material && std::none_of(items.begin(), items.end(),
                                  [](const auto& i) { return i.second.has_value(); }))
      import_->without_material.push_back(
          {id, cls, "no material and no surface style: grey " + format_number(kDefaultImportGrey)});
  }

  void add_polygon(const std::vector<Vec3>& polygon, std::uint32_t material, int id) {
    ObjModel& model = import_->model;
    ObjPolygon p;
    p.first = static_cast<std::uint32_t>(model.polygon_vertices.size());
    p.count = static_cast<std::uint32_t>(polygon.size());
    p.material = material;
    p.line = scan_.loc(id).line;
    for (const Vec3& v : polygon) {
      model.polygon_vertices.push_back(static_cast<std::uint32_t>(model.positions.size()));
      model.positions.push_back(v);
    }
    model.polygons.push_back(p);
  }

  void add_space(const shared_ptr<IfcSpace>& space,
                 const std::vector<std::pair<ItemPolygons, std::optional<StyleColour>>>& items) {
    ++import_->not_geometry["IfcSpace"];
    const int id = space->m_entity_id;
    std::vector<std::vector<Vec3>> all;
    for (const auto& [polygons, style] : items)
      all.insert(all.end(), polygons.polygons.begin(), polygons.polygons.end());
    std::optional<RoomOutline> room = room_of(all);
    if (!room) {
      import_->not_imported.push_back(
          {id, "IfcSpace", "no closed floor outline in its geometry; not a room"});
      return;
    }
    const std::string name = text_of(space->m_Name), long_name = text_of(space->m_LongName);
    room->name = name.empty() ? long_name : long_name.empty() ? name : name + " " + long_name;
    if (room->name.empty()) room->name = "space #" + std::to_string(id);
    room->storey = storey_of(space);
    room->defined_at = scan_.loc(id);
    ++import_->storeys[room->storey];
    import_->rooms.push_back(std::move(*room));
  }

  const StepFile& scan_;
  const BuildingModel& model_;
  IfcImport* import_;
  MaterialTable materials_;
};

}  // namespace

void read_ifc_entities(const StepFile& scan, std::string text, IfcImport* import) {
  LibraryMessages messages;
  auto model = std::make_shared<BuildingModel>();
  {
    ReaderSTEP reader;
    reader.setMessageCallBack(&messages, &LibraryMessages::receive);
    // loadModelFromString, not ...FromFile: the latter refuses to run without an en_US
    // locale installed ("setlocale failed").
    reader.loadModelFromString(text, model);
  }
  shared_ptr<IfcProject> project = model->getIfcProject();
  std::vector<shared_ptr<IfcSite>> sites;
  for (const auto& [id, e] : model->getMapIfcEntities())
    if (auto site = dynamic_pointer_cast<IfcSite>(e)) sites.push_back(site);
  if (!project) {
    throw InputError(FileLoc{scan.file},
                     "the file has no IfcProject (or the library could not "
                     "read it); an IFC model needs one");
  }
  read_length_unit(project, scan, import);
  read_site_and_north(project, sites, scan, import);

  for (const auto& [id, e] : model->getMapIfcEntities())
    if (dynamic_pointer_cast<IfcRelVoidsElement>(e)) ++import->openings;

  model->getUnitConverter()->setLengthInMeterFactor(import->metres_per_unit);
  Converter converter(model);
  converter.setMessageCallBack(&messages, &LibraryMessages::receive);
  converter.convertGeometry();

  ElementImporter elements(scan, *model, import);
  for (auto& [id, shape] : converter.getShapeInputData()) {
    if (!shape) continue;
    auto product = dynamic_pointer_cast<IfcProduct>(shape->m_ifc_object_definition.lock());
    if (product) elements.product(product, *shape);
  }
  for (ImportNote& note : messages.notes) import->notes.push_back(std::move(note));
}

}  // namespace ca
