#!/usr/bin/env python3
"""The soak's verdict (tests/soak/run.sh): the resident-memory table with the least-squares slope
of each process after the warm-up, the recording's figures, an SVG of RSS over time, and the
exit status: 0 when every criterion holds, 1 otherwise. The figures are printed in any case."""
import argparse
import csv
import json
import re
import sys
from collections import OrderedDict

# A slope over a shorter window says more about allocator and page-cache steps than about a
# leak: 1 MiB/h is 170 KiB in 10 min, a few malloc arena trims.
MIN_GATED_WINDOW_S = 600


def least_squares(ts, ys):
    n = len(ts)
    mt, my = sum(ts) / n, sum(ys) / n
    sxx = sum((t - mt) ** 2 for t in ts)
    if sxx == 0:
        return 0.0, my
    slope = sum((t - mt) * (y - my) for t, y in zip(ts, ys)) / sxx
    return slope, my - slope * mt


def load_rss(path):
    series = OrderedDict()  # process -> [(t_s, vm_rss_kib, rss_anon_kib)]
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            anon = row["rss_anon_kib"]
            series.setdefault(row["process"], []).append(
                (float(row["elapsed_s"]), int(row["vm_rss_kib"]), int(anon) if anon else None))
    return series


def memory_rows(series, warmup_s):
    rows = []
    for name, pts in series.items():
        after = [p for p in pts if p[0] >= warmup_s]
        row = {"process": name, "first": pts[0][1], "last": pts[-1][1],
               "max": max(p[1] for p in pts), "n": len(after), "window_s": 0.0,
               "slope": None, "anon_slope": None, "rel": None, "fit": None}
        if len(after) >= 3:
            ts = [p[0] for p in after]
            slope, icpt = least_squares(ts, [p[1] for p in after])
            row["window_s"] = ts[-1] - ts[0]
            row["slope"] = slope * 60  # KiB/min
            row["fit"] = (ts[0], icpt + slope * ts[0], ts[-1], icpt + slope * ts[-1])
            mean = sum(p[1] for p in after) / len(after)
            row["rel"] = 100 * slope * 3600 / mean  # %/h of the mean after warm-up
            if all(p[2] is not None for p in after):
                row["anon_slope"] = least_squares(ts, [p[2] for p in after])[0] * 60
        rows.append(row)
    return rows


def svg(series, rows, warmup_s, path):
    """One panel per process, each on its own scale: flatness is what matters, not size. RssAnon
    stays in the CSV and the table: on the same scale it would flatten the VmRSS line."""
    w, ph, ml, mr, mt, gap = 860, 150, 80, 30, 30, 40
    h = mt + len(series) * (ph + gap)
    t_max = max(p[0] for pts in series.values() for p in pts) or 1.0
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" '
           f'font-family="sans-serif" font-size="11">',
           f'<rect width="{w}" height="{h}" fill="white"/>',
           f'<text x="{ml}" y="18" font-size="13">Resident memory per process (MiB) over wall '
           f'time (min); grey: warm-up, dashed: least-squares fit after it</text>']
    for k, (name, pts) in enumerate(series.items()):
        row = rows[k]
        y0 = mt + k * (ph + gap) + 20
        vals = [p[1] for p in pts]
        lo, hi = min(vals) / 1024, max(vals) / 1024
        if hi - lo < 1.0:  # at least 1 MiB of range, so a flat line looks flat
            mid = (hi + lo) / 2
            lo, hi = mid - 0.5, mid + 0.5
        pw = w - ml - mr

        def x(t):
            return ml + pw * t / t_max

        def y(kib):
            return y0 + ph - ph * (kib / 1024 - lo) / (hi - lo)

        slope = "n/a" if row["slope"] is None else f'{row["slope"]:+.2f} KiB/min'
        out.append(f'<text x="{ml}" y="{y0 - 6}" font-size="12">{name}: VmRSS, slope after the '
                   f'warm-up {slope}</text>')
        out.append(f'<rect x="{ml}" y="{y0}" width="{pw}" height="{ph}" fill="none" stroke="#999"/>')
        if warmup_s > 0:
            out.append(f'<rect x="{ml}" y="{y0}" width="{x(min(warmup_s, t_max)) - ml:.1f}" '
                       f'height="{ph}" fill="#eee"/>')
        for frac in (0, 0.5, 1):
            v = lo + frac * (hi - lo)
            yy = y0 + ph - ph * frac
            out.append(f'<text x="{ml - 6}" y="{yy + 4:.1f}" text-anchor="end">{v:.2f}</text>')
        for frac in (0, 0.25, 0.5, 0.75, 1):
            t = frac * t_max
            out.append(f'<text x="{x(t):.1f}" y="{y0 + ph + 14}" text-anchor="middle">'
                       f'{t / 60:.1f}</text>')
        line = " ".join(f"{x(p[0]):.1f},{y(p[1]):.1f}" for p in pts)
        out.append(f'<polyline points="{line}" fill="none" stroke="#1f77b4" stroke-width="1.5"/>')
        if row["fit"]:
            t1, v1, t2, v2 = row["fit"]
            out.append(f'<line x1="{x(t1):.1f}" y1="{y(v1):.1f}" x2="{x(t2):.1f}" y2="{y(v2):.1f}" '
                       f'stroke="black" stroke-dasharray="5,3"/>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def ints_from(pattern, line):
    m = re.search(pattern, line or "")
    return [int(g) for g in m.groups()] if m else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--csv", required=True)
    ap.add_argument("--summary", required=True, help="maglev-review summary --json output")
    ap.add_argument("--svg", required=True)
    ap.add_argument("--wall-s", type=float, required=True)
    ap.add_argument("--sim-s", type=float, required=True)
    ap.add_argument("--warmup-s", type=float, default=120)
    ap.add_argument("--max-slope-kib-h", type=float, default=1024)
    ap.add_argument("--switches", type=int, default=0, help="accepted")
    ap.add_argument("--rejected", type=int, default=0)
    ap.add_argument("--final-trips", default="?")
    ap.add_argument("--plant-log-line", default="")
    ap.add_argument("--recorder-log-line", default="")
    ap.add_argument("--failure", action="append", default=[])
    a = ap.parse_args()
    failures = list(a.failure)

    series = load_rss(a.csv)
    rows = memory_rows(series, a.warmup_s)
    if series:
        svg(series, rows, a.warmup_s, a.svg)
    limit_min = a.max_slope_kib_h / 60
    print(f"\nResident memory (VmRSS, KiB); slopes by least squares over the samples after the "
          f"{a.warmup_s:.0f} s warm-up, limit {a.max_slope_kib_h:.0f} KiB/h = {limit_min:.2f} KiB/min")
    print(f"  {'process':<13}{'first':>9}{'last':>9}{'max':>9}{'slope KiB/min':>15}{'%/hour':>9}"
          f"{'RssAnon KiB/min':>17}{'window':>9}")
    for r in rows:
        slope = "n/a" if r["slope"] is None else f'{r["slope"]:+.2f}'
        rel = "n/a" if r["rel"] is None else f'{r["rel"]:+.3f}'
        anon = "n/a" if r["anon_slope"] is None else f'{r["anon_slope"]:+.2f}'
        print(f"  {r['process']:<13}{r['first']:>9}{r['last']:>9}{r['max']:>9}{slope:>15}{rel:>9}"
              f"{anon:>17}{r['window_s'] / 60:>7.1f} m")
        if r["slope"] is None:
            continue
        if r["window_s"] < MIN_GATED_WINDOW_S:
            print(f"    (not judged: {r['window_s']:.0f} s after the warm-up, "
                  f"the slope needs {MIN_GATED_WINDOW_S} s)")
        elif r["slope"] > limit_min:
            failures.append(f"{r['process']} grows {r['slope'] * 60:.0f} KiB/h "
                            f"(limit {a.max_slope_kib_h:.0f})")
    if not series:
        failures.append("no memory samples")

    try:
        with open(a.summary) as f:
            s = json.load(f)
    except (OSError, ValueError):
        s = None
        failures.append("no readable recording summary")
    plant = ints_from(r"stopped after (\d+) ticks.*deadline misses (\d+), trace drops (\d+), "
                      r"schedule slips (\d+), lockstep timeouts (\d+), DDS write errors (\d+)",
                      a.plant_log_line)
    recorder = ints_from(r"\((\d+) messages, (\d+) plant samples, (\d+) gaps, (\d+) dropped\)",
                         a.recorder_log_line)
    ratio = a.sim_s / a.wall_s if a.wall_s > 0 else 0.0
    print("\nLoop and recording")
    print(f"  soak               {a.wall_s:.0f} s wall, {a.sim_s:.1f} s simulated: "
          f"{ratio:.3f}x real time")
    if s:
        switches = s.get("switches", [])
        skipped = [sw for sw in switches if not sw.get("contiguous", False)]
        jump = max((abs(sw.get("voltage_jump_v", 0.0)) for sw in switches), default=0.0)
        trips = s.get("trips", [])
        loop = s.get("loop", {})
        print(f"  recording          {s.get('duration_s', 0):.1f} s plant time, "
              f"{s.get('samples', 0)} samples")
        print(f"  lost / seq gaps    {s.get('missing_samples', '?')} lost, "
              f"{s.get('seq_gaps', '?')} gaps")
        print(f"  dropped            {loop.get('trace_dropped', '?')} plant trace, "
              f"{recorder[3] if recorder else '?'} at the recorder")
        print(f"  deadline misses    {loop.get('deadline_misses', '?')}"
              + (f", lockstep timeouts {plant[4]}" if plant else ""))
        print(f"  switches           {a.switches} accepted, {a.rejected} rejected; "
              f"{len(switches)} in the recording, {len(skipped)} with a skipped tick, "
              f"largest voltage jump {jump:.3g} V")
        print(f"  trips latched      {len(trips)} in the recording"
              + "".join(f"\n    {t}" for t in trips) + f"; supervisor at the end: {a.final_trips}")
        if s.get("missing_samples", 1) or s.get("seq_gaps", 1):
            failures.append("samples lost or seq gaps in the recording")
        if loop.get("trace_dropped", 0) or (recorder and recorder[3]):
            failures.append("samples dropped before the recording")
        if trips or a.final_trips not in ("none", "?"):
            failures.append("a trip latched")
        if skipped:
            failures.append(f"{len(skipped)} switch(es) skipped a tick")
        if len(switches) < a.switches:
            failures.append(f"{a.switches} switches accepted but {len(switches)} recorded")
    if a.rejected:
        failures.append(f"{a.rejected} switch(es) rejected")
    if a.switches + a.rejected == 0 and a.wall_s > 0:
        failures.append("no switch was made")

    print()
    if failures:
        print("SOAK FAILED:")
        for f in failures:
            print(f"  - {f}")
        return 1
    print("SOAK PASSED")
    return 0


if __name__ == "__main__":
    sys.exit(main())
