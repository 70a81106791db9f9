"""Thread benchmark: tetflip with 1 and N threads beside Geogram's and CGAL's
parallel modes, on the same inputs, in a rotating order; medians. Started by
bench/threads.sh (which builds the drivers first); run that, not this.

Each tool times its own construction (no file I/O) and prints {"seconds": ..,
"tets": ..}; peak RSS comes from /usr/bin/time -v. The table is printed as
Markdown and every run is logged to bench/results/threads-*.jsonl.
"""

import argparse
import datetime
import json
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import gen  # noqa: E402

BUILD = os.path.join(HERE, "build")
DATA = os.path.join(HERE, "data")
RESULTS = os.path.join(HERE, "results")


def command(tool, threads, path):
    if tool == "tetflip":
        return [os.path.join(BUILD, "tetflip_driver"), path, "--threads", str(threads)]
    if tool == "tetflip-pull":
        # Pulled ties (`--ties pull`): the perturbed triangulation is unique, so
        # the passes cut one region per thread. The default (`auto`) does too
        # where the input looks free of ties, and cuts by the input alone on
        # structured input (grids), where the two differ.
        return [
            os.path.join(BUILD, "tetflip_driver"),
            path,
            "--threads",
            str(threads),
            "--ties",
            "pull",
        ]
    if tool == "geogram":
        return [os.path.join(BUILD, "geogram_driver"), path, str(threads)]
    if tool == "cgal":
        if threads == 1:
            return [os.path.join(BUILD, "cgal_driver"), path]
        return [os.path.join(BUILD, "cgal_par_driver"), path, str(threads)]
    raise ValueError(tool)


def run(cmd, timeout):
    p = subprocess.run(
        ["/usr/bin/time", "-v"] + cmd, capture_output=True, text=True, timeout=timeout
    )
    if p.returncode != 0:
        raise RuntimeError(f"{cmd}: exit {p.returncode}: {p.stderr[-400:]}")
    out = json.loads(p.stdout.strip().splitlines()[-1])
    for line in p.stderr.splitlines():
        if "Maximum resident set size" in line:
            out["mb"] = int(line.split()[-1]) * 1024 / 1e6
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--families", default="uniform,gaussian")
    ap.add_argument("--n", type=float, default=1e6)
    ap.add_argument("--threads", default="1,2", help="comma-separated thread counts")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument(
        "--tools",
        default="tetflip,geogram,cgal",
        help="comma-separated, of tetflip, tetflip-pull (pulled ties), geogram, cgal",
    )
    ap.add_argument("--timeout", type=float, default=600)
    ap.add_argument(
        "--plot",
        help="write the scaling curve (threads against speed-up over "
        "each tool's own single thread, and against tetflip's) to this SVG (needs matplotlib)",
    )
    a = ap.parse_args()
    n = int(a.n)
    counts = [int(t) for t in a.threads.split(",")]
    tools = a.tools.split(",")
    os.makedirs(RESULTS, exist_ok=True)
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    log = open(os.path.join(RESULTS, f"threads-{stamp}.jsonl"), "w")
    configs = [(t, k) for t in tools for k in counts]
    rows = []
    for fam in a.families.split(","):
        path = gen.ensure(fam, n, DATA) if hasattr(gen, "ensure") else None
        if path is None:
            path = os.path.join(DATA, f"{fam}-{n}.bin")
            if not os.path.exists(path):
                os.makedirs(DATA, exist_ok=True)
                subprocess.run(
                    [
                        sys.executable,
                        os.path.join(HERE, "gen.py"),
                        fam,
                        str(n),
                        "--dir",
                        DATA,
                    ],
                    check=True,
                )
        runs = {c: [] for c in configs}
        for rep in range(a.repeat):
            k = rep % len(configs)
            for c in configs[k:] + configs[:k]:
                r = run(command(c[0], c[1], path), a.timeout)
                r.update(family=fam, n=n, tool=c[0], threads=c[1], rep=rep)
                log.write(json.dumps(r) + "\n")
                log.flush()
                runs[c].append(r)
                print(f"{fam} {c[0]} t={c[1]}: {r['seconds']:.3f} s", file=sys.stderr)
        rows.append((fam, runs))
    # The table: one row per family and tool, one column per thread count.
    head = (
        "| family | tool | "
        + " | ".join(f"{k} thr s" for k in counts)
        + " | "
        + " | ".join(f"{k} thr MB" for k in counts)
        + f" | speed-up {counts[-1]} vs {counts[0]} |"
    )
    print(head)
    print("|---|---|" + "---:|" * (2 * len(counts) + 1))
    for fam, runs in rows:
        for t in tools:
            med = [
                statistics.median(r["seconds"] for r in runs[(t, k)]) for k in counts
            ]
            mb = [
                statistics.median(r.get("mb", 0) for r in runs[(t, k)]) for k in counts
            ]
            print(
                f"| {fam} | {t} | "
                + " | ".join(f"{m:.3f}" for m in med)
                + " | "
                + " | ".join(f"{m:.0f}" for m in mb)
                + f" | {med[0] / med[-1]:.2f} |"
            )
    print(
        f"\n{a.repeat} runs each, medians; {n} points; raw runs in bench/results/threads-{stamp}.jsonl"
    )
    paired(rows, tools, counts, a.repeat)
    if a.plot:
        plot(a.plot, rows, tools, counts, n)


def paired(rows, tools, counts, repeat):
    """Ratios within each round (one run of every configuration, back to back),
    then their median and range over the rounds: on a host whose speed drifts
    between minutes, a ratio of two runs made a few seconds apart is steadier
    than a ratio of medians taken over the whole benchmark."""
    if "tetflip" not in tools:
        return
    peers = [t for t in tools if not t.startswith("tetflip")]
    print(
        "\nPaired ratios (each round's runs against each other; median over the "
        f"{repeat} rounds, range in brackets):\n"
    )
    cols = [f"tetflip {k} / {counts[0]} thr speed-up" for k in counts[1:]]
    if peers:
        cols += [f"tetflip / fastest peer, {k} thr" for k in counts]
    cols += [f"tetflip MB {k} / {counts[0]} thr" for k in counts[1:]]
    print("| family | " + " | ".join(cols) + " |")
    print("|---|" + "---:|" * len(cols))

    def cell(xs):
        xs = sorted(xs)
        return f"{statistics.median(xs):.2f} [{xs[0]:.2f}–{xs[-1]:.2f}]"

    for fam, runs in rows:

        def sec(t, k, r, runs=runs):
            return runs[(t, k)][r]["seconds"]

        def mb(k, r, runs=runs):
            return runs[("tetflip", k)][r].get("mb", 0)

        out = []
        for k in counts[1:]:
            out.append(
                cell(
                    sec("tetflip", counts[0], r) / sec("tetflip", k, r)
                    for r in range(repeat)
                )
            )
        if peers:
            for k in counts:
                out.append(
                    cell(
                        sec("tetflip", k, r) / min(sec(t, k, r) for t in peers)
                        for r in range(repeat)
                    )
                )
        for k in counts[1:]:
            out.append(cell(mb(k, r) / (mb(counts[0], r) or 1) for r in range(repeat)))
        print(f"| {fam} | " + " | ".join(out) + " |")


def plot(path, rows, tools, counts, n):
    """Speed-up over tetflip's single thread (so that the tools compare), per family."""
    import matplotlib

    matplotlib.use("svg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(
        1, len(rows), figsize=(4.2 * len(rows), 3.4), squeeze=False
    )
    for ax, (fam, runs) in zip(axes[0], rows):
        base = statistics.median(r["seconds"] for r in runs[("tetflip", counts[0])])
        for t in tools:
            med = [
                statistics.median(r["seconds"] for r in runs[(t, k)]) for k in counts
            ]
            ax.plot(counts, [base / m for m in med], marker="o", label=t)
        ax.plot(
            counts,
            [k / counts[0] for k in counts],
            ls=":",
            color="grey",
            label="ideal (tetflip)",
        )
        ax.set_title(f"{fam}, {n:,} points")
        ax.set_xlabel("threads")
        ax.set_ylabel("speed vs tetflip on 1 thread")
        ax.set_xticks(counts)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)


if __name__ == "__main__":
    main()
