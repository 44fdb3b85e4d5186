#!/usr/bin/python3
# (System interpreter on purpose: matplotlib comes from the Debian package python3-matplotlib, which a
# pyenv/venv "python3" found first on PATH would not see.)
"""Plot channels of a swashplate time-history CSV to a PNG.

    scripts/plot.py RUN_DIR_OR_CSV CHANNEL [CHANNEL...] [-o out.png] [--x time]

The CSV has a header row of column names (time, step, mass1.x, ...), a second header row of units
(s, -, m, ...), then one row of numbers per sample; lines starting with '#' are comments. Given a
directory, RUN_DIR/histories.csv is read. Channels with different units go on separate, stacked axes
sharing the x axis, so every y label states one unit.
"""

import argparse
import csv
import math
import os
import sys

HISTORY_FILE = "histories.csv"


class HistoryError(Exception):
    """A problem with the input file or the requested channels, reported without a traceback."""


def parse_args(argv):
    parser = argparse.ArgumentParser(
        description="Plot channels of a swashplate time-history CSV against time (or another column).")
    parser.add_argument("source", metavar="RUN_DIR_OR_CSV",
                        help=f"a run directory (reads {HISTORY_FILE} in it) or a CSV file")
    parser.add_argument("channels", metavar="CHANNEL", nargs="+", help="column name(s) to plot, e.g. mass1.x")
    parser.add_argument("-o", "--output", metavar="OUT.png",
                        help="PNG to write (default: <channels>.png next to the CSV)")
    parser.add_argument("--x", dest="x", default="time", metavar="COLUMN",
                        help="column for the horizontal axis (default: time)")
    return parser.parse_args(argv)


def resolve_csv(source):
    path = os.path.join(source, HISTORY_FILE) if os.path.isdir(source) else source
    if not os.path.isfile(path):
        raise HistoryError(f"no such file: {path}")
    return path


def read_history(path):
    """Returns (names, units, columns) with columns[name] a list of floats (nan for empty cells)."""
    names = units = None
    columns = None
    with open(path, newline="", encoding="utf-8") as handle:
        for line_no, row in enumerate(csv.reader(handle), start=1):
            if not row or (len(row) == 1 and not row[0].strip()):
                continue
            if row[0].lstrip().startswith("#"):
                continue
            row = [cell.strip() for cell in row]
            if names is None:
                names = row
                duplicates = sorted({n for n in names if names.count(n) > 1})
                if duplicates:
                    raise HistoryError(f"{path}:{line_no}: duplicate column name(s): {', '.join(duplicates)}")
                continue
            if len(row) != len(names):
                raise HistoryError(f"{path}:{line_no}: {len(row)} fields, header has {len(names)}")
            if units is None:
                units = row
                columns = {name: [] for name in names}
                continue
            for name, cell in zip(names, row):
                try:
                    columns[name].append(float(cell) if cell else math.nan)
                except ValueError:
                    raise HistoryError(f"{path}:{line_no}: column {name!r}: not a number: {cell!r}") from None
    if names is None or units is None:
        raise HistoryError(f"{path}: missing the two header rows (column names, then units)")
    return names, units, columns


def check_channels(path, names, wanted):
    missing = [c for c in wanted if c not in names]
    if missing:
        plural = "s" if len(missing) > 1 else ""
        raise HistoryError(f"channel{plural} {', '.join(repr(c) for c in missing)} not in {path}; "
                           f"available: {', '.join(names)}")


def default_output(path, channels):
    stem = "_".join(channels).replace(os.sep, "_")
    return os.path.join(os.path.dirname(os.path.abspath(path)), f"{stem}.png")


def axis_label(name, unit):
    return f"{name} [{unit}]" if unit and unit != "-" else name


def plot(path, names, units, columns, channels, x_name, output):
    try:
        import matplotlib
        matplotlib.use("Agg")  # files only; never needs a display
        import matplotlib.pyplot as plt
    except ImportError:
        raise HistoryError("matplotlib is missing: apt-get install python3-matplotlib") from None

    unit_of = dict(zip(names, units))
    # Group channels by unit, keeping the order in which units first appear on the command line.
    groups = {}
    for channel in dict.fromkeys(channels):
        groups.setdefault(unit_of[channel], []).append(channel)

    fig, axes = plt.subplots(len(groups), 1, sharex=True, squeeze=False,
                             figsize=(9, 2.2 + 2.3 * len(groups)))
    x = columns[x_name]
    for ax, (unit, group) in zip(axes[:, 0], groups.items()):
        for channel in group:
            ax.plot(x, columns[channel], label=channel, linewidth=1.0)
        ax.set_ylabel(axis_label(", ".join(group), unit))
        ax.grid(True, alpha=0.3)
        if len(group) > 1 or len(groups) > 1:
            ax.legend(loc="best", fontsize="small")
    axes[-1, 0].set_xlabel(axis_label(x_name, unit_of[x_name]))
    fig.suptitle(path, fontsize="medium")
    fig.tight_layout()
    fig.savefig(output, dpi=120)
    plt.close(fig)


def main(argv):
    args = parse_args(argv)
    try:
        path = resolve_csv(args.source)
        names, units, columns = read_history(path)
        check_channels(path, names, [args.x] + args.channels)
        output = args.output or default_output(path, args.channels)
        plot(path, names, units, columns, args.channels, args.x, output)
    except (HistoryError, OSError) as err:
        print(f"plot.py: error: {err}", file=sys.stderr)
        return 1
    print(output)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
