#!/usr/bin/env bash
# The IFC target (docs/ifc-import.md): the two-storey test building (6 spaces, 10 windows)
# imports, precomputes (draft, coarse) and views headless, with every space a room of the
# viewer and every window glazing, and a grid per room that ca-eval --grids reports.
#   ifc_building_test.sh CA_IMPORT_IFC CA_PRECOMPUTE CA_VIEW CA_EVAL MODEL.ifc OUT_DIR
set -euo pipefail
(($# == 6)) || { echo "usage: $0 CA_IMPORT_IFC CA_PRECOMPUTE CA_VIEW CA_EVAL MODEL.ifc OUT_DIR" >&2; exit 2; }
import=$1 precompute=$2 view=$3 eval=$4 ifc=$5 out=$6
rm -rf "$out" && mkdir -p "$out"

"$import" "$ifc" -o "$out/import" --report "$out/import-report.json" > "$out/import.txt"
grep -q '^windows: 10 ' "$out/import.txt"
grep -q '^spaces (rooms): 6 on 2 storeys$' "$out/import.txt"
# A work-plane grid per room (1 m spacing: a few points each, quick).
python3 - "$out/import/scene.json" <<'PY'
import json, sys
scene = json.load(open(sys.argv[1]))
scene["grids"] = [{"rooms": True, "spacing": 1.0}]
json.dump(scene, open(sys.argv[1], "w"), indent=2)
PY

"$precompute" "$out/import/scene.json" -o "$out/building.h5" --preset draft --patch-size 1 \
  --rays 16 --sky-level 2 -q --report "$out/precompute-report.json"

# Every window is glazing: the glazing materials hold the 10 panes' area (1.2 x 1.4 m, 2 cm
# thick, both faces and edges) and nothing else.
python3 - "$out/precompute-report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
glazing = sum(m["area_m2"] for m in r["materials"].values() if m["kind"] == "glazing")
pane = 2 * 1.2 * 1.4 + 2 * (1.2 + 1.4) * 0.02
assert abs(glazing - 10 * pane) < 1e-6, (glazing, 10 * pane)
assert len(r["rooms"]) == 6, r["rooms"]
print("glazing %.3f m2 = 10 windows" % glazing)
PY

# ca-eval --grids: one row per room, named after it, with a daylight factor under the overcast sky.
"$eval" "$out/building.h5" --sky 1 --no-sun --grids "$out/grids.csv" > /dev/null
cat "$out/grids.csv"
test "$(grep -cE '^[01]\.0[123] [A-Za-z ]+,(3,4|4,3),12,([0-9.]+,){4}300,([0-9.]+,){3}[0-9.]+$' "$out/grids.csv")" = 6

cat > "$out/script.txt" <<SCRIPT
size 160x100
rooms
view perspective
screenshot $out/perspective.png
unfold 5
screenshot $out/unfolded-room-5.png
SCRIPT
"$view" "$out/building.h5" --headless --script "$out/script.txt" > "$out/view.txt"
cat "$out/view.txt"
for f in perspective unfolded-room-5; do
  test "$(head -c 4 "$out/$f.png" | od -An -tx1 | tr -d ' ')" = 89504e47
done
# Every space is a room, by its IFC name and storey, with patches of its own.
test "$(grep -c ' patches, height 2.8 m$' "$out/view.txt")" = 6
for room in "0.01 West office (Storey 0" "0.02 Meeting room (Storey 0" "0.03 East office (Storey 0" \
            "1.01 West office (Storey 1" "1.02 Meeting room (Storey 1" "1.03 East office (Storey 1"; do
  grep -q "^$room, [0-9.]* m²): [1-9][0-9]* patches" "$out/view.txt"
done
echo ifc-building-ok
