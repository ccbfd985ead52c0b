#!/usr/bin/env bash
# Cyclone DDS interop: tendril-sim, tendril-executor and tendril-planner (Fast
# DDS, --local) run one grasp of teapot_u while cyclone_listener (Cyclone DDS,
# loopback only, see cyclonedds_loopback.xml) and tendril-cli echo (Fast DDS)
# both subscribe to the knots. Checks: the listener exits 0 with the plan id
# and final state that tendril-cli request reports, every knot of the plan
# (C0 included) in order, and the same plan id, index, moved section,
# section and contact counts and path length of every knot as the Fast DDS
# subscriber; every service exits 0 on SIGINT.
# Then, with the services gone, cyclone_garbage_writer publishes malformed
# knots and statuses: the listener must drop them all and not crash.
#
# usage: cyclone_interop_test.sh SOURCE_DIR SIM EXECUTOR PLANNER CLI LISTENER
#                                GARBAGE_WRITER
set -u
src=$1
sim_bin=$2 exe_bin=$3 plan_bin=$4 cli_bin=$5 listener_bin=$6 garbage_bin=$7
source "$src/tests/multiprocess/common.sh"
export CYCLONEDDS_URI=file://$src/tests/interop/cyclonedds_loopback.xml
plan_id=$((1000 + RANDOM))  # Not the planner's idle status id (0).

"$sim_bin" --scene "$scene" --local >"$work/sim.log" 2>&1 &
sim=$!; pids+=($sim)
"$exe_bin" --scene "$scene" --local >"$work/exe.log" 2>&1 &
exe=$!; pids+=($exe)
# Every vertex visible: this test is about DDS, not perception, so it needs
# no tendril-perception (the planner would pause without its mesh).
"$plan_bin" --local --visibility all --out "$work/result.json" \
  >"$work/plan.log" 2>&1 &
plan=$!; pids+=($plan)
"$listener_bin" --domain "$TENDRIL_DOMAIN_ID" --plan-id "$plan_id" \
  --min-knots 2 --timeout 120 >"$work/cyclone.txt" 2>"$work/cyclone.log" &
listener=$!; pids+=($listener)
"$cli_bin" echo rt/tendril/planner/knots --local >"$work/knots.jsonl" \
  2>"$work/echo.log" &
echo_pid=$!; pids+=($echo_pid)

"$cli_bin" request "$scene" --local --strategy nearest --plan-id "$plan_id" \
  --wait --timeout 100 >"$work/status.json" 2>"$work/request.log"
code=$?
check "request exits 0 (force closure) [$code: $(cat "$work/request.log")]" \
  [ "$code" -eq 0 ]

# The listener ends by itself once it has the final status; it had the same
# discovery time as tendril-cli, so 30 s more is generous.
for _ in $(seq 300); do kill -0 "$listener" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$listener" 2>/dev/null; then kill -9 "$listener"; fi
wait "$listener"
lcode=$?
check "cyclone_listener exits 0 [$lcode: $(tail -3 "$work/cyclone.log")]" \
  [ "$lcode" -eq 0 ]

# What the Fast DDS side reports (tendril-cli's JSON) ...
fast_state=$(grep -o '"state":"[a-z_]*"' "$work/status.json" | cut -d'"' -f4)
fast_plan=$(grep -o '"plan_id":[0-9]*' "$work/status.json" | cut -d: -f2)
fast_knots=$(grep -o '"knots":[0-9]*' "$work/status.json" | cut -d: -f2)
# ... and what Cyclone received.
result=$(grep '^result ' "$work/cyclone.txt")
field() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" <<<"$result"; }
check "Fast DDS reports plan $plan_id [${fast_plan:-none}]" \
  [ "${fast_plan:-}" = "$plan_id" ]
check "Cyclone final status of plan $plan_id [$(field plan_id)]" \
  [ "$(field plan_id)" = "$plan_id" ]
check "Cyclone final state = Fast DDS's ${fast_state:-none} [$(field state)]" \
  [ "$(field state)" = "${fast_state:-<none>}" ]
# Status metrics count knots after C0; knots run from index 0 (C0).
check "Cyclone got all $((${fast_knots:--2} + 1)) knots [$(field knots)]" \
  [ "$(field knots)" = "$((${fast_knots:--2} + 1))" ]
check "Cyclone knots in order [$(field out_of_order) out of order]" \
  [ "$(field out_of_order)" = "0" ]

sleep 0.5
for p in $echo_pid $plan $exe $sim; do stop_gracefully "$p"; done
pids=()
# Same knots, field by field, through both DDS implementations: plan id,
# index, moved section, section and contact counts, path length so far.
awk -v plan="$plan_id" '$1 == "knot" {
  for (i = 2; i <= NF; ++i) { split($i, kv, "="); f[kv[1]] = kv[2] }
  if (f["plan_id"] == plan)
    printf "%s %s %s %d %d %.9g\n", f["plan_id"], f["index"],
           f["moved_section"], f["sections"], f["contacts"], f["path_length_m"]
}' "$work/cyclone.txt" >"$work/cyclone_knots.txt"
awk -v plan="$plan_id" '
function val(key, t) {  # A scalar of the JSON line; keys are unique there.
  t = $0
  if (!sub(".*\"" key "\":", "", t)) return "?"
  sub(/[,}].*/, "", t)
  return t
}
{
  line = $0
  sections = gsub(/"curvature":/, "&", line)
  contacts = gsub(/"section":/, "&", line)
  if (val("plan_id") == plan)
    printf "%s %s %s %d %d %.9g\n", val("plan_id"), val("index"),
           val("moved_section"), sections, contacts, val("path_length_m")
}' "$work/knots.jsonl" >"$work/fast_knots.txt"
same_knots() {
  [ -s "$work/cyclone_knots.txt" ] &&
    cmp -s "$work/cyclone_knots.txt" "$work/fast_knots.txt"
}
check "Cyclone and Fast DDS subscribers saw the same knots" same_knots

# Malformed samples under the real topic and type names (the Fast DDS
# services are stopped, so only the listener sees them): Cyclone's
# deserializer must drop each one; the listener times out (exit 1), having
# matched the bad writers, accepted nothing and not crashed.
# On a loaded machine discovery can outlast one listener's 4 s, so listen
# again (each run must survive, time out and accept nothing) until a run
# has matched both bad writers, or 90 s pass.
"$garbage_bin" --domain "$TENDRIL_DOMAIN_ID" --seconds 150 >"$work/garbage.log" 2>&1 &
garbage=$!; pids+=($garbage)
deadline=$((SECONDS + 90))
round=0 survived=1
: >"$work/garbage_listener.txt"
while :; do
  round=$((round + 1))
  "$listener_bin" --domain "$TENDRIL_DOMAIN_ID" --timeout 4 \
    >>"$work/garbage_listener.txt" 2>"$work/garbage_listener.log"
  gcode=$?
  [ "$gcode" -eq 1 ] || survived=0
  grep -q "matched writers: knots 2, status 2" "$work/garbage_listener.log" &&
    break
  [ "$SECONDS" -lt "$deadline" ] || break
done
check "listener survives malformed samples, times out [$round runs, last exit $gcode]" \
  [ "$survived" -eq 1 ]
check "listener accepted no malformed sample [$(head -c 200 "$work/garbage_listener.txt")]" \
  [ ! -s "$work/garbage_listener.txt" ]
check "the malformed samples' writers matched [$(tail -1 "$work/garbage_listener.log")]" \
  grep -q "matched writers: knots 2, status 2" "$work/garbage_listener.log"
kill "$garbage" 2>/dev/null
wait "$garbage"
pids=()

if [ "$failures" -ne 0 ]; then
  for f in sim exe plan request cyclone echo garbage garbage_listener; do
    echo "--- $f.log"; tail -5 "$work/$f.log"
  done
  echo "--- cyclone.txt"; tail -5 "$work/cyclone.txt"
  echo "--- knots: cyclone $(wc -l <"$work/cyclone_knots.txt"), fast dds $(wc -l <"$work/fast_knots.txt")"
fi
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
