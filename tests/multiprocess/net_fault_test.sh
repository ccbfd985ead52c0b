#!/usr/bin/env bash
# Network faults on the three computers of deploy/hosts.sh (network
# namespaces, nftables rules in the receiving namespace's input hook; see
# deploy/hosts_faults.sh), one fault per run:
#   loss       10 % of the UDP packets reaching the planner computer dropped
#              at random for the whole secure grasp: force closure, and the
#              executor receives every knot of the plan, in order
#   partition  the planner computer cut off for 2 s, 40 knots into the
#              secure grasp: the executor holds its last knot (never aborts)
#              and moves on once the partition ends;
#              force closure; every knot, in order
#   ds-restart both discovery servers killed (SIGKILL) and restarted 40
#              knots into a --discovery-server grasp: the matched services
#              carry on (knots and statuses keep flowing, every knot in
#              order, the grasp runs to a result) and a tendril-cli started
#              after the restart receives an arm state
# Every run must leave no namespace, service or discovery server behind.
# The measured figures (drops, hold time, resume delay, late join time)
# are printed. Needs root, network namespaces and nft (skipped, exit 77,
# without them).
#
# usage: net_fault_test.sh SOURCE_DIR BUILD_DIR loss|partition|ds-restart
set -u
src=$1 build=$2 mode=$3
needs_root="network faults need root (network namespaces, nftables)"
source "$src/tests/multiprocess/netns_common.sh"
case "$mode" in
  loss | partition)
    command -v nft >/dev/null || skip "nft is missing (Debian package nftables)"
    ip netns exec "$probe" nft add table inet tendril_probe 2>/dev/null ||
      skip "nftables does not work in a network namespace here (nft add table failed)" ;;
  ds-restart)
    command -v fast-discovery-server >/dev/null ||
      skip "fast-discovery-server missing (Debian package fastdds-tools)" ;;
  *) ip netns delete "$probe"; echo "usage: $0 SOURCE_DIR BUILD_DIR loss|partition|ds-restart"; exit 2 ;;
esac
ip netns delete "$probe"
command -v python3 >/dev/null || skip "python3 is missing (it reads the recorded statuses)"
ns_before=$(namespaces) programs_before=$(programs) servers_before=$(servers)

out=$work/out
case "$mode" in
  loss) args=(--fault loss10) ;;
  partition) args=(--fault partition2) ;;
  ds-restart) args=(--discovery-server --fault ds-restart) ;;
esac
start=$SECONDS
# timeout sends SIGTERM, on which hosts.sh removes what it made.
TENDRIL_BUILD_DIR=$build TENDRIL_OUT=$out timeout 170 "$src/deploy/hosts.sh" "${args[@]}" \
  >"$work/hosts.log" 2>&1
code=$?
echo "hosts.sh ${args[*]}: exit $code after $((SECONDS - start)) s"
grep '^   fault: ' "$work/hosts.log"
check "no namespace is left ($(namespaces) vs $ns_before)" [ "$(namespaces)" -eq "$ns_before" ]
check "no service is left" [ "$(programs)" -eq "$programs_before" ]
check "no discovery server is left" [ "$(servers)" -eq "$servers_before" ]
if [ "$mode" = ds-restart ]; then
  # Force closure is not required through the discovery servers: that mode
  # misses it often on this machine, with or without a fault
  # (docs/deployment.md).
  check "the grasp ran to a result (exit $code): $(tail -3 "$work/hosts.log")" \
    [ "$code" -eq 0 -o "$code" -eq 1 ]
else
  check "force closure despite the fault (exit $code): $(tail -3 "$work/hosts.log")" [ "$code" -eq 0 ]
fi

# Every knot of the plan reached the executor, in order: its own count
# (logged when it stops) against the planner's final status (knots after C0,
# so indices 0 to N).
knots=$(sed -n 's/.*"knots":\([0-9]*\).*/\1/p' "$out/teapot_u-hosts-status.json" | tail -1)
summary=$(grep 'knots received for plan' "$out/hosts-executor.log" | tail -1)
echo "planner: ${knots:-?} knots after C0; executor: ${summary#tendril-executor: }"
check "the executor received all $((${knots:--2} + 1)) knots, indices 0 to ${knots:-?}, none out of sequence" \
  grep -q ": $((${knots:--2} + 1)), indices 0 to ${knots:-x}, 0 out of sequence\$" <<<"$summary"
logged_in_sequence() {
  ! grep -v 'knots received' "$out/hosts-executor.log" | grep -q 'out of sequence$'
}
check "the executor logged no knot out of sequence" logged_in_sequence
check "the executor rejected no knot" eval '! grep -q rejected "$out/hosts-executor.log"'

# What happened around the fault, from the recorded statuses (stamped with
# the wall clock, as the fault log is).
python3 - "$mode" "$out" >"$work/analysis.txt" 2>&1 <<'EOF'
import json, sys
mode, out = sys.argv[1], sys.argv[2]
events = {}
for line in open(out + "/hosts-faults.log"):
    t, e, *rest = line.split()
    events[e] = (float(t), " ".join(rest))
def statuses(name):
    rows = []
    for line in open(out + "/" + name):
        try:
            j = json.loads(line)
        except ValueError:
            continue
        s = j["header"]["stamp"]
        rows.append((s["sec"] + s["nanosec"] * 1e-9, j))
    return rows
exe = statuses("hosts-executor-status.jsonl")
plan = statuses("hosts-planner-status.jsonl")
def ok(name, cond, detail=""):
    print(("PASS " if cond else "FAIL ") + name + (": " + detail if detail else ""))
if mode == "loss":
    dropped = int(events["loss_counted"][1].split()[-1]) if "loss_counted" in events else 0
    ok("the loss rule dropped packets at the planner computer", dropped > 0, f"{dropped} UDP packets")
elif mode == "partition":
    on, off = events["partition_on"][0], events["partition_off"][0]
    print(f"FIGURE partition lasted {off - on:.2f} s ({events['partition_off'][1]})")
    ok("the partition dropped packets", "planner 0," not in events["partition_off"][1])
    bad = [j["state"] for t, j in exe if t >= on and j["state"] == "aborted"]
    ok("the executor did not abort after the partition began", not bad, str(bad[:3]))
    # Arm state going stale is not the partition's doing (the simulator and
    # the executor share the arm computer): a loaded machine can delay the
    # 200 Hz state past the executor's 50 ms; it is counted, not failed.
    stale = sum(1 for t, j in exe if t >= on and j["state"] == "stale_state")
    print(f"FIGURE {stale} executor statuses said stale_state after the partition began")
    during = [(t, j) for t, j in exe if on + 0.5 <= t <= off]
    ok("statuses kept coming from the executor during the partition", len(during) > 5, f"{len(during)}")
    # It may still be on its way to the last knot it got when the
    # partition begins; then it holds there.
    held = {j["knot_index"] for t, j in during}
    ok("the executor stayed at one knot and held it while the planner was cut off",
       during != [] and all(j["state"] in ("moving", "holding", "stale_state") for t, j in during)
       and during[-1][1]["state"] in ("holding", "stale_state") and len(held) == 1,
       f"states {[j['state'] for t, j in during][-3:]}, knots {sorted(held)}")
    k = max(held) if held else -1
    # Hold: from the first status holding that knot to the first moving on.
    t_hold = min((t for t, j in exe if j["state"] == "holding" and j["knot_index"] == k), default=None)
    t_move = min((t for t, j in exe if t > off and j["state"] == "moving" and j["knot_index"] > k), default=None)
    ok("the executor moved on to a later knot within 60 s of the partition's end",
       t_move is not None and t_move - off < 60)
    if t_hold is not None and t_move is not None:
        print(f"FIGURE the executor held knot {k} for {t_move - t_hold:.2f} s "
              f"(from {t_hold - on:+.2f} s to {t_move - on:+.2f} s of the partition's start), "
              f"moving again {t_move - off:.2f} s after the rules were removed")
    late = [j["metrics"]["knots"] for t, j in plan if on < t < off]
    print(f"FIGURE the planner published {len(late)} statuses during the partition"
          + (f" (knots {min(late)}-{max(late)})" if late else ""))
elif mode == "ds-restart":
    kill, back = events["ds_killed"][0], events["ds_restarted"][0]
    ok("the servers were killed and started again", "ds_restarted" in events)
    at_kill = max((j["knot_index"] for t, j in exe if t <= kill), default=0)
    after = [j["knot_index"] for t, j in exe if t > kill]
    ok("the executor kept taking knots after the servers died (existing matches)",
       after != [] and max(after) >= at_kill + 10, f"knot {at_kill} at the kill, {max(after, default=-1)} later")
    later = [j["metrics"]["knots"] for t, j in plan if t > kill]
    ok("the planner's statuses kept coming after the servers died", len(later) > 10, f"{len(later)}")
    ok("a cli started after the restart received an arm state", "late_joined" in events)
    if "late_joined" in events:
        print(f"FIGURE the late cli got its first arm state {events['late_joined'][0] - back:.2f} s "
              f"after the servers restarted")
EOF
check "the statuses could be read: $(tail -2 "$work/analysis.txt")" \
  grep -q '^\(PASS\|FAIL\)' "$work/analysis.txt"
grep '^FIGURE' "$work/analysis.txt" | sed 's/^FIGURE /measured: /'
while read -r verdict what; do
  check "$what" [ "$verdict" = PASS ]
done < <(grep '^\(PASS\|FAIL\)' "$work/analysis.txt")
if [ "$failures" -ne 0 ]; then
  grep -v '^\(PASS\|FIGURE\)' "$work/analysis.txt"
  for f in "$out"/hosts-*.log; do echo "--- $f"; tail -n 3 "$f"; done
fi
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
