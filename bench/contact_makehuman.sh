#!/usr/bin/env bash
# Contact response on the MakeHuman body (docs/benchmarks.md, issue 18): each
# shared garment placed by its .mhclo on the MakeHuman base mesh (decimetres,
# group body), driven by the shared CMU files (10 fps) and by 01_01 and 01_03
# from assimp-testmodels (5 fps), with the pipeline's defaults (contact on).
# Prints one JSON object: per run the frame counts (raw clean, final clean,
# unresolved), the body self-contact frames and those proven free after it,
# the frames whose gaps were widened, the intervals proven clean, and the
# wall time. Exit 77 when the data is missing.
#
#   contact_makehuman.sh TRYON [DATA]     (DATA: ../shared/data by default)
set -euo pipefail
shopt -s inherit_errexit

TRYON=$(readlink -f "$1")
HERE=$(dirname "$(readlink -f "$0")")
DATA=$(readlink -f "${2:-${TRYON_DATA_DIR:-$HERE/../../shared/data}}")
MH="$DATA/makehuman"
ASSIMP=/usr/share/assimp/models/BVH
for f in "$MH/base.obj" "$DATA/bvh/cmu_131_01.bvh" "$DATA/bvh/cmu_131_02.bvh" "$ASSIMP/01_01.bvh" "$ASSIMP/01_03.bvh"; do
  [ -f "$f" ] || { echo "contact_makehuman.sh: missing $f" >&2; exit 77; }
done
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

garments=(female_casualsuit01 female_sportsuit01 male_casualsuit01 male_casualsuit03)
motions=("$DATA/bvh/cmu_131_01.bvh:10" "$DATA/bvh/cmu_131_02.bvh:10" "$ASSIMP/01_01.bvh:5" "$ASSIMP/01_03.bvh:5")

for g in "${garments[@]}"; do
  "$TRYON" -q mhclo-place --base "$MH/base.obj" --mhclo "$MH/clothes/$g/$g.mhclo" --garment "$MH/clothes/$g/$g.obj" \
    -o "$T/$g.obj" --scale 0.1
done
echo "{\"command\": \"bench/contact_makehuman.sh\", \"runs\": ["
first=1
for g in "${garments[@]}"; do
  for m in "${motions[@]}"; do
    file=${m%:*} fps=${m##*:} name=$(basename "${m%:*}" .bvh)
    out="$T/$g-$name"
    t0=$(date +%s.%N)
    "$TRYON" -q animate --body "$MH/base.obj" --group body --scale 0.1 --garment "$T/$g.obj" --motion "$file" \
      --fps "$fps" --no-video --no-glb --no-fail --out "$out" >/dev/null 2>&1
    t1=$(date +%s.%N)
    [ $first -eq 1 ] || echo ","
    first=0
    python3 - "$out/report.json" "$g" "$name" "$fps" "$t0" "$t1" <<'EOF'
import json, sys
report, garment, motion, fps, t0, t1 = sys.argv[1:]
r = json.load(open(report))
v = r["verdict"]
frames = r["frames"]
contact = [f for f in frames if f.get("body_contact", {}).get("pairs_before", 0) > 0]
print(json.dumps({
    "garment": garment, "motion": motion, "fps": float(fps), "frames": v["frames_verified"],
    "rest_pose": v["rest_pose"][0]["status"], "raw_clean": v["raw"]["frames_clean"], "final_clean": v["frames_clean"],
    "unresolved": v["frames_unresolved"], "body_self_contact": len(contact),
    "body_proven_free_after": sum(1 for f in contact if f["body_contact"]["pairs_after"] == 0),
    "gaps_widened": v["contact"].get("frames_with_gaps_widened", 0),
    "intervals_checked": v["intervals"]["checked"], "intervals_clean": v["intervals"]["clean"],
    "wall_s": round(float(t1) - float(t0), 1)}), end="")
EOF
  done
done
echo "]}"
