#!/usr/bin/env python3
"""Generate crates/hanim/src/tables.rs from the H-Anim 2.0 name table.

Input: hanim_names_from_X3DUOM4.0.tsv (derived from the Web3D X3D Unified Object Model 4.0,
BSD-style Web3D licence), found in $GEBAAR_REFERENCE or ../shared/reference.

Joint centres the table leaves empty are derived here by the rules documented in
docs/hanim.md (mirror, chain interpolation, toe rows, face); every derived centre is marked
`CentreSource::Derived` in the output.  Run:

    python3 crates/hanim/tools/gen_tables.py > crates/hanim/src/tables.rs

The test `tables_match_reference` in crates/hanim checks the result against the TSV.
"""
import os, sys

ref = os.environ.get("GEBAAR_REFERENCE") or os.path.join(
    os.path.dirname(__file__), "..", "..", "..", "..", "shared", "reference")
path = os.path.join(ref, "hanim_names_from_X3DUOM4.0.tsv")

joints, segments, sites = [], [], []
for line in open(path, encoding="utf-8"):
    if line.startswith("#") or line.startswith("kind\t"):
        continue
    f = line.rstrip("\n").split("\t")
    while len(f) < 7:
        f.append("")
    kind, idx, name, loa, parent, default, alias = f
    row = dict(name=name, loa=int(loa), parent=parent,
               centre=[float(x) for x in default.split()] if default.strip() else None,
               aliases=[a for a in alias.split(",") if a])
    {"Joint": joints, "Segment": segments, "FeaturePoint": sites}[kind].append(row)

index = {j["name"]: i for i, j in enumerate(joints)}
for i, j in enumerate(joints):
    if j["parent"]:
        assert index[j["parent"]] < i, j["name"]
children = {i: [] for i in range(len(joints))}
for i, j in enumerate(joints):
    if j["parent"]:
        children[index[j["parent"]]].append(i)

# H-Anim 1.x names the table lacks (H-Anim 1.1 specification spellings).
# The big toe and thumb have a single interphalangeal joint; files such as JinLOA4 name it
# with the "distal" spelling of the other digits.
extra_aliases = {
    "humanoid_root": ["HumanoidRoot"],
    "l_tarsal_distal_interphalangeal_2": ["l_metatarsal"],
    "l_tarsal_interphalangeal_1": ["l_tarsal_distal_interphalangeal_1"],
    "r_tarsal_interphalangeal_1": ["r_tarsal_distal_interphalangeal_1"],
    "l_carpal_interphalangeal_1": ["l_carpal_distal_interphalangeal_1"],
    "r_carpal_interphalangeal_1": ["r_carpal_distal_interphalangeal_1"],
}
for n, a in extra_aliases.items():
    for x in a:
        if x not in joints[index[n]]["aliases"]:
            joints[index[n]]["aliases"].append(x)

# Default centres in the table that are plainly wrong, replaced by the mirror rule below.
CORRECTED = {
    "r_carpal_distal_interphalangeal_5":
        "the table puts the right pinky's distal joint 5.7 mm above its middle joint (y 0.7540 > 0.7483), bending the finger back on itself; the left side has it 1.75 cm below",
}
for n in CORRECTED:
    joints[index[n]]["centre"] = None

source = ["Spec" if j["centre"] else None for j in joints]
C = [j["centre"] for j in joints]
def sub(a, b): return [x - y for x, y in zip(a, b)]
def add(a, b): return [x + y for x, y in zip(a, b)]
def mirror(v): return [-v[0], v[1], v[2]]
def parent_of(i): return index[joints[i]["parent"]] if joints[i]["parent"] else None

# Rule 1: mirror the opposite side's offset from its parent.
for i, j in enumerate(joints):
    n = j["name"]
    if C[i] is None and n[:2] in ("l_", "r_"):
        o = index.get(("r_" if n[0] == "l" else "l_") + n[2:])
        p, op = parent_of(i), parent_of(o) if o is not None else None
        if o is not None and C[o] and p is not None and C[p] and op is not None and C[op]:
            C[i] = add(C[p], mirror(sub(C[o], C[op])))
            source[i] = "Derived"

# Rule 2 (face): eyelids rotate about the eyeball centre; eyebrows sit above and in front of
# it; the jaw hinge lies just in front of and below the midpoint of the two tragion points.
site = {s["name"]: s for s in sites}
for side in "lr":
    eye = C[index[f"{side}_eyeball_joint"]]
    C[index[f"{side}_eyelid_joint"]] = list(eye)
    C[index[f"{side}_eyebrow_joint"]] = add(eye, [0.0, 0.030, 0.020])
    source[index[f"{side}_eyelid_joint"]] = source[index[f"{side}_eyebrow_joint"]] = "Derived"
lt, rt = site["l_tragion"]["centre"], site["r_tragion"]["centre"]
C[index["temporomandibular"]] = [(lt[0] + rt[0]) / 2, (lt[1] + rt[1]) / 2 - 0.012, (lt[2] + rt[2]) / 2 + 0.008]
source[index["temporomandibular"]] = "Derived"

# Rule 4: any joint still without a centre is spaced evenly on the line from its nearest
# ancestor with a centre to its nearest descendant with one (first child first).
def first_descendant_with_centre(i, depth=1):
    for c in children[i]:
        if C[c] is not None:
            return c, depth
        r = first_descendant_with_centre(c, depth + 1)
        if r:
            return r
    return None
def interpolate():
  changed = True
  while changed:
      changed = False
      for i in range(len(joints)):
          if C[i] is None:
              p = parent_of(i)
              if p is None or C[p] is None:
                  continue
              r = first_descendant_with_centre(i)
              if r is None:
                  continue
              d, depth = r
              C[i] = [a + (b - a) / (depth + 1) for a, b in zip(C[p], C[d])]
              source[i] = "Derived"
              changed = True

interpolate()

# Rule 3 (toes 1, 3, 4, 5): the toe-2 joint at the same place in its chain, moved sideways
# so the toe ends under its distal-phalanx feature point (the table gives those).
toe_map = {
    "cuneonavicular_{n}": "cuneonavicular_2",
    "tarsometatarsal_{n}": "tarsometatarsal_2",
    "metatarsophalangeal_{n}": "metatarsophalangeal_2",
    "tarsal_proximal_interphalangeal_{n}": "tarsal_proximal_interphalangeal_2",
    "tarsal_distal_interphalangeal_{n}": "tarsal_distal_interphalangeal_2",
    "tarsal_interphalangeal_{n}": "tarsal_distal_interphalangeal_2",
}
for side in "lr":
    tip2 = site[f"{side}_tarsal_distal_phalanx_2"]["centre"]
    for n in (1, 3, 4, 5):
        tip = site[f"{side}_tarsal_distal_phalanx_{n}"]["centre"]
        dx = tip[0] - tip2[0]
        for pat, base in toe_map.items():
            name = f"{side}_" + pat.format(n=n)
            if name in index and C[index[name]] is None:
                b = C[index[f"{side}_{base}"]]
                C[index[name]] = [b[0] + dx, b[1], b[2]]
                source[index[name]] = "Derived"

interpolate()
missing = [joints[i]["name"] for i in range(len(joints)) if C[i] is None]
assert not missing, missing

def q(s): return '"' + s.replace('"', '\\"') + '"'
def f(x): return "%.5f" % float(x)
def arr(v): return "[" + ", ".join(f(x) for x in v) + "]"
def strs(a): return "&[" + ", ".join(q(x) for x in a) + "]"

out = []
w = out.append
w("// @generated by crates/hanim/tools/gen_tables.py from hanim_names_from_X3DUOM4.0.tsv")
w("// (derived from the Web3D X3D Unified Object Model 4.0; BSD-style Web3D licence).")
w("// Do not edit by hand: rerun the generator.  Checked by tests/tables_match_reference.rs.")
w("")
w("use crate::tables_types::{CentreSource, JointInfo, SegmentInfo, SiteInfo};")
w("")
w(f"/// Number of H-Anim 2.0 joints (LOA 4).")
w(f"pub const JOINT_COUNT: usize = {len(joints)};")
w("")
w("/// Every H-Anim 2.0 joint, parent before child (the specification's order).")
w(f"pub static JOINTS: [JointInfo; {len(joints)}] = [")
for i, j in enumerate(joints):
    p = parent_of(i)
    w(f"    JointInfo {{ name: {q(j['name'])}, parent: {p if p is not None else 'u16::MAX'}, loa: {j['loa']}, "
      f"centre: {arr(C[i])}, centre_source: CentreSource::{source[i]}, aliases: {strs(j['aliases'])} }},")
w("];")
w("")
w("/// Joints whose default centre in the reference table is wrong and is derived instead,")
w("/// with the reason.")
w(f"pub static CORRECTED_CENTRES: [(&str, &str); {len(CORRECTED)}] = [")
for n, why in CORRECTED.items():
    w(f"    ({q(n)}, {q(why)}),")
w("];")
w("")
w("/// Every H-Anim 2.0 segment with the joint it hangs from.")
w(f"pub static SEGMENTS: [SegmentInfo; {len(segments)}] = [")
for s in segments:
    w(f"    SegmentInfo {{ name: {q(s['name'])}, joint: {index[s['parent']]}, loa: {s['loa']}, aliases: {strs(s['aliases'])} }},")
w("];")
w("")
w("/// Every H-Anim 2.0 site (feature point) with its segment and, where given, default position.")
w(f"pub static SITES: [SiteInfo; {len(sites)}] = [")
for s in sites:
    pos = f"Some({arr(s['centre'])})" if s["centre"] else "None"
    w(f"    SiteInfo {{ name: {q(s['name'])}, segment: {q(s['parent'])}, loa: {s['loa']}, position: {pos}, aliases: {strs(s['aliases'])} }},")
w("];")
print("\n".join(out))
