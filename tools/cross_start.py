#!/usr/bin/env python3
"""Start one walker's search from another walker's gait.

    tools/cross_start.py SRC.yaml DST.yaml OUT.yaml [--joints hip,knee]

Copies the Fourier coefficients (c0, a, b) of the named trajectories from
SRC (typically a model file written by `gait optimise`) into DST and writes
the result to OUT; everything else in DST (bodies, ankle, controller) is kept
as it is.  Used for docs/study.md, "Cross-started searches": e.g. the flexible
ankle walker searched from the normal walker's optimised hip and knee pattern:

    gait optimise --model models/normal.yaml --threads 2 --out N
    tools/cross_start.py N/normal.yaml models/flexible-ankle.yaml FfromN.yaml
    gait optimise --model FfromN.yaml --threads 2 --out FfromN

Exits 2 with a message naming the file, line and field when a trajectory or
coefficient line is missing.
"""
import re
import sys

FIELDS = ("c0", "a", "b")


def fail(msg):
    sys.stderr.write("cross_start: %s\n" % msg)
    sys.exit(2)


def blocks(path, lines):
    """Line index of each coefficient line: {joint: {field: index}}."""
    out, joint, in_traj = {}, None, False
    for i, line in enumerate(lines):
        if re.match(r"^trajectories:", line):
            in_traj = True
            continue
        if in_traj and re.match(r"^\S", line) and not line.startswith("#"):
            in_traj = False
        if not in_traj:
            continue
        m = re.match(r"^    (\w+):\s*(#.*)?$", line)
        if m:
            joint = m.group(1)
            out.setdefault(joint, {})
            continue
        m = re.match(r"^      (c0|a|b):", line)
        if m and joint:
            out[joint][m.group(1)] = i
    return out


def main(argv):
    args = [a for a in argv[1:] if not a.startswith("--")]
    joints = ["hip", "knee"]
    for k, a in enumerate(argv):
        if a == "--joints":
            if k + 1 >= len(argv):
                fail("--joints needs a value")
            joints = argv[k + 1].split(",")
            args = [x for x in args if x != argv[k + 1]]
    if len(args) != 3:
        fail("usage: cross_start.py SRC.yaml DST.yaml OUT.yaml [--joints hip,knee]")
    src, dst, out = args
    try:
        sl = open(src).read().split("\n")
        dl = open(dst).read().split("\n")
    except OSError as e:
        fail(str(e))
    sb, db = blocks(src, sl), blocks(dst, dl)
    for j in joints:
        for path, b in ((src, sb), (dst, db)):
            if j not in b:
                fail("%s: no trajectories.joints.%s" % (path, j))
            for f in FIELDS:
                if f not in b[j]:
                    fail("%s: trajectories.joints.%s: no '%s' line" % (path, j, f))
        for f in FIELDS:
            value = sl[sb[j][f]].split("#")[0].rstrip()
            dl[db[j][f]] = value + "   # from %s" % src
    with open(out + ".tmp", "w") as fh:
        fh.write("# %s with the %s trajectories of %s (tools/cross_start.py)\n"
                 % (dst, ", ".join(joints), src))
        fh.write("\n".join(dl))
    import os
    os.replace(out + ".tmp", out)


if __name__ == "__main__":
    main(sys.argv)
