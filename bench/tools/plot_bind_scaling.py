#!/usr/bin/env python3
"""Plots BM_bind_scaling from bind_bench's JSON output as an SVG (standard
library only): bind time (build + queries) against body triangles, log-log,
one line per backend x body kind x garment size, m = 8.

    python3 bench/tools/plot_bind_scaling.py docs/bench/bind_bench.json docs/bench/bind_scaling.svg
"""
import json
import math
import sys

BACKENDS = {0: "aabb", 1: "grid", 2: "brute"}
COLOURS = {("aabb", 3000): "#1f77b4", ("aabb", 10000): "#4a98d0", ("aabb", 100000): "#0b3c66",
           ("grid", 3000): "#d62728", ("grid", 10000): "#e8676a", ("grid", 100000): "#7a0f10"}


def main(src, dst):
    runs = json.load(open(src))["benchmarks"]
    series = {}
    for r in runs:
        name = r["name"]
        if not name.startswith("BM_bind_scaling/") or r.get("run_type") == "aggregate":
            continue
        backend, body, garment, m = (int(x) for x in name.split("/")[1:5])
        if m != 8 or backend not in (0, 1):
            continue
        kind = "sphere (uniform)" if body < 10 else "MakeHuman (non-uniform)"
        key = (BACKENDS[backend], kind, garment)
        ms = r["real_time"] if r["time_unit"] == "ms" else r["real_time"] / 1e6
        series.setdefault(key, []).append((r["body_triangles"], ms))
    if not series:
        sys.exit("no BM_bind_scaling runs in " + src)
    W, H, L, B, R, T = 760, 460, 70, 50, 230, 20
    xs = [x for s in series.values() for x, _ in s]
    ys = [y for s in series.values() for _, y in s]
    x0, x1 = math.log10(min(xs) / 1.2), math.log10(max(xs) * 1.2)
    y0, y1 = math.log10(min(ys) / 1.5), math.log10(max(ys) * 1.5)
    px = lambda x: L + (math.log10(x) - x0) / (x1 - x0) * (W - L - R)
    py = lambda y: H - B - (math.log10(y) - y0) / (y1 - y0) * (H - B - T)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
           f'<rect width="{W}" height="{H}" fill="white"/>',
           f'<line x1="{L}" y1="{H-B}" x2="{W-R}" y2="{H-B}" stroke="black"/>',
           f'<line x1="{L}" y1="{T}" x2="{L}" y2="{H-B}" stroke="black"/>']
    for e in range(math.ceil(x0), math.floor(x1) + 1):
        out.append(f'<text x="{px(10**e):.1f}" y="{H-B+18}" text-anchor="middle">1e{e}</text>')
    for e in range(math.ceil(y0), math.floor(y1) + 1):
        out.append(f'<text x="{L-8}" y="{py(10**e)+4:.1f}" text-anchor="end">{10**e:g} ms</text>')
        out.append(f'<line x1="{L}" y1="{py(10**e):.1f}" x2="{W-R}" y2="{py(10**e):.1f}" stroke="#ddd"/>')
    out.append(f'<text x="{(L+W-R)/2}" y="{H-10}" text-anchor="middle">body triangles</text>')
    legend_y = T + 10
    for (backend, kind, garment), pts in sorted(series.items()):
        pts.sort()
        colour = COLOURS.get((backend, garment), "gray")
        dash = "" if kind.startswith("sphere") else ' stroke-dasharray="6,3"'
        path = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in pts)
        out.append(f'<polyline points="{path}" fill="none" stroke="{colour}" stroke-width="2"{dash}/>')
        for x, y in pts:
            out.append(f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="3" fill="{colour}"/>')
        out.append(f'<line x1="{W-R+10}" y1="{legend_y}" x2="{W-R+35}" y2="{legend_y}" stroke="{colour}" stroke-width="2"{dash}/>')
        out.append(f'<text x="{W-R+40}" y="{legend_y+4}">{backend}, {garment//1000}k pts, {kind.split()[0]}</text>')
        legend_y += 18
    out.append("</svg>")
    open(dst, "w").write("\n".join(out) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
