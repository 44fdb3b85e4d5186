"""`swashplate ctl` costs, measured in one run: the run-control hook's cost per step (the
run_control_bench program: RunControl::atBoundary with nothing pending) against the step time of a
null-physics run with 100 nodes (unpaced, serial), and the wall time of each ctl command against
that running run (process start, DDS discovery, request, reply at the next boundary).
Prints a table, then `RESULT name=value` lines last."""

import argparse
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from bench_coupling import null_case  # noqa: E402


def ctl(binary: str, action: str, domain: int) -> tuple:
    t0 = time.monotonic()
    r = subprocess.run([binary, "ctl", action, "--domain", str(domain)], capture_output=True, text=True, timeout=60)
    return time.monotonic() - t0, r.returncode, r.stdout + r.stderr


def status_field(text: str, pattern: str) -> float:
    m = re.search(pattern, text)
    if not m:
        raise SystemExit(f"ctl status printed no '{pattern}':\n{text}")
    return float(m.group(1))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--binary", required=True)
    p.add_argument("--boundary-bench", required=True, help="run_control_bench")
    p.add_argument("--domain", type=int, default=13)
    p.add_argument("--repeat", type=int, default=5, help="ctl commands of each kind")
    args = p.parse_args()

    bench = subprocess.run([args.boundary_bench, str(args.domain), "2000000"], capture_output=True, text=True, check=True)
    boundary_ns = status_field(bench.stdout, r"RESULT run_control_boundary_ns=([0-9.]+)")

    with tempfile.TemporaryDirectory(prefix="bench-ctl-") as work:
        work = pathlib.Path(work)
        case = work / "null.case"
        case.write_text(null_case(100, 50_000_000, 1e-3))
        run = subprocess.Popen([args.binary, "run", str(case), "--output", str(work / "out"), "--domain",
                                str(args.domain), "-q"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            deadline = time.monotonic() + 30
            while not (work / "out" / "coupling_log.csv").exists() and time.monotonic() < deadline:
                time.sleep(0.1)
            time.sleep(2)  # past start-up, stepping at its own rate
            times = {"status": [], "pause": [], "resume": []}
            rates = []
            for _ in range(args.repeat):
                t, code, out = ctl(args.binary, "status", args.domain)
                assert code == 0, out
                times["status"].append(t)
                rates.append(status_field(out, r"rate:\s+([0-9.]+) steps/s"))
                for action in ("pause", "resume"):
                    t, code, out = ctl(args.binary, action, args.domain)
                    assert code == 0, out
                    times[action].append(t)
                time.sleep(0.5)
            t_stop, code, out = ctl(args.binary, "stop", args.domain)
            assert code == 0, out
            run.wait(timeout=30)
            assert run.returncode == 3, run.returncode
        finally:
            if run.poll() is None:
                run.kill()
                run.wait()

    step_us = 1e6 / statistics.median(rates)
    print(f"null physics, 100 nodes, serial, unpaced: {statistics.median(rates):.0f} steps/s "
          f"(ctl status, median of {len(rates)}) = {step_us:.1f} us per step")
    print(f"run-control hook, nothing pending: {boundary_ns:.1f} ns per step "
          f"= {100 * boundary_ns * 1e-3 / step_us:.3f} % of a step")
    print("ctl command wall time (process start, discovery, request, reply), median of "
          f"{args.repeat}: " + ", ".join(f"{a} {1e3 * statistics.median(v):.0f} ms" for a, v in times.items())
          + f", stop {1e3 * t_stop:.0f} ms")
    print(f"RESULT ctl_status_ms={1e3 * statistics.median(times['status']):.0f}")
    print(f"RESULT ctl_pause_ms={1e3 * statistics.median(times['pause']):.0f}")
    print(f"RESULT ctl_resume_ms={1e3 * statistics.median(times['resume']):.0f}")
    print(f"RESULT null_step_us_100={step_us:.1f}")
    print(f"RESULT run_control_boundary_ns={boundary_ns:.1f}")
    print(f"RESULT run_control_hook_over_step={boundary_ns * 1e-3 / step_us:.5f}")


if __name__ == "__main__":
    main()
