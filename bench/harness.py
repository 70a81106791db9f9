"""Benchmark harness: runs tetflip and its peers on the same inputs, alternating,
and writes one Markdown table. Started by bench/run.sh (which installs the peers
and builds the drivers first); run that, not this.

Every tool reads the same binary point file (TetGen its own .node file written from
the same coordinates) and reports its construction time only, measured by itself;
peak RSS comes from /usr/bin/time -v around the whole process.
"""

import argparse
import datetime
import json
import os
import platform
import re
import shlex
import signal
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import gen  # noqa: E402

BUILD = os.path.join(HERE, "build")
DATA = os.path.join(HERE, "data")
RESULTS = os.path.join(HERE, "results")

ALL_PEERS = ["cgal", "geogram", "tetgen", "scipy"]
LABEL = {
    "tetflip": "tetflip",
    "cgal": "CGAL",
    "geogram": "Geogram",
    "tetgen": "TetGen",
    "scipy": "scipy",
}
P12_SIZES = [1000, 2000]
BEGIN, END = "<!-- bench:begin -->", "<!-- bench:end -->"


def parse_size(s):
    return int(float(s))


SUP = str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹")


def sci(n):
    """1000000 -> '10⁶', 4000000 -> '4·10⁶', 12345 -> '12 345'."""
    e = len(str(n)) - 1
    m, r = divmod(n, 10**e)
    if r == 0 and e >= 3:
        return ("" if m == 1 else f"{m}·") + "10" + str(e).translate(SUP)
    return f"{n:,}".replace(",", " ")


def command_for(tool, base, verify=False):
    if tool == "tetflip":
        cmd = [os.path.join(BUILD, "tetflip_driver"), base + ".bin"]
        return cmd + (["--verify"] if verify else [])
    if tool == "cgal":
        return [os.path.join(BUILD, "cgal_driver"), base + ".bin"]
    if tool == "geogram":
        return [os.path.join(BUILD, "geogram_driver"), base + ".bin"]
    if tool == "tetgen":
        return ["tetgen", "-NEF", base + ".node"]
    if tool == "scipy":
        return [
            sys.executable,
            os.path.join(HERE, "drivers", "scipy_driver.py"),
            base + ".bin",
        ]
    raise ValueError(tool)


CURRENT = None  # the running tool's process (its own process group)


def on_signal(signum, _frame):
    # Take the running tool down with us (it is in its own process group).
    if CURRENT is not None and CURRENT.poll() is None:
        try:
            os.killpg(CURRENT.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    sys.exit(128 + signum)


def run_one(tool, base, timeout, verify=False):
    """One run of one tool: dict with status, seconds, tets, rss_mb, cpu_pct, wall."""
    global CURRENT
    cmd = ["/usr/bin/time", "-v"] + command_for(tool, base, verify)
    t0 = time.perf_counter()
    p = CURRENT = subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=DATA,
        start_new_session=True,
    )
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.communicate()
        return {"status": "timeout", "wall": time.perf_counter() - t0}
    finally:
        CURRENT = None
    wall = time.perf_counter() - t0
    r = {"status": "ok", "wall": wall}
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", err)
    if m:
        r["rss_mb"] = int(m.group(1)) * 1024 / 1e6
    m = re.search(r"Percent of CPU this job got: (\d+)%", err)
    if m:
        r["cpu_pct"] = int(m.group(1))
    try:
        if p.returncode != 0:
            raise ValueError(f"exit status {p.returncode}")
        if tool == "tetgen":
            # TetGen's own report: "Delaunay seconds:  1.23", "Mesh tetrahedra: N".
            r["seconds"] = float(
                re.search(r"Delaunay seconds:\s*([0-9.eE+-]+)", out).group(1)
            )
            r["tets"] = int(re.search(r"Mesh tetrahedra:\s*(\d+)", out).group(1))
        else:
            line = [l for l in out.splitlines() if l.startswith("{")][-1]
            j = json.loads(line)
            r["seconds"], r["tets"] = float(j["seconds"]), int(j["tets"])
            for k in ("valid", "delaunay", "multithreading"):
                if k in j:
                    r[k] = j[k]
    except Exception as e:  # noqa: BLE001
        tail = err.strip().splitlines() or [""]
        tail = [l for l in tail if not l.startswith("\t")][-3:]
        r = {
            "status": "failed",
            "wall": wall,
            "why": f"{e}; {' | '.join(tail)}"[:300],
            **{k: v for k, v in r.items() if k in ("rss_mb", "cpu_pct")},
        }
    return r


def sh(cmd):
    try:
        return subprocess.run(
            cmd, shell=True, capture_output=True, text=True, cwd=ROOT, timeout=30
        ).stdout.strip()
    except Exception:  # noqa: BLE001
        return ""


def machine():
    model = sh("lscpu | sed -n 's/^Model name: *//p' | head -1") or platform.processor()
    cores = os.cpu_count()
    try:
        kb = int(re.search(r"MemTotal:\s*(\d+)", open("/proc/meminfo").read()).group(1))
        mem = f"{kb / 2**20:.1f} GiB"
    except Exception:  # noqa: BLE001
        mem = "?"
    return f"{model}, {cores} logical cores, {mem} RAM, {platform.system()} {platform.release()}"


def versions(peers):
    v = {}
    desc = sh("git describe --always --dirty 2>/dev/null")
    v["tetflip"] = (desc or "(no git)") + "; " + (sh("rustc --version") or "rustc ?")
    if "cgal" in peers:
        v["CGAL"] = (
            "libcgal-dev "
            + (sh("dpkg-query -W -f='${Version}' libcgal-dev") or "?")
            + "; "
            + (sh("g++ --version | head -1") or "g++ ?")
            + " -O3 -DNDEBUG"
        )
    if "geogram" in peers:
        v["Geogram"] = (
            "PyPI geogram "
            + sh(
                f"{shlex.quote(sys.executable)} -c "
                "\"import importlib.metadata as m; print(m.version('geogram'))\""
            )
            + " (static libgeogram.a, Delaunay3d BDEL, multithreading off)"
        )
    if "tetgen" in peers:
        v["TetGen"] = (
            "Debian tetgen "
            + (sh("dpkg-query -W -f='${Version}' tetgen") or "?")
            + ' (`tetgen -NEF`, its own "Delaunay seconds")'
        )
    if "scipy" in peers:
        import numpy
        import scipy

        v["scipy"] = (
            f"scipy {scipy.__version__} (Qhull), numpy {numpy.__version__}, Python {platform.python_version()}"
        )
    return v


def main():
    ap = argparse.ArgumentParser(prog="bench/run.sh")
    ap.add_argument(
        "--quick",
        action="store_true",
        help="sizes 1e4,1e5; families uniform,sphere,grid; repeat 1",
    )
    ap.add_argument(
        "--sizes",
        help="comma-separated, default 1e5,1e6,4e6 (P12 always runs at 1000,2000)",
    )
    ap.add_argument("--families", help="comma-separated from " + ",".join(gen.FAMILIES))
    ap.add_argument(
        "--repeat", type=int, help="runs per tool and input (median), default 3"
    )
    ap.add_argument(
        "--peers",
        default=",".join(ALL_PEERS),
        help="comma-separated from " + ",".join(ALL_PEERS) + " (tetflip always runs)",
    )
    ap.add_argument(
        "--out",
        default=os.path.join(ROOT, "docs", "benchmarks.md"),
        help="Markdown file; the section between <!-- bench:begin --> and "
        "<!-- bench:end --> is replaced, other text kept (default docs/benchmarks.md)",
    )
    ap.add_argument(
        "--timeout", type=float, default=600, help="seconds per run (default 600)"
    )
    ap.add_argument(
        "--scipy-max-n",
        type=parse_size,
        default=10**6,
        help="skip scipy above this n (default 1e6)",
    )
    ap.add_argument(
        "--scipy-sphere-max-n",
        type=parse_size,
        default=10**4,
        help="skip scipy on the sphere family above this n (default 1e4: Qhull takes "
        "minutes on nearly co-spherical input)",
    )
    ap.add_argument(
        "--scipy-large-repeat",
        type=int,
        default=1,
        help="scipy runs at n >= 1e6 (default 1)",
    )
    ap.add_argument(
        "--verify",
        action="store_true",
        help="also certify tetflip's output once per input (untimed extra run)",
    )
    ap.add_argument("--command", default=None, help=argparse.SUPPRESS)
    a = ap.parse_args()
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, on_signal)

    sizes = a.sizes or ("1e4,1e5" if a.quick else "1e5,1e6,4e6")
    sizes = [parse_size(s) for s in sizes.split(",") if s]
    fams = a.families or ("uniform,sphere,grid" if a.quick else ",".join(gen.FAMILIES))
    fams = [f for f in fams.split(",") if f]
    for f in fams:
        if f not in gen.FAMILIES:
            sys.exit(f"unknown family {f!r}; choose from {','.join(gen.FAMILIES)}")
    repeat = a.repeat or (1 if a.quick else 3)
    peers = [p for p in a.peers.split(",") if p]
    for p in peers:
        if p not in ALL_PEERS:
            sys.exit(f"unknown peer {p!r}; choose from {','.join(ALL_PEERS)}")
    tools = ["tetflip"] + [p for p in ALL_PEERS if p in peers]
    command = a.command or "bench/run.sh " + " ".join(
        shlex.quote(x) for x in sys.argv[1:]
    )

    cases = []
    for f in fams:
        for n in P12_SIZES if f == "p12" else sizes:
            if f == "cosphere" and n > gen.COSPHERE_MAX_N:
                print(
                    f"[skip] cosphere n={n}: the generator has {gen.COSPHERE_MAX_N} points at most",
                    file=sys.stderr,
                )
                continue
            cases.append((f, n))

    os.makedirs(RESULTS, exist_ok=True)
    os.makedirs(DATA, exist_ok=True)
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    raw_path = os.path.join(RESULTS, f"run-{stamp}.jsonl")
    raw = open(raw_path, "w")
    date = datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")
    started = time.perf_counter()

    rows = []
    for ci, (fam, n) in enumerate(cases):
        print(f"[gen] {fam} n={n}", file=sys.stderr, flush=True)
        base = os.path.join(DATA, f"{fam}-{n}")
        pts = None
        if not os.path.exists(base + ".bin"):
            pts = gen.make(fam, n)
            gen.write_bin(base + ".bin", pts)
        if "tetgen" in tools and not os.path.exists(base + ".node"):
            gen.write_node(base + ".node", gen.make(fam, n) if pts is None else pts)
        del pts
        real_n = gen.actual_n(fam, n)
        runs = {t: [] for t in tools}
        skip = {}
        if "scipy" in tools and real_n > a.scipy_max_n:
            skip["scipy"] = f"skipped (n > {sci(a.scipy_max_n)})"
        elif (
            "scipy" in tools
            and fam in ("sphere", "cosphere")
            and real_n > a.scipy_sphere_max_n
        ):
            skip["scipy"] = f"skipped ({fam}, n > {sci(a.scipy_sphere_max_n)})"
        for rep in range(repeat):
            k = (rep + ci) % len(tools)
            order = tools[k:] + tools[:k]
            for t in order:
                if t in skip:
                    continue
                if t == "scipy" and real_n >= 10**6 and rep >= a.scipy_large_repeat:
                    continue
                r = run_one(t, base, a.timeout)
                r.update(tool=t, family=fam, n=real_n, rep=rep + 1)
                raw.write(json.dumps(r) + "\n")
                raw.flush()
                runs[t].append(r)
                desc = (
                    (
                        f"{r['seconds']:.3f}s tets={r['tets']} rss={r.get('rss_mb', 0):.0f}MB "
                        f"cpu={r.get('cpu_pct', '?')}%"
                    )
                    if r["status"] == "ok"
                    else f"{r['status']} {r.get('why', '')}"
                )
                print(
                    f"  [{fam} n={real_n} rep {rep + 1}] {t:8s} {desc}",
                    file=sys.stderr,
                    flush=True,
                )
        verified = None
        if a.verify:
            r = run_one("tetflip", base, a.timeout * 4, verify=True)
            r.update(tool="tetflip-verify", family=fam, n=real_n)
            raw.write(json.dumps(r) + "\n")
            verified = r
            print(
                f"  [{fam} n={real_n}] verify: {r.get('valid')}/{r.get('delaunay')} {r['status']}",
                file=sys.stderr,
                flush=True,
            )
        rows.append((fam, real_n, runs, skip, verified))
    raw.close()
    total = time.perf_counter() - started

    md = render(
        rows,
        tools,
        repeat,
        date,
        command,
        machine(),
        versions(peers),
        total,
        raw_path,
        a,
    )
    print(md)
    write_out(a.out, md)
    print(f"[bench] wrote {a.out}; raw runs in {raw_path}", file=sys.stderr)


def summarize(rs):
    ok = [r for r in rs if r["status"] == "ok"]
    if not rs:
        return None
    if not ok:
        return {"bad": rs[0]["status"], "why": rs[0].get("why", "")}
    tets = sorted({r["tets"] for r in ok})
    return {
        "s": statistics.median(r["seconds"] for r in ok),
        "tets": tets,
        "rss": statistics.median(r["rss_mb"] for r in ok if "rss_mb" in r)
        if any("rss_mb" in r for r in ok)
        else None,
        "cpu": max((r.get("cpu_pct", 0) for r in ok), default=0),
        "k": len(ok),
        "fails": len(rs) - len(ok),
    }


def fmt_s(x):
    return f"{x:.3f}" if x < 10 else f"{x:.1f}" if x < 1000 else f"{x:.0f}"


def render(rows, tools, repeat, date, command, mach, vers, total, raw_path, a):
    notes = []

    def note(text):
        if text not in notes:
            notes.append(text)
        return f"[^{notes.index(text) + 1}]"

    peers = tools[1:]
    head = ["family", "n"]
    for t in tools:
        head += [f"{LABEL[t]} s", f"{LABEL[t]} tets", f"{LABEL[t]} MB"]
    head += [f"tetflip/{LABEL[p]}" for p in peers]
    lines = [
        "| " + " | ".join(head) + " |",
        "|" + "|".join(["---"] * 2 + ["---:"] * (len(head) - 2)) + "|",
    ]
    for fam, n, runs, skip, verified in rows:
        cells = [fam, f"{n:,}".replace(",", " ")]
        sums = {t: summarize(runs[t]) for t in tools}
        all_tets = set()
        for t in tools:
            s = sums[t]
            if t in skip:
                cells += [skip[t], "–", "–"]
                continue
            if s is None:
                cells += ["–", "–", "–"]
                continue
            if "bad" in s:
                mark = note(f"{LABEL[t]} {fam} n={n}: {s['bad']} {s['why']}".strip())
                cells += [s["bad"] + mark, "–", "–"]
                continue
            sec = fmt_s(s["s"])
            if s["k"] < repeat:
                sec += note(
                    f"{LABEL[t]}: fewer runs than --repeat at this size "
                    f"(scipy runs {a.scipy_large_repeat}× at n ≥ 10⁶); median of the runs made"
                )
            if s["fails"]:
                sec += note(
                    f"{LABEL[t]} {fam} n={n}: {s['fails']} of {s['fails'] + s['k']} runs failed or timed out"
                )
            if s["cpu"] > 130:
                sec += note(
                    f"{LABEL[t]} {fam} n={n}: process used up to {s['cpu']}% CPU (more than one core)"
                )
            tets = "/".join(str(x) for x in s["tets"])
            if t == "tetflip" and verified is not None:
                if verified["status"] == "ok":
                    tets += (
                        " ✓"
                        if verified.get("valid") and verified.get("delaunay")
                        else note(
                            f"tetflip {fam} n={n}: certificate valid={verified.get('valid')} "
                            f"delaunay={verified.get('delaunay')}"
                        )
                    )
                else:
                    tets += note(
                        f"tetflip {fam} n={n}: --verify run {verified['status']}"
                    )
            all_tets.update(s["tets"])
            rss = f"{s['rss']:.0f}" if s["rss"] is not None else "?"
            cells += [sec, tets, rss]
        if len(all_tets) > 1 and fam in ("uniform", "clusters", "offset", "sphere"):
            # In floating point these inputs are (almost surely) in general position, so
            # the Delaunay triangulation is unique: a differing count is a wrong answer.
            counts = {
                t: sums[t]["tets"] for t in tools if sums[t] and "tets" in sums[t]
            }
            flat = [c for v in counts.values() for c in v]
            major = max(set(flat), key=flat.count)
            odd = [LABEL[t] for t, v in counts.items() if v != [major]]
            cells[1] += note(
                f"{fam} n={n}: {', '.join(odd)} reported a tetrahedron count other than "
                f"{major} (the other tools' count); the input is in general position in "
                f"floating point, so its Delaunay triangulation is unique"
            )
        if fam == "grid":
            k = round(n ** (1 / 3))
            cap = 6 * (k - 1) ** 3
            for t in tools:
                if sums[t] and "tets" in sums[t] and max(sums[t]["tets"]) > cap:
                    cells[1] += note(
                        f"grid n={n}: {LABEL[t]} reported {max(sums[t]['tets'])} tetrahedra, more "
                        f"than any Delaunay triangulation of the {k}³ grid has (≤ 6·{k - 1}³ = "
                        f"{cap}): not a Delaunay triangulation"
                    )
        if fam == "p12":
            want = n * (n - 2) // 4
            for t in tools:
                if sums[t] and "tets" in sums[t] and sums[t]["tets"] != [want]:
                    cells[1] += note(
                        f"p12 n={n}: {LABEL[t]} reported {'/'.join(map(str, sums[t]['tets']))} "
                        f"tetrahedra; P12's Delaunay triangulation has n(n−2)/4 = {want}"
                    )
        ft = sums["tetflip"]
        for p in peers:
            ps = sums[p]
            if ft and "s" in ft and ps and "s" in ps and ps["s"] > 0:
                cells.append(f"{ft['s'] / ps['s']:.2f}")
            else:
                cells.append("–")
        lines.append("| " + " | ".join(cells) + " |")

    out = [BEGIN, "", "## Construction benchmark", ""]
    out.append(f"- **Machine:** {mach}")
    out.append(f"- **Date:** {date}")
    out.append(f"- **Command:** `{command}`")
    out.append("- **Versions:**")
    for k, v in vers.items():
        out.append(f"  - {k}: {v}")
    out.append(
        f"- Single thread; construction only (each tool's own timer around construction, "
        f'file I/O excluded; TetGen: its "Delaunay seconds"); medians of {repeat} run{"s" if repeat != 1 else ""}, '
        f"tools alternating in a rotating order. MB: peak RSS of the whole process "
        f"(`/usr/bin/time -v`, 10⁶ bytes), input reading included. "
        f"tetflip/peer < 1 means tetflip is faster. Timeout {a.timeout:.0f} s per run."
    )
    out.append(
        "- Inputs (`bench/gen.py`, seeded): uniform = unit cube; clusters = 100 Gaussian clusters "
        "(σ 0.01–0.05); grid = integer k³, k = round(n^⅓), lexicographic order; sphere = normalized "
        "Gaussians (nearly co-spherical); offset = uniform + 10⁶; p12 = Joe's P12, run only at "
        "n = 1000 and 2000 since it has n(n−2)/4 tetrahedra. The grid is degenerate (8 co-spherical "
        "points per cell): any Delaunay triangulation splits each cell into 5 or 6 tetrahedra, so "
        "counts may differ, but never exceed 6(k−1)³. The sphere's points are nearly but not "
        "exactly co-spherical in floating point, so its Delaunay triangulation is unique, as are "
        "those of uniform, clusters and offset: a differing count there is flagged. cosphere = a "
        "seeded subset of the integer points on one sphere (exactly co-spherical, checked in "
        "integers when generated): every triangulation of their hull is Delaunay, so the counts "
        "differ between tools and none is wrong; fewer tetrahedra is better."
    )
    if "scipy" in tools:
        out.append(
            f"- scipy is skipped above n = {sci(a.scipy_max_n)} (on the sphere above "
            f"n = {sci(a.scipy_sphere_max_n)}, where Qhull takes minutes) and runs "
            f"{a.scipy_large_repeat}× at n ≥ 10⁶."
        )
    out.append(
        f"- Harness wall time: {total / 60:.1f} min; raw runs: `{os.path.relpath(raw_path, ROOT)}`."
    )
    out += ["", *lines, ""]
    for i, t in enumerate(notes):
        out.append(f"[^{i + 1}]: {t}")
    if notes:
        out.append("")
    out.append(END)
    return "\n".join(out) + "\n"


def write_out(path, md):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    old = open(path).read() if os.path.exists(path) else ""
    if BEGIN in old and END in old:
        pre, rest = old.split(BEGIN, 1)
        post = rest.split(END, 1)[1]
        new = pre + md.rstrip("\n") + post
    elif old:
        new = old.rstrip("\n") + "\n\n" + md
    else:
        new = (
            "# Benchmarks\n\nGenerated by `bench/run.sh`; rerun it to replace the section below.\n\n"
            + md
        )
    with open(path, "w") as f:
        f.write(new)


if __name__ == "__main__":
    main()
