"""Compares two `clipgraph fk` CSVs joint by joint (by name, joints of the
first), the first times SCALE; prints the largest distance as a fraction
of body height (median vertical extent of the first's joints).
Usage: python3 compare_fk.py REFERENCE.csv SCALE OTHER.csv LABEL"""
import statistics
import sys


def read(csv, scale=1.0):
    frames = {}
    with open(csv) as f:
        next(f)
        for line in f:
            frame, name, x, y, z = line.strip().split(",")
            frames.setdefault(int(frame), {})[name] = tuple(float(v) * scale for v in (x, y, z))
    return frames


ref_csv, scale, other_csv, label = sys.argv[1:]
ref, other = read(ref_csv, float(scale)), read(other_csv)
if len(ref) != len(other):
    raise SystemExit(f"{label}: {len(ref)} reference frames, {len(other)} read")
worst = max(
    sum((a - b) ** 2 for a, b in zip(p, other[f][name])) ** 0.5
    for f, joints in ref.items()
    for name, p in joints.items()
)
height = statistics.median(max(p[1] for p in j.values()) - min(p[1] for p in j.values()) for j in ref.values())
relative = worst / height
status = "ok  " if relative <= 1e-4 else "FAIL"
print(f"ours      {status}  {label}  frames={len(ref)} max error {worst:.2e} = {relative:.2e} of body height ({height:.3f})")
sys.exit(0 if relative <= 1e-4 else 1)
