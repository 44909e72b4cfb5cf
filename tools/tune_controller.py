#!/usr/bin/env python3
"""Random local search for ONE set of controller values that walks all three
walkers (normal, flexible ankle, SACH).  The score is walking quality only,
never fatigue: per run 10 x failed verdict checks + (10 s - fall time)
+ 20 x max(0, speed floor - speed) + max(peak force / 1.6 BW, peak torque /
limit) + 20 x each of their excesses over 1, summed over 12 runs (each walker
with its file's pattern, hip amplitude x0.95 with knee x1.05, x1.05 with
x0.95, and start phase 0.45), so that the values are not tuned to one
trajectory.  It drives bench/bench_sim_probe (a development tool; needs
python3, which the project does not otherwise use).

usage: tune_controller.py PROBE MODELS_DIR START ITER SEED OUT.json
  START  normal | flexible | sach (the seventh attempt's per-walker sets) or a
         JSON file of values (OUT.json of an earlier run)
  FIX=name,name  environment: keep these values fixed
  STAGE=1|2|3    environment (default 3): the score and space of each of the three
                 runs that produced the shipped common set (docs/model-notes.md,
                 eighth attempt), run in this order on two cores (about 25 min):
    STAGE=1 tune_controller.py PROBE models sach 600 1 best1.json
        score without the excess terms, stance_end <= 0.65, kd.knee <= 150,
        swing_tau_max <= 250, no ankle gains (ends at 82.8, 5 of 12 walking)
    STAGE=2 tune_controller.py PROBE models best1.json 800 2 best2.json
        the full score, no ankle gains (44.3, 9 of 12)
    STAGE=3 tune_controller.py PROBE models best2.json 900 3 best3.json
        everything (10.5, 12 of 12), rounded to four digits for the files
"""
import json, math, os, random, re, subprocess, sys
from concurrent.futures import ThreadPoolExecutor

PROBE, MD, START, ITER, SEED, OUT = sys.argv[1:7]
ITER, SEED = int(ITER), int(SEED)
STAGE = int(os.environ.get("STAGE", "3"))
WALKERS = ["normal", "flexible-ankle", "sach"]
VARIANTS = [[], ["amp.hip=0.95", "amp.knee=1.05"], ["amp.hip=1.05", "amp.knee=0.95"],
            ["phase=0.45"]]
# name: (kind, lo, hi); kind 'log' = multiplicative step, 'lin' = additive
SPACE = {
    "v_des": ("lin", 0.8, 1.3), "kp_trunk": ("log", 500, 5000), "kd_trunk": ("log", 20, 200),
    "pitch_des": ("lin", -0.1, 0.1), "c_v": ("lin", 0.0, 0.4), "k_clock": ("lin", 0.0, 1.5),
    "rate_max": ("lin", 0.05, 0.3), "stance_end": ("lin", 0.5, 0.72),
    "swing_tau_max": ("lin", 100, 300), "kp.knee": ("log", 300, 3000),
    "kd.knee": ("log", 10, 300), "kps.knee": ("log", 150, 3000), "kds.knee": ("log", 10, 200),
    "kp.ankle": ("log", 200, 3000), "kd.ankle": ("log", 2, 60), "kps.ankle": ("log", 500, 8000),
    "kds.ankle": ("log", 5, 150),
}
SETS = {
    "normal": dict(v_des=1.2, kp_trunk=1500, kd_trunk=60, pitch_des=0.05, c_v=0.15, k_clock=0.4,
                   rate_max=0.25, stance_end=0.5, swing_tau_max=145, **{"kp.knee": 1100,
                   "kd.knee": 30, "kps.knee": 450, "kds.knee": 60}),
    "flexible": dict(v_des=1.117, kp_trunk=3000, kd_trunk=89.54, pitch_des=-0.0321, c_v=0.1302,
                     k_clock=0.9823, rate_max=0.095, stance_end=0.62, swing_tau_max=141.4,
                     **{"kp.knee": 932, "kd.knee": 43.62, "kps.knee": 321.1, "kds.knee": 28.48}),
    "sach": dict(v_des=0.8747, kp_trunk=1695, kd_trunk=97.48, pitch_des=-0.034, c_v=0.1357,
                 k_clock=0.0856, rate_max=0.2973, stance_end=0.5769, swing_tau_max=184.7,
                 **{"kp.knee": 695.1, "kd.knee": 80.0, "kps.knee": 1756.0, "kds.knee": 86.82}),
}


def run(walker, var, x):
    args = [PROBE, f"{MD}/{walker}.yaml"] + [f"{k}={v:.6g}" for k, v in x.items()] + var
    out = subprocess.run(args, capture_output=True, text=True, timeout=120).stdout
    fails = out.count("[FAIL]")
    m = re.search(r"at t = ([0-9.]+) s", out)
    fall = 0.0
    if "[FAIL] no fall" in out:
        fall = 10.0 if "while settling" in out else 10.0 - float(m.group(1)) if m else 10.0
    sp = re.search(r"mean speed\s+(-?[0-9.na]+) m/s", out)
    speed = float(sp.group(1)) if sp and sp.group(1) != "nan" else 0.0
    fm = re.findall(r"([0-9.]+) BW", out)
    pk = max([float(f) for f in fm] or [9.0]) / 1.6
    tq = re.findall(r"(\d+)/(\d+) N m", out)
    tr = max([float(a) / float(b) for a, b in tq if float(b) > 0] or [3.0])
    lo = 1.05 if walker == "normal" else 0.8
    s = 10 * fails + fall + 20 * max(0.0, lo - speed) + max(pk, tr)
    if STAGE >= 2:
        s += 20 * max(0.0, pk - 1.0) + 20 * max(0.0, tr - 1.0)
    return s, fails, speed


def score(x, pool):
    jobs = [(w, v) for w in WALKERS for v in VARIANTS]
    res = list(pool.map(lambda wv: run(wv[0], wv[1], x), jobs))
    tot = sum(r[0] for r in res)
    walks = sum(1 for r in res if r[1] == 0)
    return tot, walks, [round(r[2], 3) for r in res]


def perturb(x, rng, scale):
    y = dict(x)
    for k in rng.sample(sorted(SPACE), rng.randint(1, 4)):
        kind, lo, hi = SPACE[k]
        v = y[k]
        if kind == "log":
            v = max(v, lo) * math.exp(rng.gauss(0, 0.25 * scale))
        else:
            v = v + rng.gauss(0, 0.15 * scale * (hi - lo))
        y[k] = min(hi, max(lo, v))
    return y


for k in os.environ.get("FIX", "").split(","):
    SPACE.pop(k, None)
if STAGE <= 2:  # the first two runs had no ankle gains in the search
    for k in ("kp.ankle", "kd.ankle", "kps.ankle", "kds.ankle"):
        SPACE.pop(k)
if STAGE == 1:  # and the first one narrower bounds
    SPACE["stance_end"] = ("lin", 0.5, 0.65)
    SPACE["kd.knee"] = ("log", 10, 150)
    SPACE["swing_tau_max"] = ("lin", 100, 250)
rng = random.Random(SEED)
x = json.load(open(START)) if START.endswith(".json") else dict(SETS[START])
for k, v in {"kp.ankle": 598.8, "kd.ankle": 8.25, "kps.ankle": 2500.0, "kds.ankle": 35.0}.items():
    x.setdefault(k, v)
if x.get("kds.knee", 0) == 0:
    x["kds.knee"] = 60.0
with ThreadPoolExecutor(2) as pool:
    best = score(x, pool)
    print(f"start {best[0]:.2f} walks {best[1]}/12 speeds {best[2]}", flush=True)
    scale = 1.0
    for it in range(ITER):
        y = perturb(x, rng, scale)
        s = score(y, pool)
        if s[0] < best[0]:
            x, best = y, s
            json.dump(x, open(OUT, "w"), indent=1)
            print(f"it {it} {s[0]:.2f} walks {s[1]}/12 speeds {s[2]}", flush=True)
            print("   ", {k: round(v, 4) for k, v in x.items()}, flush=True)
        if it % 50 == 49:
            scale = max(0.3, scale * 0.9)
print("best", best)
