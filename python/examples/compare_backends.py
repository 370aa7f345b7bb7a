"""Worked example (docs/python.md): bind a garment to a body with the paper's
uniform grid and with the AABB tree, time both over body sizes, and verify a
deformed frame.

    PYTHONPATH=build/python python3 python/examples/compare_backends.py \
        --cli build/apps/tryon/tryon --data ../shared/data [--plot backends.png]

With --data, the MakeHuman body (hm08's group "body", decimetres) wears
male_casualsuit01 placed by its .mhclo; the size sweep uses the generated
mannequin at growing face counts. Prints a table (and plots it with
matplotlib when installed and --plot is given).
"""
import argparse
import pathlib
import subprocess
import tempfile

import numpy as np

import tryon


def generated(cli, folder, faces):
    """The generated mannequin at `faces` triangles and its suit, as arrays."""
    body, suit = folder / f"body_{faces}.obj", folder / f"suit_{faces}.obj"
    subprocess.run([cli, "-q", "generate", "--body", body, "--garment", "suit", "--garment-out", suit,
                    "--faces", str(faces)], check=True)
    return tryon.read_mesh(str(body)) + tryon.read_mesh(str(suit))


def makehuman(cli, folder, data):
    """hm08's body in metres and male_casualsuit01 placed on it by its .mhclo,
    then refitted to it (as placed, 236 of its vertices are inside the skin)."""
    mh = pathlib.Path(data) / "makehuman"
    g = mh / "clothes" / "male_casualsuit01" / "male_casualsuit01"
    placed, fitted = folder / "male_casualsuit01.obj", folder / "male_casualsuit01_fitted.obj"
    subprocess.run([cli, "-q", "mhclo-place", "--base", mh / "base.obj", "--mhclo", f"{g}.mhclo",
                    "--garment", f"{g}.obj", "-o", placed, "--scale", "0.1"], check=True)
    subprocess.run([cli, "-q", "refit", "--template-body", mh / "base.obj", "--body", mh / "base.obj", "--group", "body",
                    "--body-scale", "0.1", "--garment", placed, "--garment-scale", "1", "-o", fitted], check=True,
                   stdout=subprocess.DEVNULL)
    V, F = tryon.read_mesh(str(mh / "base.obj"), groups=["body"], scale=0.1)
    return (V, F) + tryon.read_mesh(str(fitted))


def time_backends(V, F, GV, m=8):
    """Build and query times (ms) of each backend binding GV to (V, F); the bindings are equal."""
    rows, bindings = [], {}
    for backend in ("grid", "aabb"):
        b = tryon.bind(V, F, GV, m=m, backend=backend)
        bindings[backend] = b
        rows.append({"backend": backend, "body_faces": len(F), "garment_vertices": len(GV),
                     "build_ms": b.build_ms, "query_ms": b.query_ms})
    assert np.array_equal(bindings["grid"].triangles, bindings["aabb"].triangles)  # same answers
    return rows, bindings["aabb"]


def breathe(V, amount=0.01):
    """The body with its chest pushed out by up to `amount` metres (smoothly,
    away from the vertical axis): a deformed frame of the same faces."""
    centre = V.mean(axis=0)
    chest = np.exp(-((V[:, 1] - (centre[1] + 0.35)) / 0.15) ** 2)
    radial = V - centre
    radial[:, 1] = 0
    radial /= np.maximum(np.linalg.norm(radial, axis=1, keepdims=True), 1e-9)
    return V + amount * chest[:, None] * radial


def main(cli="tryon", data=None, sizes=(4000, 16000, 64000), plot=None):
    rows = []
    with tempfile.TemporaryDirectory() as d:
        folder = pathlib.Path(d)
        if data and (pathlib.Path(data) / "makehuman" / "base.obj").exists():
            V, F, GV, GF = makehuman(cli, folder, data)
            mh_rows, binding = time_backends(V, F, GV)
            rows += [dict(r, body="MakeHuman") for r in mh_rows]
            rest = tryon.verify(V, F, GV, GF)
            print(f"MakeHuman body at rest in male_casualsuit01: {rest.status}")
            moved = breathe(V)
            frame = tryon.verify(moved, F, binding.deform(moved), GF)
            print(f"MakeHuman body breathing in male_casualsuit01: {frame.status}, "
                  f"{frame.inside_vertices.size} garment vertices inside, "
                  f"min clearance {frame.min_clearance * 1000:.1f} mm")
        for faces in sizes:
            V, F, GV, GF = generated(cli, folder, faces)
            size_rows, _ = time_backends(V, F, GV)
            rows += [dict(r, body="mannequin") for r in size_rows]
    print(f"{'body':10} {'faces':>7} {'backend':7} {'build ms':>9} {'query ms':>9}")
    for r in rows:
        print(f"{r['body']:10} {r['body_faces']:7d} {r['backend']:7} {r['build_ms']:9.2f} {r['query_ms']:9.2f}")
    if plot:
        try:
            import matplotlib
            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            print("matplotlib is not installed: no plot")
            return rows
        for backend in ("grid", "aabb"):
            pts = [(r["body_faces"], r["build_ms"] + r["query_ms"]) for r in rows
                   if r["backend"] == backend and r["body"] == "mannequin"]
            plt.plot(*zip(*pts), marker="o", label=backend)
        plt.xlabel("body faces")
        plt.ylabel("bind time, ms (build + query)")
        plt.legend()
        plt.savefig(plot)
    return rows


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cli", default="tryon", help="the tryon program")
    p.add_argument("--data", help="the shared data folder (MakeHuman); optional")
    p.add_argument("--sizes", type=int, nargs="+", default=[4000, 16000, 64000], help="mannequin face counts")
    p.add_argument("--plot", help="write a plot here (needs matplotlib)")
    a = p.parse_args()
    main(a.cli, a.data, a.sizes, a.plot)
