#!/usr/bin/env python3
"""Clip the GEM Global Active Faults shapefile geometry (no .dbf in the repository snapshot)
by bounding boxes and write them to one GeoJSON, in lon/lat (WGS84, as the .prj says).

    python3 datasets/gem/clip.py SHP OUT.geojson name:lon_min,lat_min,lon_max,lat_max ...

A record is kept when its bounding box overlaps the clip box; its geometry is kept whole (not
cut at the box edge), so segment lengths are not altered. `gem_record` is the 0-based record
number in gem_active_faults.shp: the feature's identity in the source. Standard library only.
"""
import json, struct, sys

def records(path):
    with open(path, "rb") as f:
        data = f.read()
    pos, rec = 100, 0
    while pos < len(data):
        _num, clen = struct.unpack(">ii", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + 2 * clen]
        pos += 8 + 2 * clen
        stype = struct.unpack("<i", body[:4])[0]
        if stype in (3, 13, 23):  # PolyLine, PolyLineZ, PolyLineM
            xmin, ymin, xmax, ymax = struct.unpack("<4d", body[4:36])
            nparts, npts = struct.unpack("<ii", body[36:44])
            parts = list(struct.unpack("<%di" % nparts, body[44:44 + 4 * nparts]))
            off = 44 + 4 * nparts
            pts = [struct.unpack("<2d", body[off + 16 * i:off + 16 * i + 16]) for i in range(npts)]
            parts.append(npts)
            lines = [pts[parts[k]:parts[k + 1]] for k in range(nparts)]
            yield rec, (xmin, ymin, xmax, ymax), lines
        rec += 1

def main():
    shp, out = sys.argv[1], sys.argv[2]
    boxes = []
    for arg in sys.argv[3:]:
        name, b = arg.split(":")
        boxes.append((name, [float(v) for v in b.split(",")]))
    hits = {name: [] for name, _ in boxes}
    for rec, (x0, y0, x1, y1), lines in records(shp):
        for name, (bx0, by0, bx1, by1) in boxes:
            if x0 <= bx1 and x1 >= bx0 and y0 <= by1 and y1 >= by0:
                geom = ({"type": "LineString", "coordinates": [list(p) for p in lines[0]]}
                        if len(lines) == 1 else
                        {"type": "MultiLineString", "coordinates": [[list(p) for p in l] for l in lines]})
                hits[name].append({"type": "Feature", "properties": {"gem_record": rec}, "geometry": geom})
    # one feature per record, in record order, with the boxes it came from
    byrec = {}
    for name, _ in boxes:
        for f in hits[name]:
            rec = f["properties"]["gem_record"]
            byrec.setdefault(rec, f)["properties"].setdefault("clip", [])
            if name not in byrec[rec]["properties"]["clip"]:
                byrec[rec]["properties"]["clip"].append(name)
    features = [byrec[r] for r in sorted(byrec)]
    fc = {"type": "FeatureCollection",
          "clip_boxes": {name: b for name, b in boxes},
          "features": features}
    with open(out, "w") as f:
        f.write('{"type":"FeatureCollection","clip_boxes":%s,"features":[\n' % json.dumps(fc["clip_boxes"]))
        f.write(",\n".join(json.dumps(x, separators=(",", ":")) for x in features))
        f.write("\n]}\n")
    for name, _ in boxes:
        print(name, [x["properties"]["gem_record"] for x in hits[name]])

main()
