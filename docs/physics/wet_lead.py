#!/usr/bin/env python3
"""How far the wetted band leads a wall droplet's advancing (lower) contact line, and how fast the
droplet slides. Per `dropcal simulate` folder: the mean over the samples from T_G on (gravity's
start) of `contact_low_m` - `wet_low_m` in spacings, the centre of mass's fall from the first
sample at T_G to the last and its mean speed, the summary's status and angles.
Usage: wet_lead.py DX_M T_G DIR [DIR ...]."""
import csv, json, statistics, sys

dx, tg = float(sys.argv[1]), float(sys.argv[2])
for d in sys.argv[3:]:
    rows = list(csv.DictReader(open(f"{d}/timeseries.csv")))
    z = [k for k in rows[0] if k.startswith("com_")][-1]
    after = [r for r in rows if float(r["t_s"]) >= tg]
    lead = statistics.mean(
        (float(r["contact_low_m"]) - float(r["wet_low_m"])) / dx for r in after
    )
    fall = float(after[0][z]) - float(after[-1][z])
    t0, t1 = float(after[0]["t_s"]), float(after[-1]["t_s"])
    s = json.load(open(f"{d}/summary.json"))
    print(
        f"{d}: lead {lead:.2f} dx; fell {fall * 1e3:.1f} mm from {t0:.3f} to {t1:.3f} s "
        f"({fall * 1e3 / (t1 - t0):.0f} mm/s); {s['status']}; "
        f"θR {s['receding_deg']:.1f} ± {s['receding_err_deg']:.1f}°, "
        f"θA {s['advancing_deg']:.1f} ± {s['advancing_err_deg']:.1f}°"
    )
