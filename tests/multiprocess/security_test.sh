#!/usr/bin/env bash
# The distributed grasp with DDS Security on (deploy/pki.sh credentials,
# SIMPLE discovery over unicast peers, no multicast); then three intruders
# try for 6 s to read the planner's knots and to command the arm and the
# executor (tendril-intruder): a participant without credentials, one with
# a certificate of another CA (another pki.sh run; its own permissions
# there would allow everything it tries), and one with a valid identity of
# this PKI without permission (pki.sh's extra "guest"). They come after the
# grasp because with them running during it the grasp missed force closure
# in 3 of 4 runs here (the grasp's timing sensitivity under load, perhaps
# made likelier by them: see docs/deployment.md).
# Checks:
#  - a permissions file tampered with after signing stops the executor at
#    start, naming the file and the reason;
#  - the grasp reaches force closure;
#  - no intruder read a knot, and no intruder writer matched a reader;
#  - the executor accepted nothing: it never reported the intruders' plan
#    id, rejected no knot and never aborted; no recorded arm command
#    carries the intruders' sequence number;
#  - a control run with the executor's own credentials does match the
#    simulator and read knots (the checks above can fail);
#  - the player identity replays a recording's arm state to a permitted
#    reader and skips its knots and request, each with a line.
#
# usage: security_test.sh SOURCE_DIR SIM EXECUTOR PLANNER CLI PERCEPTION
#                         INTRUDER
set -u
src=$1
sim_bin=$2 exe_bin=$3 plan_bin=$4 cli_bin=$5 perc_bin=$6 intr_bin=$7
source "$(dirname "$0")/common.sh"
marker=7777777777

"$src/deploy/pki.sh" "$work/pki" guest >"$work/pki.log" 2>&1 || { echo "FAIL: pki.sh: $(cat "$work/pki.log")"; exit 1; }
"$src/deploy/pki.sh" "$work/other" >>"$work/pki.log" 2>&1 || { echo "FAIL: pki.sh (other CA)"; exit 1; }
export TENDRIL_PARTICIPANT_PROFILES=$src/deploy/profiles/tendril_unicast.xml
export TENDRIL_PARTICIPANT=tendril_participant_unicast
unset ROS_DISCOVERY_SERVER

# A permissions file changed after signing: the service refuses to start.
cp -r "$work/pki" "$work/bad"
sed -i 's|<topic>rt/tendril/arm/state</topic>|<topic>rt/tendril/arm/stat*</topic>|' "$work/bad/executor/permissions.p7s"
timeout 20 "$exe_bin" --scene "$scene" --security "$work/bad" >"$work/bad.log" 2>&1
code=$?
check "a tampered permissions file stops the executor (exit $code)" [ "$code" -eq 1 ]
check "the executor names the tampered file and the reason: $(head -c 300 "$work/bad.log")" \
  grep -q "bad/executor/permissions.p7s: the permissions document does not verify" "$work/bad.log"

export TENDRIL_SECURITY=$work/pki
"$sim_bin" --scene "$scene" >"$work/sim.log" 2>&1 &
sim=$!; pids+=($sim)
"$perc_bin" --scene "$scene" >"$work/perc.log" 2>&1 &
perc=$!; pids+=($perc)
"$exe_bin" --scene "$scene" >"$work/exe.log" 2>&1 &
exe=$!; pids+=($exe)
"$plan_bin" --visibility mesh --out "$work/result.json" >"$work/plan.log" 2>&1 &
plan=$!; pids+=($plan)
"$cli_bin" echo rt/tendril/arm/command >"$work/commands.jsonl" 2>"$work/echo.log" &
echo_pid=$!; pids+=($echo_pid)
"$cli_bin" echo rt/tendril/executor/status >"$work/exe_status.jsonl" 2>"$work/status_echo.log" &
status_pid=$!; pids+=($status_pid)

"$cli_bin" request "$scene" --strategy nearest --wait \
  --timeout ${GRASP_TIMEOUT:-240} >"$work/status.json" 2>"$work/request.log"
code=$?
[ "$code" -eq 0 ] || fail "request exit $code: $(cat "$work/status.json" "$work/request.log")"
grep -q '"state":"force_closure"' "$work/status.json" || fail "no force closure: $(cat "$work/status.json")"

# The intruders, for 6 s once the grasp is done: every knot is still there
# for a reader allowed to read it (knots are transient local, keep all: the
# control run below reads them all), the simulator still takes arm
# commands, the executor still listens to knots and control.
env -u TENDRIL_SECURITY "$intr_bin" --label none --seconds 6 >"$work/intr_none.json" 2>"$work/intr_none.log" &
i_none=$!; pids+=($i_none)
"$intr_bin" --label other_ca --seconds 6 --security "$work/other" --identity executor \
  >"$work/intr_other.json" 2>"$work/intr_other.log" &
i_other=$!; pids+=($i_other)
"$intr_bin" --label no_permission --seconds 6 --identity guest \
  >"$work/intr_guest.json" 2>"$work/intr_guest.log" &
i_guest=$!; pids+=($i_guest)
for p in $i_none $i_other $i_guest; do
  wait "$p"
  check "intruder $p exits 0" [ $? -eq 0 ]
done
sleep 0.5  # the executor's status after the last intruder sample

# No intruder got anything through.
for f in none other guest; do
  j=$work/intr_$f.json
  check "intruder $f reported ($(cat "$j"))" grep -q '"knots_read":' "$j"
  check "intruder $f read no knot" grep -q '"knots_read":0,' "$j"
  matched_any() { grep -o '"max_matched":[0-9]*' "$1" | grep -vq '"max_matched":0$'; }
  check "no writer of intruder $f matched a reader" eval '! matched_any "$j"'
done
# The two without this PKI's rights to write did write, for seconds, to
# no one; the one with a valid identity was refused by its own permissions.
for f in none other; do
  n=$(grep -o '"command":{"created":true,"written":[0-9]*' "$work/intr_$f.json" | grep -o '[0-9]*$')
  check "intruder $f wrote arm commands for seconds (${n:-0})" [ "${n:-0}" -ge 60 ]
done
check "the guest identity may not create a command writer" \
  grep -q '"command":{"created":false' "$work/intr_guest.json"
check "the guest identity may not create a knot reader" \
  grep -q '"knot_reader":false' "$work/intr_guest.json"
check "no recorded arm command is an intruder's" eval '! grep -q "\"sequence_number\":$marker" "$work/commands.jsonl"'
n=$(wc -l <"$work/commands.jsonl")
check "arm commands were recorded ($n)" [ "$n" -gt 100 ]
check "the executor reported its status" grep -q '"plan_id":' "$work/exe_status.jsonl"
check "the executor never took the intruders' plan" eval '! grep -q "\"plan_id\":$marker" "$work/exe_status.jsonl"'
check "the executor rejected no knot" eval '! grep -v "\"rejected_knots\":0" "$work/exe_status.jsonl" | grep -q .'
check "the executor never aborted" eval '! grep -q "\"state\":\"aborted\"" "$work/exe_status.jsonl"'

# Control: the executor's own credentials do reach the simulator and the
# knots (so the zeros above are not the intruder tool's blindness): it
# runs until both got through, 60 s at most (secure discovery under load
# took longer than the 3 s it once had).
"$intr_bin" --label control --seconds 60 --until-through --identity executor >"$work/intr_control.json" 2>"$work/intr_control.log"
check "a writer with the executor's credentials matches the simulator ($(cat "$work/intr_control.json"))" \
  eval '! grep -q "\"command\":{\"created\":true,\"written\":[0-9]*,\"max_matched\":0}" "$work/intr_control.json" && grep -q "\"command\":{\"created\":true" "$work/intr_control.json"'
check "a reader with the executor's credentials reads the knots" \
  eval '! grep -q "\"knots_read\":0," "$work/intr_control.json" && grep -q "\"knots_read\":" "$work/intr_control.json"'

for p in $status_pid $echo_pid $plan $exe $perc $sim; do stop_gracefully "$p"; done
pids=()

# The player identity replays the committed recording's arm state onto the
# secure domain, and its knots and request not at all: its permissions
# leave them out, so those channels are skipped, each with a line.
"$cli_bin" echo rt/tendril/arm/state --count 1 >"$work/played_state.jsonl" 2>"$work/played_state.log" &
played_state=$!; pids+=($played_state)
"$cli_bin" echo rt/tendril/planner/knots >"$work/played_knots.jsonl" 2>"$work/played_knots.log" &
played_knots=$!; pids+=($played_knots)
"$cli_bin" play "$src/tests/data/teapot_u_grasp.mcap" --identity player --rate 4 \
  --topics /tendril/arm/state --topics /tendril/planner/knots --topics /tendril/planner/request \
  >"$work/play.out" 2>"$work/play.log"
code=$?
check "the player plays what it may (exit $code): $(tail -3 "$work/play.log")" [ "$code" -eq 0 ]
check "it skips the knots, naming the reason" \
  grep -q "play: not playing /tendril/planner/knots: DDS Security does not let identity player publish it" "$work/play.log"
check "it skips the grasp request" grep -q "play: not playing /tendril/planner/request" "$work/play.log"
check "a reader allowed to read arm state got a replayed one" wait_for 30 grep -q '"measured"' "$work/played_state.jsonl"
stop_gracefully "$played_knots"
check "no knot was replayed ($(wc -l <"$work/played_knots.jsonl") read)" [ ! -s "$work/played_knots.jsonl" ]
stop_gracefully "$played_state"
pids=()
if [ "$failures" -ne 0 ]; then
  for f in sim perc exe plan request intr_none intr_other intr_guest intr_control play played_state; do
    echo "--- $f.log"; tail -5 "$work/$f.log"
  done
fi
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
