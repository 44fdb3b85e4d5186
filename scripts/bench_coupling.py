"""The hub's own cost: null-physics structure and aero servers exchanging 10, 100 and 1000 nodes
per surface with the explicit serial scheme, against a DDS round trip measured by ddsperf
ping-pong in the same run, with the payload of the kinematics sample and the hub's wake-up mode
(waitset). Then an A/B of the coupling pipeline at 100 nodes, its modes alternated run by run:
by default the session-3 protocol (`old`: no command lookahead, loads relayed by the
orchestrator), session 4's default (`window1`: lookahead and direct loads, one command and one
report per step) and the default (`new`: the same with step windows, commands and reports
batched per window). Prints tables, then `RESULT name=value` lines last; the headline
`coupling_step_over_rtt_100` is the cost of a coupled step, the stepping wall time per step
(throughput), median over every default-mode run at 100 nodes (the table's and the A/B's), over
the median of ddsperf's round trip before and after the A/B.

Step cost (throughput): wall time of the stepping loop per step, from the first to the last
completed time level (column `completed` of coupling_log.csv: the latest of the servers' own
completion times, StepReport.done_at, so it does not depend on when a batched report arrived).
It is what a run of N steps costs, N times over. Step median: the median interval between
consecutive completed levels; with pipelined windows the intervals are uneven (a step waits now
and then behind a batch or a preemption), so the median is lower than the cost and is printed
for information only. Both after a warm-up tenth. `wall`
(the coupling log's column: ADVANCE n sent, or the level before complete when the command went
ahead, to level n+1 complete) is printed too; without lookahead it is the session-3 figure."""

import argparse
import csv
import os
import pathlib
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
KINEMATICS_DOUBLES = 19  # per station, hub/protocol/layout.hpp
LOADS_DOUBLES = 6
# The Cyclone DDS profile of the hub's runs and of ddsperf (--dds-profile; default: the shipped loopback one).
PROFILE = ROOT / "deploy/cyclonedds/loopback.xml"

# Coupling pipeline modes (environment of `swashplate run`, read by the orchestrator; docs/PROTOCOL.md).
PIPELINE_VARIABLES = ("SWASHPLATE_LOOKAHEAD", "SWASHPLATE_DIRECT_LOADS", "SWASHPLATE_WAKE_ON_ALL", "SWASHPLATE_WINDOW")
MODES = {
    "old": {"SWASHPLATE_LOOKAHEAD": "0", "SWASHPLATE_DIRECT_LOADS": "0"},  # session 3: relayed, no lookahead
    "relayed-lookahead": {"SWASHPLATE_DIRECT_LOADS": "0"},  # the default lookahead, loads relayed
    "relayed-lookahead1": {"SWASHPLATE_DIRECT_LOADS": "0", "SWASHPLATE_LOOKAHEAD": "1"},  # one command ahead
    "direct": {"SWASHPLATE_LOOKAHEAD": "0"},  # direct loads, no lookahead
    "direct-lookahead1": {"SWASHPLATE_LOOKAHEAD": "1"},  # direct loads, one command ahead
    "window1": {"SWASHPLATE_WINDOW": "1"},  # session 4's default: one command and one report per step
    "window4": {"SWASHPLATE_WINDOW": "4"},
    "window64": {"SWASHPLATE_WINDOW": "64"},
    "new": {},  # the defaults: direct loads, the default lookahead and step windows
    "masks-off": {"SWASHPLATE_WAKE_ON_ALL": "1"},  # the defaults without the waiters' wake masks
}


def mode_env(mode: str) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in PIPELINE_VARIABLES}
    env.update(MODES[mode])
    return env


def null_case(nodes: int, steps: int, dt: float) -> str:
    stations = " ".join(
        f'stations {{ span_start: {i} span_end: {i + 1} chord: 0.1 }}' for i in range(nodes))
    return f'''name: "bench_coupling_{nodes}"
time {{ start: 0 end: {steps * dt!r} dt: {dt!r} }}
coupling {{ scheme: SERIAL }}
participants {{ name: "structure" role: STRUCTURE model: "null" surfaces: "blade" null_physics {{ }} }}
participants {{ name: "aero" role: AERO model: "null" surfaces: "blade" null_physics {{ }} }}
surfaces {{ name: "blade" {stations} }}
'''


def run_case(binary: str, nodes: int, steps: int, domain: int, work: pathlib.Path, env=None) -> tuple:
    """Runs the null case; returns its output folder, wall seconds and the context switches of
    every process of the run (the launcher and its reaped servers: RUSAGE_CHILDREN), voluntary
    (a thread blocked and was woken: the wake-ups) and involuntary (preempted: core contention)."""
    case = work / f"null_{nodes}_{steps}.case"
    case.write_text(null_case(nodes, steps, 1e-3))
    out = work / f"out_{nodes}_{steps}"
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    subprocess.run([binary, "run", str(case), "--output", str(out), "--domain", str(domain), "-q", "--dds-profile",
                    str(PROFILE)], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    elapsed = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return out, elapsed, after.ru_nvcsw - before.ru_nvcsw, after.ru_nivcsw - before.ru_nivcsw, cpu


def hub_step_us(binary: str, nodes: int, steps: int, domain: int, work: pathlib.Path, env=None) -> dict:
    # A short run first: the difference of the two runs' context switches divided by the
    # difference of their step counts leaves out start-up and discovery.
    short = max(steps // 8, 50)
    _, _, vol_short, invol_short, cpu_short = run_case(binary, nodes, short, domain, work, env)
    out, elapsed, vol, invol, cpu = run_case(binary, nodes, steps, domain, work, env)
    table = list(csv.reader(open(out / "coupling_log.csv")))
    col = {name: i for i, name in enumerate(table[0])}
    rows = table[3:]  # after the names, the units and INITIALIZE's row: one row per ADVANCE
    first = len(rows) // 10  # drop the first tenth: discovery and page faults
    warm = [float(r[col["wall"]]) * 1e6 for r in rows[first:]]
    result = {"median": statistics.median(warm), "mean": statistics.mean(warm),
              "p90": sorted(warm)[int(0.9 * len(warm))], "elapsed": elapsed,
              "wakeups": (vol - vol_short) / (steps - short), "preempted": (invol - invol_short) / (steps - short),
              "cpu_us": (cpu - cpu_short) / (steps - short) * 1e6}
    if "completed" in col:
        done = [float(r[col["completed"]]) * 1e6 for r in rows[first - 1:]]
        intervals = [b - a for a, b in zip(done, done[1:])]
        result.update(step=statistics.median(intervals), step_p90=sorted(intervals)[int(0.9 * len(intervals))],
                      throughput=(done[-1] - done[0]) / len(intervals))
    else:  # a build from before command lookahead (bisecting): only its wall column
        result.update(step=result["median"], step_p90=result["p90"], throughput=result["mean"])
    return result


def ddsperf_rtt_us(size: int, domain: int, seconds: int) -> float:
    """Median of ddsperf's per-second median round trips, ping-pong with waitsets."""
    env = dict(os.environ, CYCLONEDDS_URI="file://" + str(PROFILE),
               SWASHPLATE_DDS_LEASE="4 s")
    pong = subprocess.Popen(["ddsperf", "-i", str(domain), "-D", str(seconds + 3), "pong", "waitset"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(0.5)
        ping = subprocess.run(["ddsperf", "-i", str(domain), "-D", str(seconds), "ping", "size", str(size), "waitset"],
                              env=env, capture_output=True, text=True, check=True)
    finally:
        pong.kill()
        pong.wait()
    medians = [float(m) for m in re.findall(r" size \d+ mean [\d.]+us min [\d.]+us 50% ([\d.]+)us", ping.stdout)]
    if not medians:
        sys.exit("ddsperf printed no round trips:\n" + ping.stdout)
    return statistics.median(medians[1:] if len(medians) > 2 else medians)


def main() -> None:
    global PROFILE
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", required=True)
    ap.add_argument("--steps", type=int, default=4000)
    # One domain for everything (the hub's runs and ddsperf run one after another). 229: no
    # committed test uses it, so the bench can run beside the test suite.
    ap.add_argument("--domain", type=int, default=229)
    ap.add_argument("--ddsperf-seconds", type=int, default=4)
    ap.add_argument("--ab-rounds", type=int, default=3, help="A/B rounds of the pipeline modes at 100 nodes (0: none)")
    ap.add_argument("--ab-modes", nargs="+", default=["old", "window1", "new"], choices=list(MODES),
                    help="modes alternated in each A/B round (the speedup needs 'old' and 'new')")
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 100, 1000], help="nodes per surface (100 must be one)")
    ap.add_argument("--dds-profile", type=pathlib.Path, default=PROFILE,
                    help="Cyclone DDS XML for the hub and ddsperf alike (A/B of DDS settings)")
    args = ap.parse_args()
    PROFILE = args.dds_profile.resolve()
    results = []
    with tempfile.TemporaryDirectory(prefix="swashplate-bench-") as tmp:
        work = pathlib.Path(tmp)
        for nodes in args.sizes:
            hub = hub_step_us(args.binary, nodes, args.steps, args.domain, work, mode_env("new"))
            rtt = ddsperf_rtt_us(nodes * KINEMATICS_DOUBLES * 8, args.domain, args.ddsperf_seconds)
            results.append((nodes, hub, rtt))
    print("Hub cost per coupled step, null physics, explicit serial scheme, loopback, waitset wake-up, "
          "default pipeline (direct loads, command lookahead)")
    print(f"{'nodes':>6} {'step median us':>15} {'step p90 us':>12} {'throughput us':>14} {'wall median us':>15} "
          f"{'ddsperf rtt us':>15} {'payload B':>10} {'cost/rtt':>9} {'wake-ups/step':>14} {'preempted/step':>15} "
          f"{'cpu us/step':>12}")
    for nodes, hub, rtt in results:
        print(f"{nodes:>6} {hub['step']:>15.1f} {hub['step_p90']:>12.1f} {hub['throughput']:>14.1f} {hub['median']:>15.1f} "
              f"{rtt:>15.1f} {nodes * KINEMATICS_DOUBLES * 8:>10} {hub['throughput'] / rtt:>9.2f} {hub['wakeups']:>14.1f} "
              f"{hub['preempted']:>15.1f} {hub['cpu_us']:>12.1f}")
    print("step: median interval between consecutive completed time levels; throughput: stepping wall time per "
          "step, the cost of a step (cost/rtt: throughput over the round trip); wall: the coupling log's column; wake-ups/step: voluntary context switches of all three processes "
          "per step (every thread that blocked and was woken), preempted/step: involuntary ones, cpu us/step: user + "
          "system CPU time of all three processes per step (less sensitive to the machine's load than the step time)")
    for nodes, hub, rtt in results:
        print(f"RESULT coupling_step_us_{nodes}={hub['throughput']:.1f}")
    for nodes, hub, rtt in results:
        if nodes != 100:
            print(f"RESULT coupling_step_over_rtt_{nodes}={hub['throughput'] / rtt:.2f}")
    # A/B in the same run: 100 nodes, the pipeline modes alternated run by run.
    runs = {mode: [] for mode in args.ab_modes}
    with tempfile.TemporaryDirectory(prefix="swashplate-bench-ab-") as tmp:
        for _ in range(args.ab_rounds):
            for mode in args.ab_modes:
                runs[mode].append(hub_step_us(args.binary, 100, args.steps, args.domain, pathlib.Path(tmp), mode_env(mode)))
    if args.ab_rounds > 0:  # --ab-rounds 0 skips the A/B (e.g. to compare two binaries quickly)
        print("A/B at 100 nodes, modes alternated run by run (environment: " +
              "; ".join(f"{m} {' '.join(f'{k}={v}' for k, v in MODES[m].items()) or 'defaults'}" for m in args.ab_modes) + ")")
        print("per mode: step median us (each run; median of runs) | throughput us | wall median us | "
              "wake-ups/step | cpu us/step")
        for mode, hubs in runs.items():
            def cell(key):
                return "/".join(f"{h[key]:.1f}" for h in hubs)
            print(f"{mode:>18}: step {cell('step')} ({statistics.median(h['step'] for h in hubs):.1f}) | throughput "
                  f"{cell('throughput')} ({statistics.median(h['throughput'] for h in hubs):.1f}) | wall {cell('median')} "
                  f"| wake-ups {cell('wakeups')} | cpu {cell('cpu_us')} "
                  f"({statistics.median(h['cpu_us'] for h in hubs):.1f})")
        base = runs.get("old")
        for mode, hubs in runs.items():
            if base is None or mode == "old":
                continue
            speedup = statistics.median(h["throughput"] for h in base) / statistics.median(h["throughput"] for h in hubs)
            # new against old: what the pipeline (lookahead and direct loads) bought
            name = "lookahead" if mode == "new" else mode.replace("-", "_")
            print(f"RESULT coupling_{name}_speedup_100={speedup:.2f}")
        if "window1" in runs and "new" in runs:  # what step windows bought over session 4's default
            for key, label in (("throughput", "window_speedup"), ("step", "window_step_speedup"), ("cpu_us", "window_cpu_ratio")):
                ratio = (statistics.median(h[key] for h in runs["window1"]) /
                         statistics.median(h[key] for h in runs["new"]))
                print(f"RESULT coupling_{label}_100={ratio:.2f}")
    # The headline: one run is noisy on a shared machine, so the step cost is the median over every
    # run of the default mode at 100 nodes (the table's and the A/B's), and the round trip the
    # median of ddsperf before and after the A/B.
    hub100 = [h for n, h, r in results if n == 100] + runs.get("new", [])
    rtts = [r for n, h, r in results if n == 100]
    if args.ab_rounds > 0:
        rtts.append(ddsperf_rtt_us(100 * KINEMATICS_DOUBLES * 8, args.domain, args.ddsperf_seconds))
    step100, rtt100 = statistics.median(h["step"] for h in hub100), statistics.median(rtts)
    throughput100 = statistics.median(h["throughput"] for h in hub100)
    print(f"100 nodes, default mode, {len(hub100)} runs: step median {step100:.1f} us, throughput {throughput100:.1f} us; "
          f"ddsperf rtt {'/'.join(f'{r:.1f}' for r in rtts)} us (median {rtt100:.1f})")
    print(f"RESULT coupling_step_median_over_rtt_100={step100 / rtt100:.2f}")
    print(f"RESULT coupling_step_over_rtt_100={throughput100 / rtt100:.2f}")


if __name__ == "__main__":
    main()
