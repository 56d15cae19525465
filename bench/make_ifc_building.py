#!/usr/bin/env python3
"""Writes an IFC4 building as STEP text: storeys of three rooms in a row, walls with openings,
windows and a door, slabs, a roof, one IfcSpace per room (docs/ifc-import.md).

Per storey: a 12 x 5 m plan cut into three 3.75 x 4.6 m rooms by two inner walls; three south
windows (one per room), two north windows (the outer rooms), so 5 windows per storey; one
outer door on the ground floor (east wall). Materials: plaster walls (a colour through the
material's representation), concrete slabs (a colour as a styled item on the geometry),
glazing (a transparent surface style). The north windows carry Pset_DoorWindowGlazingType
VisibleLightTransmittance 0.6; the south ones carry none (the importer's 0.7 default). The
door has no material. True north is turned 30 degrees west of the model's +y.

  make_ifc_building.py OUT.ifc [--storeys N] [--unit m|mm|ft] [--blocks B]

--blocks repeats the building side by side (B copies, 14 m apart) to make large files.
"""
import argparse

STOREY_HEIGHT = 3.0
SLAB = 0.2
WALL = 0.2
INNER = 0.1
LENGTH, DEPTH = 12.0, 5.0
INNER_X = (4.0, 8.0)
WINDOW_W, WINDOW_H, SILL = 1.2, 1.4, 0.9
DOOR_W, DOOR_H = 1.0, 2.1


class Writer:
    def __init__(self, unit):
        self.lines = []
        self.next_id = 1
        self.guids = 0
        self.unit = unit
        self.scale = {"m": 1.0, "mm": 1000.0, "ft": 1.0 / 0.3048}[unit]

    def add(self, text):
        i = self.next_id
        self.next_id += 1
        self.lines.append("#%d=%s;" % (i, text))
        return "#%d" % i

    def guid(self):
        self.guids += 1
        return "'%s'" % ("0" * 14 + "%08X" % self.guids)

    def length(self, metres):
        return real(metres * self.scale)

    def point(self, x, y, z):
        return self.add("IFCCARTESIANPOINT((%s,%s,%s))" % (self.length(x), self.length(y),
                                                          self.length(z)))

    def placement(self, x, y, z, relative_to="$"):
        axis = self.add("IFCAXIS2PLACEMENT3D(%s,$,$)" % self.point(x, y, z))
        return self.add("IFCLOCALPLACEMENT(%s,%s)" % (relative_to, axis))

    def box(self, body, x0, y0, z0, dx, dy, dz):
        """An extruded rectangle: corner (x0, y0, z0), sizes dx, dy, dz (metres)."""
        centre = self.add("IFCCARTESIANPOINT((%s,%s))" % (self.length(dx / 2),
                                                           self.length(dy / 2)))
        profile_at = self.add("IFCAXIS2PLACEMENT2D(%s,$)" % centre)
        profile = self.add("IFCRECTANGLEPROFILEDEF(.AREA.,$,%s,%s,%s)" %
                           (profile_at, self.length(dx), self.length(dy)))
        at = self.add("IFCAXIS2PLACEMENT3D(%s,$,$)" % self.point(x0, y0, z0))
        solid = self.add("IFCEXTRUDEDAREASOLID(%s,%s,%s,%s)" %
                         (profile, at, self.up, self.length(dz)))
        return solid

    def shape(self, body, items):
        rep = self.add("IFCSHAPEREPRESENTATION(%s,'Body','SweptSolid',(%s))" %
                       (body, ",".join(items)))
        return self.add("IFCPRODUCTDEFINITIONSHAPE($,$,(%s))" % rep)


def real(x):
    """A STEP real: always with a decimal point."""
    text = "%.12g" % x
    return text if any(c in text for c in ".eE") else text + "."


def units(w):
    if w.unit == "m":
        length = w.add("IFCSIUNIT(*,.LENGTHUNIT.,$,.METRE.)")
    elif w.unit == "mm":
        length = w.add("IFCSIUNIT(*,.LENGTHUNIT.,.MILLI.,.METRE.)")
    else:
        metre = w.add("IFCSIUNIT(*,.LENGTHUNIT.,$,.METRE.)")
        exponents = w.add("IFCDIMENSIONALEXPONENTS(1,0,0,0,0,0,0)")
        factor = w.add("IFCMEASUREWITHUNIT(IFCLENGTHMEASURE(0.3048),%s)" % metre)
        length = w.add("IFCCONVERSIONBASEDUNIT(%s,.LENGTHUNIT.,'FOOT',%s)" % (exponents, factor))
    area = w.add("IFCSIUNIT(*,.AREAUNIT.,$,.SQUARE_METRE.)")
    angle = w.add("IFCSIUNIT(*,.PLANEANGLEUNIT.,$,.RADIAN.)")
    return w.add("IFCUNITASSIGNMENT((%s,%s,%s))" % (length, area, angle))


def colour_style(w, name, rgb, transparency=0.0):
    colour = w.add("IFCCOLOURRGB($,%s,%s,%s)" % tuple(real(c) for c in rgb))
    rendering = w.add("IFCSURFACESTYLERENDERING(%s,%s,$,$,$,$,$,$,.NOTDEFINED.)" %
                      (colour, real(transparency)))
    return w.add("IFCSURFACESTYLE('%s',.BOTH.,(%s))" % (name, rendering))


def material_with_colour(w, body, name, rgb, transparency=0.0):
    material = w.add("IFCMATERIAL('%s',$,$)" % name)
    style = colour_style(w, name, rgb, transparency)
    item = w.add("IFCSTYLEDITEM($,(%s),$)" % style)
    rep = w.add("IFCSTYLEDREPRESENTATION(%s,'Style','Material',(%s))" % (body, item))
    w.add("IFCMATERIALDEFINITIONREPRESENTATION($,$,(%s),%s)" % (rep, material))
    return material


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--storeys", type=int, default=2)
    ap.add_argument("--unit", choices=["m", "mm", "ft"], default="m")
    ap.add_argument("--blocks", type=int, default=1)
    args = ap.parse_args()

    w = Writer(args.unit)
    origin = w.point(0, 0, 0)
    w.up = w.add("IFCDIRECTION((0.,0.,1.))")
    world = w.add("IFCAXIS2PLACEMENT3D(%s,$,$)" % origin)
    # True north 30 degrees west of +y: (-sin 30, cos 30).
    north = w.add("IFCDIRECTION((-0.5,0.866025403784439))")
    context = w.add("IFCGEOMETRICREPRESENTATIONCONTEXT($,'Model',3,1.E-05,%s,%s)" %
                    (world, north))
    body = w.add("IFCGEOMETRICREPRESENTATIONSUBCONTEXT('Body','Model',*,*,*,*,%s,$,"
                 ".MODEL_VIEW.,$)" % context)
    project = w.add("IFCPROJECT(%s,$,'Test building',$,$,$,$,(%s),%s)" %
                    (w.guid(), context, units(w)))
    site_at = w.placement(0, 0, 0)
    site = w.add("IFCSITE(%s,$,'Site',$,$,%s,$,$,.ELEMENT.,(50,58,48,0),(11,19,48,0),%s,$,$)"
                 % (w.guid(), site_at, w.length(240.0)))
    w.add("IFCRELAGGREGATES(%s,$,$,$,%s,(%s))" % (w.guid(), project, site))

    plaster = material_with_colour(w, body, "Plaster", (0.8, 0.78, 0.72))
    glass = material_with_colour(w, body, "Glass", (0.6, 0.7, 0.75), 0.9)
    concrete = w.add("IFCMATERIAL('Concrete',$,$)")
    concrete_style = colour_style(w, "Concrete", (0.5, 0.5, 0.48))
    glazing_pset = w.add("IFCPROPERTYSET(%s,$,'Pset_DoorWindowGlazingType',$,(%s))" % (
        w.guid(), w.add("IFCPROPERTYSINGLEVALUE('VisibleLightTransmittance',$,"
                        "IFCNORMALISEDRATIOMEASURE(0.6),$)")))

    buildings = []
    for block in range(args.blocks):
        bx = 14.0 * block
        building_at = w.placement(bx, 0, 0, site_at)
        building = w.add("IFCBUILDING(%s,$,'Building %d',$,$,%s,$,$,.ELEMENT.,$,$,$)" %
                         (w.guid(), block + 1, building_at))
        buildings.append(building)
        walls, slabs, windows, north_windows = [], [], [], []
        storeys = []
        for s in range(args.storeys + 1):  # the last one holds the roof only
            z = STOREY_HEIGHT * s
            name = "Roof" if s == args.storeys else ("Storey %d" % s)
            storey_at = w.placement(0, 0, z, building_at)
            storey = w.add("IFCBUILDINGSTOREY(%s,$,'%s',$,$,%s,$,$,.ELEMENT.,%s)" %
                           (w.guid(), name, storey_at, w.length(z)))
            storeys.append(storey)
            contained, spaces = [], []
            slab_solid = w.box(body, 0, 0, -SLAB, LENGTH, DEPTH, SLAB)
            # The slab's colour as a style on its geometry item, the other way IFC gives one.
            w.add("IFCSTYLEDITEM(%s,(%s),$)" % (slab_solid, concrete_style))
            slab = w.add("IFCSLAB(%s,$,'Slab %d',$,$,%s,%s,$,.%s.)" % (
                w.guid(), s, w.placement(0, 0, 0, storey_at), w.shape(body, [slab_solid]),
                "ROOF" if s == args.storeys else "FLOOR"))
            if s == args.storeys:
                roof = w.add("IFCROOF(%s,$,'Roof',$,$,%s,$,$,.FLAT_ROOF.)" %
                             (w.guid(), w.placement(0, 0, 0, storey_at)))
                w.add("IFCRELAGGREGATES(%s,$,$,$,%s,(%s))" % (w.guid(), roof, slab))
                contained.append(roof)
            else:
                contained.append(slab)
            slabs.append(slab)
            if s < args.storeys:
                h = STOREY_HEIGHT - SLAB
                wall_boxes = [
                    ("South wall", 0, 0, LENGTH, WALL),
                    ("North wall", 0, DEPTH - WALL, LENGTH, WALL),
                    ("West wall", 0, WALL, WALL, DEPTH - 2 * WALL),
                    ("East wall", LENGTH - WALL, WALL, WALL, DEPTH - 2 * WALL),
                ] + [("Inner wall %d" % (k + 1), x - INNER / 2, WALL, INNER, DEPTH - 2 * WALL)
                     for k, x in enumerate(INNER_X)]
                wall_ids = {}
                for name, x0, y0, dx, dy in wall_boxes:
                    wall = w.add("IFCWALL(%s,$,'%s',$,$,%s,%s,$,.STANDARD.)" % (
                        w.guid(), name, w.placement(0, 0, 0, storey_at),
                        w.shape(body, [w.box(body, x0, y0, 0, dx, dy, h)])))
                    wall_ids[name] = wall
                    walls.append(wall)
                    contained.append(wall)
                room_x = [(WALL, INNER_X[0] - INNER / 2), (INNER_X[0] + INNER / 2,
                                                           INNER_X[1] - INNER / 2),
                          (INNER_X[1] + INNER / 2, LENGTH - WALL)]
                # Windows: (wall, centre x, y of the wall's outer face, north?)
                openings = [("South wall", (a + b) / 2, 0.0, False) for a, b in room_x]
                openings += [("North wall", (room_x[k][0] + room_x[k][1]) / 2, DEPTH - WALL,
                              True) for k in (0, 2)]
                for wall_name, cx, y0, is_north in openings:
                    x0 = cx - WINDOW_W / 2
                    hole = w.add("IFCOPENINGELEMENT(%s,$,'Opening',$,$,%s,%s,$,.OPENING.)" % (
                        w.guid(), w.placement(0, 0, 0, storey_at),
                        w.shape(body, [w.box(body, x0, y0 - 0.05, SILL, WINDOW_W, WALL + 0.1,
                                             WINDOW_H)])))
                    w.add("IFCRELVOIDSELEMENT(%s,$,$,$,%s,%s)" %
                          (w.guid(), wall_ids[wall_name], hole))
                    pane = w.box(body, x0, y0 + WALL / 2 - 0.01, SILL, WINDOW_W, 0.02, WINDOW_H)
                    window = w.add("IFCWINDOW(%s,$,'%s window',$,$,%s,%s,$,%s,%s,.WINDOW.,$,$)" % (
                        w.guid(), "North" if is_north else "South",
                        w.placement(0, 0, 0, storey_at), w.shape(body, [pane]),
                        w.length(WINDOW_H), w.length(WINDOW_W)))
                    w.add("IFCRELFILLSELEMENT(%s,$,$,$,%s,%s)" % (w.guid(), hole, window))
                    windows.append(window)
                    if is_north:
                        north_windows.append(window)
                    contained.append(window)
                if s == 0:
                    y0 = WALL + 1.5
                    hole = w.add("IFCOPENINGELEMENT(%s,$,'Door opening',$,$,%s,%s,$,.OPENING.)"
                                 % (w.guid(), w.placement(0, 0, 0, storey_at),
                                    w.shape(body, [w.box(body, LENGTH - WALL - 0.05, y0, 0,
                                                         WALL + 0.1, DOOR_W, DOOR_H)])))
                    w.add("IFCRELVOIDSELEMENT(%s,$,$,$,%s,%s)" %
                          (w.guid(), wall_ids["East wall"], hole))
                    leaf = w.box(body, LENGTH - WALL / 2 - 0.02, y0, 0, 0.04, DOOR_W, DOOR_H)
                    door = w.add("IFCDOOR(%s,$,'Door',$,$,%s,%s,$,%s,%s,.DOOR.,$,$)" % (
                        w.guid(), w.placement(0, 0, 0, storey_at), w.shape(body, [leaf]),
                        w.length(DOOR_H), w.length(DOOR_W)))
                    w.add("IFCRELFILLSELEMENT(%s,$,$,$,%s,%s)" % (w.guid(), hole, door))
                    contained.append(door)
                for k, (a, b) in enumerate(room_x):
                    volume = w.box(body, a, WALL, 0, b - a, DEPTH - 2 * WALL, h)
                    space = w.add("IFCSPACE(%s,$,'%d.%02d','%s',$,%s,%s,'%s',.ELEMENT.,"
                                  ".INTERNAL.,$)" % (
                                      w.guid(), s, k + 1, "Office" if k != 1 else "Meeting",
                                      w.placement(0, 0, 0, storey_at), w.shape(body, [volume]),
                                      ["West office", "Meeting room", "East office"][k]))
                    spaces.append(space)
                w.add("IFCRELAGGREGATES(%s,$,$,$,%s,(%s))" % (w.guid(), storey,
                                                             ",".join(spaces)))
            w.add("IFCRELCONTAINEDINSPATIALSTRUCTURE(%s,$,$,$,(%s),%s)" %
                  (w.guid(), ",".join(contained), storey))
        w.add("IFCRELAGGREGATES(%s,$,$,$,%s,(%s))" % (w.guid(), building, ",".join(storeys)))
        w.add("IFCRELASSOCIATESMATERIAL(%s,$,$,$,(%s),%s)" % (w.guid(), ",".join(walls),
                                                              plaster))
        w.add("IFCRELASSOCIATESMATERIAL(%s,$,$,$,(%s),%s)" % (w.guid(), ",".join(slabs),
                                                              concrete))
        w.add("IFCRELASSOCIATESMATERIAL(%s,$,$,$,(%s),%s)" % (w.guid(), ",".join(windows),
                                                              glass))
        if north_windows:
            w.add("IFCRELDEFINESBYPROPERTIES(%s,$,$,$,(%s),%s)" % (
                w.guid(), ",".join(north_windows), glazing_pset))
    w.add("IFCRELAGGREGATES(%s,$,$,$,%s,(%s))" % (w.guid(), site, ",".join(buildings)))

    with open(args.out, "w") as f:
        f.write("ISO-10303-21;\nHEADER;\n")
        f.write("FILE_DESCRIPTION(('ViewDefinition [DesignTransferView]'),'2;1');\n")
        f.write("FILE_NAME('%s','2026-01-01T00:00:00',('make_ifc_building.py'),(''),'','','');\n"
                % args.out.split("/")[-1])
        f.write("FILE_SCHEMA(('IFC4'));\nENDSEC;\nDATA;\n")
        f.write("\n".join(w.lines))
        f.write("\nENDSEC;\nEND-ISO-10303-21;\n")


if __name__ == "__main__":
    main()
