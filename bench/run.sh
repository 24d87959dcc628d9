#!/usr/bin/env bash
# bench/run.sh — rebuild deckland-bench (Release) and regenerate the results
# table of bench/README.md (between its bench-table markers).
#
#   bench/run.sh [build-dir]        default build dir: build/bench
#
# Runs every benchmark with 5 repetitions and reports the median: CPU time for
# the automatically timed benchmarks (robust to other processes sharing the
# cores); for LandingController::step and push_tags (timed alone inside a
# stream of inputs) the median of the individual calls' steady_clock times. The raw JSON is kept in <build-dir>/bench-results.json. Takes
# about 1-2 minutes after the build. Environment: BENCH_REPETITIONS (5),
# BENCH_MIN_TIME (seconds per repetition, 0.1), BENCH_FILTER (regex, all).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "${here}/.." && pwd)"
build="${1:-${root}/build/bench}"
reps="${BENCH_REPETITIONS:-5}"
min_time="${BENCH_MIN_TIME:-0.1}"
filter="${BENCH_FILTER:-.}"

cd "${root}"
configure() { cmake --preset release -B "${build}" -DDECKLAND_BUILD_BENCH=ON >/dev/null; }
is_release() { grep -q '^CMAKE_BUILD_TYPE:STRING=Release$' "${build}/CMakeCache.txt"; }
configure
# A build dir made with another compiler path (e.g. /usr/bin/g++ for the preset's g++) makes CMake
# wipe its cache and configure once without the preset's variables: an empty CMAKE_BUILD_TYPE, an
# unoptimised build (seen: the step at 90 us). A second configure restores them; never time a build
# that is not Release.
is_release || configure
if ! is_release; then
  echo "bench/run.sh: ${build} is not a Release build (CMAKE_BUILD_TYPE); use a fresh build dir" >&2
  exit 1
fi
cmake --build "${build}" -j2 --target deckland-bench
json="${build}/bench-results.json"
"${build}/bench/deckland-bench" \
  --benchmark_format=json \
  --benchmark_repetitions="${reps}" \
  --benchmark_report_aggregates_only=true \
  --benchmark_min_time="${min_time}" \
  --benchmark_filter="${filter}" >"${json}"

/usr/bin/python3 - "${json}" "${here}/README.md" "${reps}" <<'PY'
import json, re, sys

json_path, readme_path, reps = sys.argv[1], sys.argv[2], sys.argv[3]
doc = json.load(open(json_path))
ctx = doc["context"]

# median aggregate of every benchmark; time in ns
rows = {}
for b in doc["benchmarks"]:
    if b.get("aggregate_name") != "median":
        continue
    name = b["run_name"]
    scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[b["time_unit"]]
    manual = name.endswith("/manual_time")
    t = (b["real_time"] if manual else b["cpu_time"]) * scale
    if manual and "call_median_ns" in b:
        t = b["call_median_ns"]  # median of the individual calls (see controller_bench.cpp)
    key = name.replace("/manual_time", "")
    rows[key] = dict(t=t, manual=manual, mean=b["real_time"] * scale, counters={k: v for k, v in b.items() if k not in (
        "name", "family_index", "per_family_instance_index", "run_name", "run_type", "repetitions",
        "threads", "aggregate_name", "aggregate_unit", "iterations", "real_time", "cpu_time", "time_unit")})

def t(name):
    return rows[name]["t"] if name in rows else None

peak = None
if "BM_Peak_ScalarMulAdd" in rows:
    peak = rows["BM_Peak_ScalarMulAdd"]["counters"]["flops"] / rows["BM_Peak_ScalarMulAdd"]["t"]  # flops/ns

def paper_for(name):
    m = re.match(r"BM_Fusion_\w+/(\d+)$", name)
    return t("BM_Fusion_PaperLinear/%s" % m.group(1)) if m else t("BM_Fusion_PaperLinear/13")

def peer_for(name):
    m = re.match(r"BM_Fusion_\w+/(\d+)$", name)
    if m:
        return t("BM_OpenCV_SqpnpLM/%s" % m.group(1)), "SQPnP+LM/%s" % m.group(1)
    if name.startswith("BM_PlanarPose_"):
        return t("BM_OpenCV_IppeSquarePerTag/1"), "IPPE_SQUARE/1"
    if name == "BM_Controller_PushTags13Joint":
        return t("BM_OpenCV_SqpnpLM/13"), "SQPnP+LM/13"
    return None, None

def fmt_t(x):
    if x is None:
        return "—"
    if x >= 1e6:
        return "%.2f ms" % (x / 1e6)
    if x >= 1e4:
        return "%.1f µs" % (x / 1e3)
    return "%.0f ns" % x

def fmt_r(x):
    if x is None:
        return "—"
    return "%.3g" % x

notes_keys = ["tags_used", "tags_detected", "decimate", "detected_fraction", "passes", "lm_iterations", "lm_evaluations", "lm_attempts", "corners",
              "in_compensation", "grid_per_push", "seed_largest_tag", "seed_prior", "physics_ticks"]
lines = []
lines.append("| benchmark | time/call | ÷ PaperLinear | ÷ OpenCV peer (which) | flops | bound | measured ÷ bound | counters |")
lines.append("|---|---:|---:|---:|---:|---:|---:|---|")
order = []
for b in doc["benchmarks"]:
    k = b["run_name"].replace("/manual_time", "")
    if k in rows and k not in order:
        order.append(k)
for name in order:
    if name in ("BM_Peak_ScalarMulAdd",):
        continue
    r = rows[name]
    c = r["counters"]
    pl = paper_for(name)
    peer, peer_name = peer_for(name)
    flops = c.get("flops")
    bound = flops / peak if (flops and peak) else None
    notes = ", ".join("%s %s" % (k, ("%.3g" % c[k])) for k in notes_keys if k in c)
    if r["manual"]:
        notes = (notes + ", " if notes else "") + "manual: median call; mean %s" % fmt_t(r["mean"])
    lines.append("| `%s` | %s | %s | %s | %s | %s | %s | %s |" % (
        name.replace("BM_", ""), fmt_t(r["t"]),
        fmt_r(r["t"] / pl) if pl else "—",
        ("%s (%s)" % (fmt_r(r["t"] / peer), peer_name)) if peer else "—",
        ("%.0f" % flops) if flops else ("0" if flops == 0 else "—"),
        fmt_t(bound) if bound else "—",
        fmt_r(r["t"] / bound) if bound else "—",
        notes))

def ratio(a, b):
    return (a / b) if (a is not None and b) else None

targets = []
j13, sq13, r13, p13 = t("BM_Fusion_Joint/13"), t("BM_OpenCV_SqpnpLM/13"), t("BM_Fusion_Robust/13"), t("BM_Fusion_PaperLinear/13")
step, push, det1 = t("BM_Controller_Step13Joint"), t("BM_Controller_PushTags13Joint"), t("BM_Detect_FullFrame_Decimate1/13")
def verdict(ok):
    return "—" if ok is None else ("met" if ok else "**missed**")
x = ratio(sq13, j13)
targets.append("| Joint/13 at least 10x faster than SQPnP+LM on the same 52 corners, no prior (the first frame) | SQPnP+LM ÷ Joint = %s | %s |" % (fmt_r(x), verdict(None if x is None else x >= 10)))
x = ratio(sq13, t("BM_Fusion_JointPrior/13"))
targets.append("| the same from a frame-old prior (every later frame: the controller passes the previous pose) | SQPnP+LM ÷ JointPrior = %s | %s |" % (fmt_r(x), verdict(None if x is None else x >= 10)))
x = ratio(t("BM_OpenCV_RefineLMFromPrior/13"), t("BM_Fusion_JointPrior/13"))
targets.append("| (no target) JointPrior/13 against OpenCV's LM alone from the same prior | RefineLM ÷ JointPrior = %s | — |" % fmt_r(x))
x = ratio(r13, p13)
targets.append("| Robust/13 at most 3x PaperLinear/13 | Robust ÷ PaperLinear = %s | %s |" % (fmt_r(x), verdict(None if x is None else x <= 3)))
x = ratio(step, det1)
targets.append("| LandingController::step (13 tags by Joint) at most 1 %% of a full-frame detection (decimate 1) | step ÷ detection = %s %% | %s |" % (
    fmt_r(100 * x) if x is not None else "—", verdict(None if x is None else x <= 0.01)))
x = ratio((step or 0) + (push or 0), det1) if (step and push) else None
targets.append("| the same with the frame's push_tags (the fusion) counted in | (push_tags + step) ÷ detection = %s %% | %s |" % (
    fmt_r(100 * x) if x is not None else "—", verdict(None if x is None else x <= 0.01)))

header = []
header.append("Generated by `bench/run.sh` on %s: %d CPUs at %s MHz, load average %s, Google Benchmark library build: %s. " % (
    ctx.get("date", "?"), ctx.get("num_cpus", 0), ctx.get("mhz_per_cpu", "?"),
    " ".join("%.2f" % v for v in ctx.get("load_avg", [])), ctx.get("library_build_type", "?")))
header.append("Median of %s repetitions; CPU time, except the rows marked manual: the median of the individual calls' steady_clock times (the call alone). " % reps)
if peak:
    header.append("Peak used for every bound: %.2f flops/ns, measured by `Peak_ScalarMulAdd` (16 independent scalar double multiply-add chains)." % peak)
block = "\n".join(["<!-- bench-table:begin -->", "".join(header), "", *lines, "",
                   "| target (issue 8, section 2) | measured | verdict |", "|---|---|---|", *targets,
                   "<!-- bench-table:end -->"])

text = open(readme_path).read()
new, n = re.subn(r"<!-- bench-table:begin -->.*?<!-- bench-table:end -->", lambda m: block, text, flags=re.S)
if n == 0:
    new = text.rstrip("\n") + "\n\n" + block + "\n"
open(readme_path, "w").write(new)
print(block)
PY
