#!/usr/bin/env python3
"""How many ZUPTs of a drive_0708 run fired at rest and how many on the move.

Usage: scripts/zupt_rest_count.py INNOVATIONS_CSV [POS] [SPEED]

INNOVATIONS_CSV is the run's `innovations_csv` (columns time,aid,...); POS the RTKLIB
solution with velocities (default data/drive_0708/raw/gnss_1934_sf.pos, GPST, 4 Hz);
SPEED the reference speed [m/s] below which the vehicle counts as at rest (default 0.05).
Each ZUPT is classified by the reference speed at the nearest .pos epoch (within 0.2 s).
Also prints the number of ZUPT slots (0.1 s apart) the reference spends at rest, the
most a perfect detector could fire.
"""

import bisect
import csv
import math
import sys


def pos_speeds(path):
    """(sow, speed) of every .pos epoch (GPST, week day from the date)."""
    import datetime

    out = []
    with open(path) as f:
        for line in f:
            if line.startswith("%") or not line.strip():
                continue
            v = line.split()
            day = datetime.date.fromisoformat(v[0].replace("/", "-"))
            dow = (day.weekday() + 1) % 7  # GPS week starts on Sunday
            h, m, s = v[1].split(":")
            sow = dow * 86400 + int(h) * 3600 + int(m) * 60 + float(s)
            vn, ve, vu = float(v[15]), float(v[16]), float(v[17])
            out.append((sow, math.sqrt(vn * vn + ve * ve + vu * vu)))
    return out


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        sys.exit(2)
    innovations = sys.argv[1]
    pos = sys.argv[2] if len(sys.argv) > 2 else "data/drive_0708/raw/gnss_1934_sf.pos"
    limit = float(sys.argv[3]) if len(sys.argv) > 3 else 0.05
    ref = pos_speeds(pos)
    times = [t for t, _ in ref]
    with open(innovations) as f:
        zupts = [float(r["time"]) for r in csv.DictReader(f) if r["aid"] == "zupt"]
    if not zupts:
        print("zupt: 0 (rest 0, moving 0, unknown 0)")
        return
    rest = moving = unknown = 0
    notes = []
    for t in zupts:
        k = bisect.bisect_left(times, t)
        near = [j for j in (k - 1, k) if 0 <= j < len(ref)]
        j = min(near, key=lambda j: abs(times[j] - t))
        if abs(times[j] - t) > 0.2:
            unknown += 1
            notes.append(f"  {t:.2f}: no reference epoch within 0.2 s")
        elif ref[j][1] < limit:
            rest += 1
        else:
            moving += 1
            notes.append(f"  {t:.2f}: moving, reference speed {ref[j][1]:.3f} m/s")
    # rest time of the reference over the run (the .pos is 4 Hz; a slot is 0.1 s)
    with open(innovations) as f:
        all_times = [float(r["time"]) for r in csv.DictReader(f)]
    first, last = min(all_times), max(all_times)
    at_rest = sum(1 for t, s in ref if first <= t <= last and s < limit)
    print("\n".join(notes))
    print(
        f"zupt: {len(zupts)} (rest {rest}, moving {moving}, unknown {unknown}); "
        f"reference at rest {at_rest / 4.0:.1f} s = {at_rest * 2.5:.0f} slots of 0.1 s"
    )


if __name__ == "__main__":
    main()
