"""Writes data/sepang-plantation.geojson: an ILLUSTRATIVE estate near Sepang (Selangor), invented.

Sixteen blocks on a 4 x 4 grid of roads, laid out in UTM zone 47N (EPSG:32647) around
101.70 E, 2.70 N (pyproj gives the origin's easting and northing). Block corners are jittered by a
seeded random generator, so the blocks are irregular quadrilaterals of about 25-70 ha. Block C2
has a hole (a retention pond); block D4 is a MultiPolygon (cut in two by a canal). Each block's
terrain is placed between Table 1's undrained and drained states (docs/MODEL.md section 5): wetter
blocks to the west (near the coast), drier to the east. Nothing here is measured.

Run: /work/venv-base/bin/python scripts/make-sepang-plantation.py
"""

import json
import random
from pathlib import Path

from pyproj import Transformer

UNDRAINED = dict(bulk_density_kn_m3=1.53, cohesion_kpa=1.36, friction_angle_deg=23.78, mat_stiffness_kn_m3=27.07,
                 peat_stiffness_kn_m3=224.38)
DRAINED = dict(bulk_density_kn_m3=1.82, cohesion_kpa=2.73, friction_angle_deg=27.22, mat_stiffness_kn_m3=41.79,
               peat_stiffness_kn_m3=356.8)
DRAINED_SD = dict(bulk_density_kn_m3_sd=0.78, cohesion_kpa_sd=0.39, friction_angle_deg_sd=2.19,
                  mat_stiffness_kn_m3_sd=13.37, peat_stiffness_kn_m3_sd=74.27)


def main() -> None:
    rng = random.Random(30)
    to_utm = Transformer.from_crs("EPSG:4326", "EPSG:32647", always_xy=True)
    x0, y0 = to_utm.transform(101.70, 2.70)
    x0, y0 = round(x0, -2), round(y0, -2)
    cols = [0.0, 540.0, 1420.0, 2060.0, 2960.0]  # road centre lines, m east of the origin
    rows = [0.0, 480.0, 1290.0, 1850.0, 2640.0]  # m north of the origin
    road = 12.0  # half the width of a road
    # The corner grid, jittered once so that neighbouring blocks share their roads.
    grid = {(i, j): (cols[i] + rng.uniform(-40, 40), rows[j] + rng.uniform(-40, 40))
            for i in range(len(cols)) for j in range(len(rows))}
    features = []
    drainage_names = ["undrained", "partly drained", "partly drained", "drained"]
    for j in range(4):
        for i in range(4):
            name = f"{'ABCD'[j]}{i + 1}"
            # Corners, shrunk by the road half-width, counter-clockwise from the south-west.
            sw, se, ne, nw = grid[(i, j)], grid[(i + 1, j)], grid[(i + 1, j + 1)], grid[(i, j + 1)]
            ring = [(sw[0] + road, sw[1] + road), (se[0] - road, se[1] + road), (ne[0] - road, ne[1] - road),
                    (nw[0] + road, nw[1] - road)]
            # West (i = 0) is wet, east (i = 3) drained; a little noise between blocks.
            w = min(max(i / 3.0 + rng.uniform(-0.12, 0.12), 0.0), 1.0)
            if j == 0 and i <= 1:
                w = max(w - 0.25, 0.0)  # a low, wet corner near the coast
            props = {"block": name, "division": "Sepang North" if j >= 2 else "Sepang South",
                     "planted": 1998 + (i * 3 + j * 2) % 17, "drainage": drainage_names[min(int(w * 4), 3)]}
            for k in UNDRAINED:
                v = UNDRAINED[k] + w * (DRAINED[k] - UNDRAINED[k])
                props[k] = round(v, 2)
            if w >= 0.75:
                props.update(DRAINED_SD)
            abs_ring = [[round(x0 + x, 2), round(y0 + y, 2)] for x, y in ring]
            abs_ring.append(abs_ring[0])
            if name == "C2":
                # A retention pond of about 4 ha in the middle: a hole, clockwise.
                cx = sum(p[0] for p in abs_ring[:4]) / 4
                cy = sum(p[1] for p in abs_ring[:4]) / 4
                hole = [[cx - 110, cy - 90], [cx - 110, cy + 90], [cx + 110, cy + 90], [cx + 110, cy - 90]]
                hole = [[round(a, 2), round(b, 2)] for a, b in hole]
                hole.append(hole[0])
                props["note"] = "a retention pond of about 4 ha inside the block (a hole)"
                geometry = {"type": "Polygon", "coordinates": [abs_ring, hole]}
            elif name == "D4":
                # Cut north-south by a 20 m canal half-way along the block: two parts.
                (ax, ay), (bx, by), (cx_, cy_), (dx, dy) = [tuple(p) for p in abs_ring[:4]]
                m_s = ((ax + bx) / 2, (ay + by) / 2)
                m_n = ((dx + cx_) / 2, (dy + cy_) / 2)
                west = [[ax, ay], [m_s[0] - 10, m_s[1]], [m_n[0] - 10, m_n[1]], [dx, dy]]
                east = [[m_s[0] + 10, m_s[1]], [bx, by], [cx_, cy_], [m_n[0] + 10, m_n[1]]]
                parts = []
                for part in (west, east):
                    r = [[round(a, 2), round(b, 2)] for a, b in part]
                    r.append(r[0])
                    parts.append([r])
                props["note"] = "cut in two by a canal (a MultiPolygon)"
                geometry = {"type": "MultiPolygon", "coordinates": parts}
            else:
                geometry = {"type": "Polygon", "coordinates": [abs_ring]}
            features.append({"type": "Feature", "properties": props, "geometry": geometry})
    doc = {
        "type": "FeatureCollection",
        "name": "sepang-plantation",
        "description": "ILLUSTRATIVE: an invented oil-palm estate near Sepang, Selangor (UTM 47N), NOT measured "
                       "data. Blocks, roads, the pond, the canal and every terrain value are made up, placed between "
                       "the paper's Table 1 undrained and drained means (Ataur et al. 2004); see "
                       "scripts/make-sepang-plantation.py.",
        "crs": {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32647"}},
        "features": features,
    }
    out = Path(__file__).resolve().parent.parent / "data" / "sepang-plantation.geojson"
    text = json.dumps(doc, indent=None, separators=(",", ": "))
    # One feature a line, as GDAL writes it.
    text = text.replace('{"type": "Feature"', '\n{"type": "Feature"')
    out.write_text(text + "\n")


if __name__ == "__main__":
    main()
