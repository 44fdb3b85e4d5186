#!/usr/bin/python3
# (System interpreter on purpose: matplotlib comes from the Debian package python3-matplotlib.)
"""Draw the relaxed free wake's tip vortex against Landgrebe's generalized hover wake.

    scripts/plot_free_wake.py [CSV] [-o docs/images/vlm_free_wake_landgrebe.png]

CSV is the file the validation test vlm_free_wake_hover writes into its working directory
(build/solvers/aero/vlm/tests/vlm_free_wake_hover_tip.csv after `ctest -R vlm_free_wake_hover`):
a comment line with the run's CT, a header, then per wake node row the wake age (deg), the tip
vortex's radius and height (r/R, z/R: the circulation-weighted centroid of the vorticity trailed
outboard of the peak bound circulation, blade mean) and Landgrebe's values at the same CT:
    r/R = 0.78 + 0.22 exp(-(0.145 + 27 CT) psi),
    z/R = k1 psi (psi < 2 pi / 4), k1 pi / 2 + k2 (psi - pi / 2) after,
    k1 = -0.25 (CT/sigma + 0.001 twist), k2 = -(1.41 + 0.0141 twist) sqrt(CT/2), twist = -8 deg.
The shaded band is the test's tolerance on the radius (+-0.05 R, 30-540 deg).
"""

import argparse
import csv
import sys


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("csv", nargs="?", default="build/solvers/aero/vlm/tests/vlm_free_wake_hover_tip.csv")
    parser.add_argument("-o", "--output", default="docs/images/vlm_free_wake_landgrebe.png")
    args = parser.parse_args()
    try:
        with open(args.csv, newline="") as f:
            lines = f.read().splitlines()
    except OSError as e:
        print(f"plot_free_wake: cannot read {args.csv}: {e.strerror} (run `ctest -R vlm_free_wake_hover` first)",
              file=sys.stderr)
        return 1
    title = lines[0].lstrip("# ") if lines and lines[0].startswith("#") else ""
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    need = ["age_deg", "r_over_R", "z_over_R", "landgrebe_r_over_R", "landgrebe_z_over_R"]
    data = {k: [] for k in need}
    for n, row in enumerate(rows, start=3):
        for k in need:
            try:
                data[k].append(float(row[k]))
            except (KeyError, TypeError, ValueError):
                print(f"plot_free_wake: {args.csv}:{n}: column '{k}' is {row.get(k)!r}, expected a number",
                      file=sys.stderr)
                return 1
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    age = data["age_deg"]
    fig, ax = plt.subplots(figsize=(8, 5))
    band = [(a, r) for a, r in zip(age, data["landgrebe_r_over_R"]) if 30 <= a <= 540]
    ax.fill_between([a for a, _ in band], [r - 0.05 for _, r in band], [r + 0.05 for _, r in band], color="b",
                    alpha=0.12, label="test tolerance on r/R (+-0.05)")
    ax.plot(age, data["landgrebe_r_over_R"], "b-", lw=1.2, label="Landgrebe r/R")
    ax.plot(age, data["r_over_R"], "bo", ms=3, label="free wake r/R")
    ax.plot(age, data["landgrebe_z_over_R"], "r-", lw=1.2, label="Landgrebe z/R")
    ax.plot(age, data["z_over_R"], "rs", ms=3, label="free wake z/R")
    ax.axvline(90, color="k", lw=0.5, ls=":")
    ax.axvline(540, color="k", lw=0.5, ls=":")
    ax.set_xlabel("wake age (deg of azimuth)")
    ax.set_ylabel("tip vortex r/R, z/R")
    ax.set_title("Tip vortex vs Landgrebe" + (f" ({title})" if title else ""), fontsize=9)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8, loc="center right")
    fig.tight_layout()
    fig.savefig(args.output, dpi=110)
    print(f"plot_free_wake: wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
