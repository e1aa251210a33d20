#!/usr/bin/env bash
# soller vs manifold3d on the same 200 x 200 square-hole plate (pitch 1.6 mm, wall 0.8 mm,
# H 6 mm, border 1 mm: 322 mm square), then a 1000 x 1000 soller STL-only run for wall time,
# peak RSS and triangles/s. Not part of CI; run by hand:
#
#   bash benches/compare.sh            # everything
#   SKIP_1000=1 bash benches/compare.sh
#   MANIFOLD_ROUTE=direct bash benches/compare.sh   # the naive route (minutes at 200 x 200)
#   VALIDATE=1 bash benches/compare.sh # also run tests/py/validate_mesh.py on both 200 x 200 outputs
#
# Results go to target/bench-out/ (report.json, logs, meshes).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
OUT="$ROOT/target/bench-out"
mkdir -p "$OUT"
section() { printf '\n======== %s\n' "$1"; }

section "environment"
bash scripts/setup-test-env.sh
PY="$ROOT/target/pyenv/bin/python"
if [[ ! -x /usr/bin/time ]]; then
    if [[ "$(id -u)" == 0 ]]; then
        apt-get install -y time >/dev/null 2>&1 || { apt-get update >/dev/null && apt-get install -y time >/dev/null; }
    else
        echo "compare.sh: /usr/bin/time missing (apt-get install time)" >&2; exit 1
    fi
fi
nproc; grep -m1 'model name' /proc/cpuinfo || true

# peak RSS (kB) and wall seconds from a /usr/bin/time -v log
rss_kb() { awk -F': ' '/Maximum resident set size/ {print $2}' "$1"; }
wall_s() { awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$1" | awk -F: '{ if (NF==3) print $1*3600+$2*60+$3; else print $1*60+$2 }'; }

section "release build of soller"
cargo build --release --bin soller
SOLLER="$ROOT/target/release/soller"

section "soller build plate-200 (stl,glb)"
rm -rf "$OUT/soller-200"; mkdir -p "$OUT/soller-200"
soller_ok=1
if /usr/bin/time -v -o "$OUT/soller-200.time" "$SOLLER" build benches/designs/plate-200.json \
        --out "$OUT/soller-200" --format stl,glb >"$OUT/soller-200.log" 2>&1 \
        && [[ -f "$OUT/soller-200/summary.json" ]]; then
    soller_s=$(wall_s "$OUT/soller-200.time")
    soller_rss=$(rss_kb "$OUT/soller-200.time")
    echo "soller: ${soller_s} s, peak RSS ${soller_rss} kB"
else
    soller_ok=0
    echo "soller build is not available or failed (see $OUT/soller-200.log):"
    tail -5 "$OUT/soller-200.log" || true
fi

section "manifold3d plate-200 (route ${MANIFOLD_ROUTE:-strips}, stl,glb via trimesh)"
rm -rf "$OUT/manifold-200"
/usr/bin/time -v -o "$OUT/manifold-200.time" "$PY" benches/manifold_compare.py \
    benches/designs/plate-200.json --out "$OUT/manifold-200" --route "${MANIFOLD_ROUTE:-strips}" \
    >"$OUT/manifold-200.json" 2>"$OUT/manifold-200.log"
cat "$OUT/manifold-200.log"
man_s=$(wall_s "$OUT/manifold-200.time")
man_rss=$(rss_kb "$OUT/manifold-200.time")
echo "manifold3d: ${man_s} s wall (python start-up and imports included), peak RSS ${man_rss} kB"
cat "$OUT/manifold-200.json"

if [[ "${VALIDATE:-0}" == 1 ]]; then
    section "validate both 200 x 200 outputs"
    "$PY" tests/py/validate_mesh.py --summary "$OUT/manifold-200/summary.json" \
        --design benches/designs/plate-200.json >"$OUT/manifold-200.validate.json" && echo "manifold3d output: valid"
    if [[ $soller_ok == 1 ]]; then
        "$PY" tests/py/validate_mesh.py --summary "$OUT/soller-200/summary.json" \
            --design benches/designs/plate-200.json >"$OUT/soller-200.validate.json" && echo "soller output: valid"
    fi
fi

if [[ -z "${SKIP_1000:-}" && $soller_ok == 1 ]]; then
    section "soller build plate-1000 (stl only)"
    rm -rf "$OUT/soller-1000"; mkdir -p "$OUT/soller-1000"
    /usr/bin/time -v -o "$OUT/soller-1000.time" "$SOLLER" build benches/designs/plate-1000.json \
        --out "$OUT/soller-1000" --format stl >"$OUT/soller-1000.log" 2>&1
    s1000=$(wall_s "$OUT/soller-1000.time")
    rss1000=$(rss_kb "$OUT/soller-1000.time")
    tri1000=$("$PY" -c 'import json,sys; print(json.load(open(sys.argv[1]))["triangles"])' "$OUT/soller-1000/summary.json")
    echo "soller 1000 x 1000: ${s1000} s, peak RSS ${rss1000} kB, ${tri1000} triangles," \
         "$("$PY" -c "print(f'{$tri1000/$s1000:,.0f}')") triangles/s"
fi

section "report"
"$PY" - "$OUT" "$soller_ok" "${soller_s:-}" "${soller_rss:-}" "$man_s" "$man_rss" \
    "${s1000:-}" "${rss1000:-}" "${tri1000:-}" <<'PY'
import json, sys
out, ok, ss, srss, ms, mrss, s1000, rss1000, tri1000 = sys.argv[1:]
m = json.load(open(f"{out}/manifold-200.json"))
rep = {"plate": "200 x 200 holes, 322 mm, H 6 mm",
       "manifold3d": {"wall_s": float(ms), "peak_rss_kb": int(mrss), "triangles": m["triangles"],
                       "route": m["route"], "phases_s": m["phases_s"], "version": m["version"]}}
if ok == "1":
    s = json.load(open(f"{out}/soller-200/summary.json"))
    rep["soller"] = {"wall_s": float(ss), "peak_rss_kb": int(srss), "triangles": s["triangles"]}
    rep["manifold_over_soller"] = round(float(ms) / float(ss), 2) if float(ss) > 0 else None
    print(f"200 x 200: soller {float(ss):.2f} s, manifold3d {float(ms):.2f} s: "
          f"manifold3d takes {rep['manifold_over_soller']}x soller's time")
else:
    print(f"200 x 200: manifold3d {float(ms):.2f} s; soller: not available")
if s1000:
    rep["soller_1000"] = {"wall_s": float(s1000), "peak_rss_kb": int(rss1000), "triangles": int(tri1000),
                          "triangles_per_s": round(int(tri1000) / float(s1000))}
json.dump(rep, open(f"{out}/report.json", "w"), indent=2)
print(json.dumps(rep, indent=2))
PY
