#!/usr/bin/env python3
"""Compares a `tiles_select` run with the `cesium-view --selected` report it was made from:
the same tiles, and per tile the same screen-space error (relative 1e-6), or for a leaf
(error 0, SSE 0) the same distance. A refining REPLACE tile's reported distance is not
compared: CesiumJS overwrites it with its nearest child's for load priority after the SSE
was computed from it.
usage: compare_selection.py CESIUM.json OURS.json"""
import json
import sys

cesium, ours = (json.load(open(p)) for p in sys.argv[1:3])
theirs = {t["tile"]: t for t in cesium["selected"]}
mine = {t["tile"]: t for t in ours["selected"]}
if set(theirs) != set(mine):
    sys.exit(f"different tiles:\n  CesiumJS only {sorted(set(theirs) - set(mine))}\n  ours only {sorted(set(mine) - set(theirs))}")
for tile, t in theirs.items():
    key = "screen_space_error" if t["geometric_error"] > 0 else "distance_to_camera"
    if True:
        a, b = t[key], mine[tile][key]
        if abs(a - b) > 1e-6 * max(abs(a), abs(b), 1.0):
            sys.exit(f"{tile}: {key} {b} here, {a} in CesiumJS")
if ours["errors"]:
    sys.exit(f"errors: {ours['errors']}")
print(f"{len(mine)} tiles, the same as CesiumJS's (depths {sorted({t['depth'] for t in mine.values()})})")
