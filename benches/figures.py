#!/usr/bin/env python3
"""The manual's table of benchmark figures, as data.

  python3 benches/figures.py collect   # after `cargo bench`: criterion's medians into benches/figures.json
  python3 benches/figures.py render    # benches/figures.json into docs/src/benchmarks.md

`collect` reads every `target/criterion/**/new/estimates.json` (the median's
point estimate) with its `benchmark.json` (the group and function), and
records it with this machine (CPU model and cores, from /proc/cpuinfo) and
today's date (UTC); figures that are not criterion's (end-to-end runs, the
viewer's frames, the robot's round trips) are entered in benches/figures.json
by hand with the command that gives them. `render` writes the table between
the `<!-- figures -->` markers of the manual's benchmarks chapter.
"""
import datetime
import json
import os
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
DATA = ROOT / "benches" / "figures.json"
DOC = ROOT / "docs" / "src" / "benchmarks.md"
BEGIN = "<!-- figures: written by benches/figures.py -->"
END = "<!-- /figures -->"


def machine():
    model, cores = "unknown CPU", os.cpu_count()
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {cores} cores"


def duration(ns):
    for unit, scale in (("s", 1e9), ("ms", 1e6), ("µs", 1e3)):
        if ns >= scale:
            return f"{ns / scale:.3g} {unit}"
    return f"{ns:.3g} ns"


def load():
    return json.loads(DATA.read_text()) if DATA.exists() else []


def save(rows):
    DATA.write_text(json.dumps(rows, indent=1, ensure_ascii=False) + "\n")


def collect():
    rows = load()
    index = {r["benchmark"]: r for r in rows}
    where, today = machine(), datetime.datetime.now(datetime.timezone.utc).date().isoformat()
    found = 0
    for est in sorted((ROOT / "target" / "criterion").glob("**/new/estimates.json")):
        meta = json.loads((est.parent / "benchmark.json").read_text())
        name = meta.get("full_id") or meta["function_id"]
        median_ns = json.loads(est.read_text())["median"]["point_estimate"]
        row = index.get(name)
        if row is None:
            row = index[name] = {"benchmark": name}
            rows.append(row)
        row.update(median=duration(median_ns), machine=where, date=today,
                   command=row.get("command") or "cargo bench")
        found += 1
    save(rows)
    print(f"{found} criterion figures from target/criterion into {DATA.relative_to(ROOT)}")


def render():
    rows = load()
    lines = [BEGIN, "| benchmark | median | machine | date |", "|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['benchmark']} | {r['median']} | {r['machine']} | {r['date']} |")
    lines.append(END)
    text = DOC.read_text()
    pattern = re.compile(re.escape(BEGIN) + ".*?" + re.escape(END), re.S)
    if not pattern.search(text):
        sys.exit(f"{DOC}: no {BEGIN} … {END} block")
    DOC.write_text(pattern.sub(lambda _: "\n".join(lines), text, count=1))
    print(f"{len(rows)} figures into {DOC.relative_to(ROOT)}")


if __name__ == "__main__":
    {"collect": collect, "render": render}.get(
        sys.argv[1] if len(sys.argv) > 1 else "", lambda: sys.exit(__doc__))()
