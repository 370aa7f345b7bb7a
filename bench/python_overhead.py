"""The Python package's overhead on tryon.verify (issue 27: at most 5%).

The MakeHuman body (hm08's group "body", 26,756 triangles) wearing
male_casualsuit01 placed by its .mhclo and refitted (clean): each call's wall
time in Python against the wall time of the C++ call inside it (the
verifier's own function, timed around it by the binding: VerifyResult.call_ms),
so the difference is what the binding adds: converting and checking the
arrays, building the meshes, the result object.

    PYTHONPATH=build/python python3 bench/python_overhead.py --cli build/apps/tryon/tryon \
        --data ../shared/data --out docs/bench/python_overhead.json

Writes JSON: per-call medians (ms) and the overhead as a fraction.
"""
import argparse
import json
import pathlib
import statistics
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "python" / "examples"))
import compare_backends  # noqa: E402  (its MakeHuman set-up)

import tryon  # noqa: E402


def main():
    p = argparse.ArgumentParser(description="tryon.verify's overhead from Python")
    p.add_argument("--cli", default="tryon")
    p.add_argument("--data", required=True)
    p.add_argument("--repetitions", type=int, default=30)
    p.add_argument("--out", help="JSON file to write")
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as d:
        V, F, GV, GF = compare_backends.makehuman(a.cli, pathlib.Path(d), a.data)
    results = {}
    for name, call in {
        "verify": lambda: tryon.verify(V, F, GV, GF),
        "SequenceVerifier.verify": (lambda seq: (lambda: seq.verify(V, GV)))(tryon.SequenceVerifier(V, F, GV, GF)),
    }.items():
        call()  # warm up
        wall, inside = [], []
        for _ in range(a.repetitions):
            t0 = time.perf_counter()
            r = call()
            wall.append((time.perf_counter() - t0) * 1000)
            inside.append(r.call_ms)
        assert r.status == "clean", r.status
        w, c = statistics.median(wall), statistics.median(inside)
        results[name] = {"python_wall_ms": w, "cpp_call_ms": c, "overhead_ms": w - c, "overhead_fraction": (w - c) / c}
    out = {"body_faces": int(len(F)), "garment_vertices": int(len(GV)), "repetitions": a.repetitions,
           "results": results}
    text = json.dumps(out, indent=2)
    print(text)
    if a.out:
        pathlib.Path(a.out).write_text(text + "\n")


if __name__ == "__main__":
    main()
