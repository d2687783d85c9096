"""Each figure's change between two runs of `make bench`.

    python benchmarks/compare.py OLD.json NEW.json

For every figure in both files: the old and new value, the change in per cent and whether it
is better or worse (a rate is better higher, a time lower), and the old and new ratio to what
it is compared with. Figures in one file only are listed after.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def load(path: str) -> dict:
    try:
        return json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as exc:
        sys.exit(f"compare.py: cannot read {path}: {exc}")


def number(value) -> str:
    if value is None:
        return "-"
    return f"{value:,.0f}" if abs(value) >= 100 else f"{value:.3g}"


def changes(old: dict, new: dict) -> list[str]:
    before = {f["name"]: f for f in old["figures"]}
    after = {f["name"]: f for f in new["figures"]}
    lines = [f"{'figure':<48} {'old':>11} {'new':>11} {'change':>8}  {'':6} {'ratio old -> new':>18}"]
    for name in [n for n in after if n in before]:
        a, b = before[name], after[name]
        if a["value"]:
            change = (b["value"] - a["value"]) / abs(a["value"]) * 100
            sign = 1 if b.get("better", "lower") == "higher" else -1
            verdict = "same" if abs(change) < 5 else "better" if change * sign > 0 else "worse"
            pct = f"{change:+.0f}%"
        else:
            pct, verdict = "", ""
        ratios = f"{number(a['ratio'])} -> {number(b['ratio'])}" if a["ratio"] or b["ratio"] else ""
        lines.append(f"{name:<48} {number(a['value']):>11} {number(b['value']):>11} {pct:>8}  {verdict:6} "
                     f"{ratios:>18}  {b['unit']}")
    for name in after:
        if name not in before:
            lines.append(f"{name:<48} {'':>11} {number(after[name]['value']):>11}  new")
    for name in before:
        if name not in after:
            lines.append(f"{name:<48} {number(before[name]['value']):>11} {'':>11}  gone")
    return lines


def main() -> None:
    if len(sys.argv) != 3:
        sys.exit("usage: python benchmarks/compare.py OLD.json NEW.json")
    old, new = load(sys.argv[1]), load(sys.argv[2])
    for label, report in (("old", old), ("new", new)):
        m = report["machine"]
        print(f"{label}: {report['date']}, commit {report['commit'][:10]}, {report['tier']}, {m['cores']} cores, "
              f"load {m['load_before'][0]:.2f} -> {m['load_after'][0]:.2f}")
    if old["tier"] != new["tier"]:
        print(f"note: the runs are of different sizes ({old['tier']} and {new['tier']})")
    print("\n".join(changes(old, new)))


if __name__ == "__main__":
    main()
