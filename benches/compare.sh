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
#   BENCH_N=50 BIG_N=50 bash benches/compare.sh   # quick check on benches/designs/plate-50.json
#   SOLLER_BIN=path bash benches/compare.sh        # time another binary (default target/release/soller)
#
# Results go to target/bench-out/ (report.json, logs, meshes).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
OUT="$ROOT/target/bench-out"
N="${BENCH_N:-200}"
BIG="${BIG_N:-1000}"
PLATE="benches/designs/plate-$N.json"
PLATE_BIG="benches/designs/plate-$BIG.json"
[[ -f "$PLATE" && -f "$PLATE_BIG" ]] || { echo "compare.sh: no $PLATE or $PLATE_BIG" >&2; exit 1; }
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
echo "cores: $(nproc); $(grep -m1 'model name' /proc/cpuinfo || true)"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)  (timings on a shared machine are noisy; CPU s is steadier)"

# peak RSS (kB) and wall seconds from a /usr/bin/time -v log
rss_kb() { awk -F': ' '/Maximum resident set size/ {print $2}' "$1"; }
cpu_s() { awk -F': ' '/User time|System time/ {t += $2} END {print t}' "$1"; }
wall_s() { awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$1" | awk -F: '{ if (NF==3) print $1*3600+$2*60+$3; else print $1*60+$2 }'; }

section "release build of soller"
cargo build --release --bin soller
SOLLER="${SOLLER_BIN:-$ROOT/target/release/soller}"
echo "binary under test: $SOLLER"

section "soller build plate-$N (stl,glb)"
rm -rf "$OUT/soller-$N"; mkdir -p "$OUT/soller-$N"
soller_ok=1
if /usr/bin/time -v -o "$OUT/soller-$N.time" "$SOLLER" build $PLATE \
        --out "$OUT/soller-$N" --format stl,glb --no-report >"$OUT/soller-$N.log" 2>&1 \
        && [[ -f "$OUT/soller-$N/summary.json" ]]; then
    soller_s=$(wall_s "$OUT/soller-$N.time")
    soller_rss=$(rss_kb "$OUT/soller-$N.time")
    soller_cpu=$(cpu_s "$OUT/soller-$N.time")
    echo "soller: ${soller_s} s wall, ${soller_cpu} s CPU, peak RSS ${soller_rss} kB"
else
    soller_ok=0
    echo "soller build is not available or failed (see $OUT/soller-$N.log):"
    tail -5 "$OUT/soller-$N.log" || true
fi

section "manifold3d plate-$N (route ${MANIFOLD_ROUTE:-strips}, stl,glb via trimesh)"
rm -rf "$OUT/manifold-$N"
/usr/bin/time -v -o "$OUT/manifold-$N.time" "$PY" benches/manifold_compare.py \
    $PLATE --out "$OUT/manifold-$N" --route "${MANIFOLD_ROUTE:-strips}" \
    >"$OUT/manifold-$N.json" 2>"$OUT/manifold-$N.log"
cat "$OUT/manifold-$N.log"
man_s=$(wall_s "$OUT/manifold-$N.time")
man_rss=$(rss_kb "$OUT/manifold-$N.time")
man_cpu=$(cpu_s "$OUT/manifold-$N.time")
echo "manifold3d: ${man_s} s wall (python start-up and imports included), ${man_cpu} s CPU, peak RSS ${man_rss} kB"
cat "$OUT/manifold-$N.json"

if [[ "${VALIDATE:-0}" == 1 ]]; then
    section "validate both $N x $N outputs"
    "$PY" tests/py/validate_mesh.py --summary "$OUT/manifold-$N/summary.json" \
        --design $PLATE >"$OUT/manifold-$N.validate.json" && echo "manifold3d output: valid"
    if [[ $soller_ok == 1 ]]; then
        "$PY" tests/py/validate_mesh.py --summary "$OUT/soller-$N/summary.json" \
            --design $PLATE >"$OUT/soller-$N.validate.json" && echo "soller output: valid"
    fi
fi

if [[ -z "${SKIP_1000:-}" && $soller_ok == 1 ]]; then
    section "soller build plate-$BIG (stl only)"
    rm -rf "$OUT/soller-$BIG"; mkdir -p "$OUT/soller-$BIG"
    /usr/bin/time -v -o "$OUT/soller-$BIG.time" "$SOLLER" build $PLATE_BIG \
        --out "$OUT/soller-$BIG" --format stl --no-report >"$OUT/soller-$BIG.log" 2>&1
    s1000=$(wall_s "$OUT/soller-$BIG.time")
    rss1000=$(rss_kb "$OUT/soller-$BIG.time")
    tri1000=$("$PY" -c 'import json,sys; print(json.load(open(sys.argv[1]))["triangles"])' "$OUT/soller-$BIG/summary.json")
    echo "soller $BIG x $BIG: ${s1000} s, peak RSS ${rss1000} kB, ${tri1000} triangles," \
         "$("$PY" -c "print(f'{$tri1000/$s1000:,.0f}')") triangles/s"
fi

section "report"
"$PY" - "$OUT" "$soller_ok" "${soller_s:-}" "${soller_rss:-}" "$man_s" "$man_rss" \
    "${s1000:-}" "${rss1000:-}" "${tri1000:-}" "${soller_cpu:-}" "$man_cpu" "$(cut -d' ' -f1-3 /proc/loadavg)" "$N" "$BIG" <<'PY'
import json, sys
out, ok, ss, srss, ms, mrss, s1000, rss1000, tri1000, scpu, mcpu, load, n, big = sys.argv[1:]
m = json.load(open(f"{out}/manifold-{n}.json"))
rep = {"plate": f"{n} x {n} holes, pitch 1.6 mm, wall 0.8 mm, H 6 mm, border 1 mm", "load_average_after": load,
       "manifold3d": {"wall_s": float(ms), "cpu_s": float(mcpu), "peak_rss_kb": int(mrss),
                       "triangles": m["triangles"], "in_script_mesh_s": m["mesh_s"],
                       "route": m["route"], "phases_s": m["phases_s"], "version": m["version"]}}
if ok == "1":
    s = json.load(open(f"{out}/soller-{n}/summary.json"))
    rep["soller"] = {"wall_s": float(ss), "cpu_s": float(scpu), "peak_rss_kb": int(srss),
                     "triangles": s["triangles"]}
    rep["manifold_over_soller_wall"] = round(float(ms) / float(ss), 2) if float(ss) > 0 else None
    rep["manifold_over_soller_cpu"] = round(float(mcpu) / float(scpu), 2) if float(scpu) > 0 else None
    print(f"{n} x {n}: soller {float(ss):.2f} s wall / {float(scpu):.2f} s CPU, manifold3d "
          f"{float(ms):.2f} s wall / {float(mcpu):.2f} s CPU: manifold3d takes "
          f"{rep['manifold_over_soller_wall']}x soller's wall time, {rep['manifold_over_soller_cpu']}x its CPU time")
else:
    print(f"{n} x {n}: manifold3d {float(ms):.2f} s; soller: not available")
if s1000:
    rep[f"soller_{big}_stl"] = {"wall_s": float(s1000), "peak_rss_kb": int(rss1000), "triangles": int(tri1000),
                          "triangles_per_s": round(int(tri1000) / float(s1000))}
json.dump(rep, open(f"{out}/report.json", "w"), indent=2)
print(json.dumps(rep, indent=2))
PY
