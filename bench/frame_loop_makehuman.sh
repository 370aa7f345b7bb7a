#!/usr/bin/env bash
# Issue 25's per-frame loop on the MakeHuman body (docs/benchmarks.md, "The
# frame loop on the MakeHuman body"): each shared garment placed by its
# .mhclo on the base mesh (decimetres, group body), refitted, rigged, bound
# and driven by cmu_131_01 at 10 fps with the pipeline's defaults (contact
# handling on), once on 1 core (taskset -c 0: TBB then runs one thread) and
# once on all. Per run: the stages' time per frame from report.json
# (skinning, deformation, body contact, garment response, verification,
# continuous proof) and the setup before the first frame. Then, on the
# frames the 2-core run exported, continuous_bench's verification loop
# (1 and 2 threads), its setup and first frame, and the plain CGAL check of
# the same frames. Prints one JSON object. Exit 77 when the data is missing.
#
#   frame_loop_makehuman.sh BUILD_DIR [DATA]   (DATA: ../shared/data by default)
set -euo pipefail
shopt -s inherit_errexit

BUILD=$(readlink -f "$1")
TRYON="$BUILD/apps/tryon/tryon"
BENCH="$BUILD/bench/continuous_bench"
HERE=$(dirname "$(readlink -f "$0")")
DATA=$(readlink -f "${2:-${TRYON_DATA_DIR:-$HERE/../../shared/data}}")
MH="$DATA/makehuman"
MOTION="$DATA/bvh/cmu_131_01.bvh"
for f in "$MH/base.obj" "$MOTION" "$TRYON" "$BENCH"; do
  [ -f "$f" ] || { echo "frame_loop_makehuman.sh: missing $f" >&2; exit 77; }
done
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
garments=(female_casualsuit01 female_sportsuit01 male_casualsuit01 male_casualsuit03)

echo "{\"command\": \"bench/frame_loop_makehuman.sh\", \"motion\": \"cmu_131_01 at 10 fps\", \"runs\": ["
first=1
for g in "${garments[@]}"; do
  "$TRYON" -q mhclo-place --base "$MH/base.obj" --mhclo "$MH/clothes/$g/$g.mhclo" --garment "$MH/clothes/$g/$g.obj" \
    -o "$T/$g.obj" --scale 0.1
  for cores in 1 2; do
    out="$T/$g-$cores"
    pin=()
    [ "$cores" -eq 1 ] && pin=(taskset -c 0)
    export_frames=()
    [ "$cores" -eq 2 ] && export_frames=(--export-frames ply)
    "${pin[@]}" "$TRYON" -q animate --body "$MH/base.obj" --group body --scale 0.1 --garment "$T/$g.obj" \
      --motion "$MOTION" --fps 10 "${export_frames[@]}" --no-video --no-glb --no-fail \
      --out "$out" >/dev/null 2>&1
    bench_json="null"
    if [ "$cores" -eq 2 ]; then
      TRYON_CONTINUOUS_FRAMES="$out/frames" "$BENCH" --benchmark_filter='frames' --benchmark_min_time=2 \
        --benchmark_out="$T/bench.json" --benchmark_out_format=json >/dev/null 2>&1
      bench_json="$T/bench.json"
    fi
    [ $first -eq 1 ] || echo ","
    first=0
    python3 - "$out/report.json" "$g" "$cores" "$bench_json" <<'PY'
import json, sys
report, garment, cores, bench = sys.argv[1:]
r = json.load(open(report))
t, v = r["timings"], r["verdict"]
n = t["frames"]
per_frame = {k: round(t[k + "_ms"] / n, 3) for k in
             ("skinning", "deformation", "body_contact", "contact_response", "verification", "continuous_proof")}
per_frame["loop"] = round(sum(per_frame.values()), 3)
setup = {k: round(t[k + "_ms"], 1) for k in ("inputs", "refit", "rig", "bind") if k + "_ms" in t}
run = {"garment": garment, "cores": int(cores), "frames": n, "garment_vertices": r["inputs"]["garments"][0]["vertices"],
       "body_vertices": r["inputs"]["body"]["vertices"], "final_clean": v["frames_clean"],
       "unresolved": v["frames_unresolved"], "raw_clean": v["raw"]["frames_clean"],
       "per_frame_ms": per_frame, "setup_ms": setup}
if bench != "null":
    b = {}
    for x in json.load(open(bench))["benchmarks"]:
        b[x["name"]] = {k: round(x[k], 3) for k in ("real_time", "proof_ms", "clearance_ms", "interval_ms",
                                                    "body_check_ms", "clean_frame_fraction") if k in x}
    run["verify_bench"] = b
print(json.dumps(run), end="")
PY
  done
done
echo "]}"
