#!/usr/bin/env bash
# Over-bus equivalence (issue: CAN): >= 2,000 paper-grid cases, all three models,
# through the codec, loopback and socketcan transports (fsmh-ecu as its own
# process on vcan0); per-case rows of cases.csv and the full traces of 20 cases
# must be byte-identical across the three. Samples of the reference models, the
# cut-out, the car-following and the occupied cut-in (up to 3 vehicles: the
# object list on the wire) must be too.
# Usage: equivalence.sh FSMH_SIM FSMH_ECU WITH_VCAN WORK_DIR [FSMH_REPLAY] [EVERY]
set -u
sim=$1; ecu=$2; with_vcan=$3; work=$4; every=${6:-37}
py=/usr/bin/python3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
t0=$(date +%s)

# 1. The case list: every 37th case of the seeded paper grid (2,044 cases), in two halves.
"$sim" sweep --grid paper --every "$every" --models fsm --out "$work/sel" --quiet >/dev/null || fail "selection sweep"
"$py" - "$work" <<'PY' || exit 1
import csv, sys
w = sys.argv[1]
rows = list(csv.DictReader(open(w + "/sel/cases.csv")))
cols = ["ego_kmh", "cutin_kmh", "long_dist", "lat_vel"]
half = (len(rows) + 1) // 2
for name, part in (("A", rows[:half]), ("B", rows[half:])):
    with open(f"{w}/cases_{name}.csv", "w") as f:
        f.write(",".join(cols) + "\n")
        for r in part:
            f.write(",".join(r[c] for c in cols) + "\n")
print("selected", len(rows), "cases")
PY
n_cases=$(($(wc -l <"$work/sel/cases.csv") - 1))
[ "$n_cases" -ge 2000 ] || fail "only $n_cases cases selected"

# The sample of the other models and scenarios (issue 9): the regulation's reference models on every
# 7th selected cut-in case (half A's UML), and all six models on a few cut-out and car-following
# cases (half B's), each against an fsmh-ecu started with that scenario's risk rule (--scenario);
# the occupied cut-in (issue 10: the object list multiplexed on the wire) on every 2000th case of its
# grid (49 cases) with the three fuzzy models (half B's).
awk 'NR == 1 || NR % 7 == 2' "$work/cases_A.csv" >"$work/sample_cut-in.csv"
"$sim" sweep --scenario cut-out --grid jrc --every 97 --models fsm --out "$work/sel_co" --quiet >/dev/null \
  || fail "cut-out selection"
"$sim" sweep --scenario car-following --grid jrc --every 19 --models fsm --out "$work/sel_cf" --quiet >/dev/null \
  || fail "car-following selection"
cut -d, -f2-4 "$work/sel_co/cases.csv" >"$work/sample_cut-out.csv"
cut -d, -f2-3 "$work/sel_cf/cases.csv" >"$work/sample_car-following.csv"
head -1 "$work/sample_cut-out.csv" | grep -q '^velocity,front_distance,lateral_velocities$' || fail "cut-out columns"
head -1 "$work/sample_car-following.csv" | grep -q '^max_deceleration,velocity$' || fail "car-following columns"
sample_args() {  # scenario -> fsmh-sim sweep arguments of its sample
  case $1 in
    cut-in) echo "--cases $work/sample_cut-in.csv --models cc-driver,rss,reg157" ;;
    cut-in-occupied) echo "--scenario cut-in-occupied --grid occupied --every 2000 --models fsm,fsm-lc,fsm-h" ;;
    *) echo "--scenario $1 --cases $work/sample_$1.csv --models all" ;;
  esac
}
samples_all="cut-in cut-out car-following cut-in-occupied"

# 2. codec and loopback in this process.
for t in codec loopback; do
  for h in A B; do
    "$sim" sweep --cases "$work/cases_$h.csv" --transport "$t" --fast-forward --out "$work/${t}_$h" --quiet \
      >/dev/null || fail "$t sweep $h"
  done
  for sc in $samples_all; do
    # shellcheck disable=SC2046
    "$sim" sweep $(sample_args "$sc") --transport "$t" --fast-forward --out "$work/${t}_sample_$sc" --quiet \
      >/dev/null || fail "$t sample $sc"
  done
done

# 3. socketcan: one User-Mode Linux per half, side by side (one ECU each, on its own vcan0).
for h in A B; do
  if [ "$h" = A ]; then samples="cut-in"; else samples="cut-out car-following cut-in-occupied"; fi
  cat >"$work/run_$h.sh" <<RUN
#!/bin/sh
samples="$samples"
sample_args() {
  case \$1 in
    cut-in) echo "--cases $work/sample_cut-in.csv --models cc-driver,rss,reg157" ;;
    cut-in-occupied) echo "--scenario cut-in-occupied --grid occupied --every 2000 --models fsm,fsm-lc,fsm-h" ;;
    *) echo "--scenario \$1 --cases $work/sample_\$1.csv --models all" ;;
  esac
}
"$ecu" --bus vcan0 --lockstep --idle-exit-s 20 2>"$work/ecu_$h.log" &
e=\$!
sleep 1   # let the ECU open its socket: frames sent before that are lost
"$sim" sweep --cases "$work/cases_$h.csv" --transport socketcan --bus vcan0 --fast-forward --out "$work/socketcan_$h" --quiet >/dev/null 2>"$work/sim_$h.log"
rc=\$?
kill \$e 2>/dev/null; wait \$e
[ \$rc -eq 0 ] || exit \$rc
for sc in \$samples; do
  "$ecu" --bus vcan0 --lockstep --scenario \$sc --idle-exit-s 20 2>"$work/ecu_sample_\$sc.log" &
  e=\$!
  sleep 1
  "$sim" sweep \$(sample_args \$sc) --transport socketcan --bus vcan0 --fast-forward --out "$work/socketcan_sample_\$sc" --quiet >/dev/null 2>"$work/sim_sample_\$sc.log"
  rc=\$?
  kill \$e 2>/dev/null; wait \$e
  [ \$rc -eq 0 ] || exit \$rc
done
exit 0
RUN
  chmod +x "$work/run_$h.sh"
done
"$with_vcan" "$work/run_A.sh" >"$work/uml_A.out" 2>&1 &
pa=$!
"$with_vcan" "$work/run_B.sh" >"$work/uml_B.out" 2>&1 &
pb=$!
wait $pa; ra=$?
wait $pb; rb=$?
for r in $ra $rb; do
  if [ "$r" -eq 77 ]; then cat "$work/uml_A.out"; echo "SKIP: no vcan available"; exit 77; fi
done
[ "$ra" -eq 0 ] || { cat "$work/uml_A.out" "$work/sim_A.log" "$work/ecu_A.log" 2>/dev/null; fail "socketcan half A (rc $ra)"; }
[ "$rb" -eq 0 ] || { cat "$work/uml_B.out" "$work/sim_B.log" "$work/ecu_B.log" 2>/dev/null; fail "socketcan half B (rc $rb)"; }
t_sc=$(date +%s)

# 4. Byte-identical per-case rows.
for h in A B; do
  cmp "$work/codec_$h/cases.csv" "$work/loopback_$h/cases.csv" || fail "codec and loopback differ ($h)"
  cmp "$work/codec_$h/cases.csv" "$work/socketcan_$h/cases.csv" || fail "codec and socketcan differ ($h)"
done
for sc in $samples_all; do
  cmp "$work/codec_sample_$sc/cases.csv" "$work/loopback_sample_$sc/cases.csv" || fail "sample $sc: codec and loopback differ"
  cmp "$work/codec_sample_$sc/cases.csv" "$work/socketcan_sample_$sc/cases.csv" || fail "sample $sc: codec and socketcan differ"
done
"$py" - "$work" <<'PY' || exit 1
import csv, sys, collections
w = sys.argv[1]
parts = []
for sc, models in (("cut-in", {"cc-driver", "rss", "reg157"}),
                   ("cut-out", {"fsm", "fsm-lc", "fsm-h", "cc-driver", "rss", "reg157"}),
                   ("car-following", {"fsm", "fsm-lc", "fsm-h", "cc-driver", "rss", "reg157"}),
                   ("cut-in-occupied", {"fsm", "fsm-lc", "fsm-h"})):
    rows = list(csv.DictReader(open("%s/socketcan_sample_%s/cases.csv" % (w, sc))))
    c = collections.Counter(r["model"] for r in rows)
    assert set(c) == models, (sc, c)
    crashes = sum(r["crash"] == "True" for r in rows)
    extra = ""
    if sc == "cut-in-occupied":
        # The sample must carry more than one object: cases with occupied adjacent lanes.
        occupied = sum(r["occupied_lanes"] != "0" for r in rows)
        assert occupied >= len(rows) // 2, (sc, occupied, len(rows))
        extra = ", %d with occupants" % occupied
    parts.append("%s %d rows (%d crashes%s)" % (sc, len(rows), crashes, extra))
print("sample of the other models and scenarios identical across codec, loopback, socketcan:", "; ".join(parts))
PY
"$py" - "$work" <<'PY' || exit 1
import csv, sys, collections
w = sys.argv[1]
rows = []
for h in "AB":
    rows += list(csv.DictReader(open(f"{w}/socketcan_{h}/cases.csv")))
c = collections.Counter()
for r in rows:
    c[(r["model"], "cases")] += 1
    c[(r["model"], "crash")] += r["crash"] == "True"
    c[(r["model"], "steered")] += r["steered"] == "True"
for m in ("fsm", "fsm-lc", "fsm-h"):
    assert c[(m, "cases")] >= 2000, m
    assert c[(m, "crash")] > 0, m
    if m != "fsm":
        assert c[(m, "steered")] > 0, m
print("equivalence: %d rows identical across codec, loopback, socketcan;" % len(rows),
      ", ".join("%s %d crashes%s" % (m, c[(m, "crash")], "" if m == "fsm" else ", %d steered" % c[(m, "steered")])
                for m in ("fsm", "fsm-lc", "fsm-h")))
# 20 cases for the trace comparison: crashes and evasive cases of each model, then others.
picked = []
for m in ("fsm", "fsm-lc", "fsm-h"):
    mr = [r for r in rows if r["model"] == m]
    picked += [r for r in mr if r["crash"] == "True"][:4]
    picked += [r for r in mr if r["steered"] == "True" and r["crash"] == "False"][:2]
    picked += [r for r in mr if r["crash"] == "False" and r["steered"] != "True"][:2]
with open(w + "/trace_cases.txt", "w") as f:
    for r in picked[:21]:
        f.write(" ".join([r["ego_kmh"], r["cutin_kmh"], r["long_dist"], r["lat_vel"], r["model"]]) + "\n")
print("trace cases:", len(picked[:21]))
PY

# 5. Full traces of those cases, byte-identical across the three transports
#    (socketcan: a fresh fsmh-ecu per case, two User-Mode Linux side by side).
mkdir -p "$work/traces"
while read -r ego cut dist lat model; do
  for t in codec loopback; do
    "$sim" case --ego "$ego" --cutin "$cut" --dist "$dist" --lat "$lat" --model "$model" --transport "$t" \
      --trace "$work/traces/${t}_${model}_${ego}_${cut}_${dist}.csv" >/dev/null || fail "trace $t"
  done
done <"$work/trace_cases.txt"
# Two User-Mode Linux instances side by side, half of the cases each (as the sweeps above).
awk 'NR % 2 == 1' "$work/trace_cases.txt" >"$work/trace_cases_A.txt"
awk 'NR % 2 == 0' "$work/trace_cases.txt" >"$work/trace_cases_B.txt"
for h in A B; do
  cat >"$work/run_traces_$h.sh" <<RUN
#!/bin/sh
while read -r ego cut dist lat model; do
  "$ecu" --bus vcan0 --lockstep --idle-exit-s 5 --quiet &
  e=\$!
  # Wait until its socket is bound (its CAN_RAW filter appears; a fixed 0.5 s was too short with two
  # UML instances on a loaded host: frames sent before that are lost), at most 10 s.
  n=0
  sleep 0.1
  while ! grep -q ' raw\$' /proc/net/can/rcvlist_fil 2>/dev/null && [ \$n -lt 200 ]; do n=\$((n + 1)); sleep 0.05; done
  "$sim" case --ego "\$ego" --cutin "\$cut" --dist "\$dist" --lat "\$lat" --model "\$model" --transport socketcan \
    --bus vcan0 --trace "$work/traces/socketcan_\${model}_\${ego}_\${cut}_\${dist}.csv" >/dev/null || exit 1
  kill \$e; wait \$e
done <"$work/trace_cases_$h.txt"
RUN
  chmod +x "$work/run_traces_$h.sh"
done
"$with_vcan" "$work/run_traces_A.sh" >"$work/uml_traces_A.out" 2>&1 &
pa=$!
"$with_vcan" "$work/run_traces_B.sh" >"$work/uml_traces_B.out" 2>&1 &
pb=$!
wait $pa; ra=$?
wait $pb; rb=$?
[ "$ra" -eq 0 ] || { cat "$work/uml_traces_A.out"; fail "socketcan traces (A)"; }
[ "$rb" -eq 0 ] || { cat "$work/uml_traces_B.out"; fail "socketcan traces (B)"; }
t_tr=$(date +%s)
n=0
for f in "$work"/traces/codec_*.csv; do
  base=${f##*/codec_}
  cmp "$f" "$work/traces/loopback_$base" || fail "trace $base: codec vs loopback"
  cmp "$f" "$work/traces/socketcan_$base" || fail "trace $base: codec vs socketcan"
  n=$((n + 1))
done
[ "$n" -ge 20 ] || fail "only $n traces compared"
echo "traces: $n full traces byte-identical across codec, loopback, socketcan"
echo "timing: socketcan sweeps $((t_sc - t0)) s, traces $((t_tr - t_sc)) s (each two User-Mode Linux instances side by side), total $(($(date +%s) - t0)) s"
