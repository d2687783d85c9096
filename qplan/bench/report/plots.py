"""Report figures with matplotlib (headless Agg), written as PNG and SVG.

Each planner keeps its colour and marker in every figure (qplan.bench.report.style); curves of one
figure differ in dash pattern and width too, so equal curves stay visible; legends sit beside
the axes and give each group's number of runs; count axes have whole-number ticks; success
rates carry Wilson 95 % bands where a group has enough runs for one to mean something.
"""

from __future__ import annotations

from pathlib import Path

from qplan.bench.report.metrics import grouped, success_by_optimal_length, success_curve, wilson
from qplan.bench.report.reference import canonical_domain, paper_planner, paper_value
from qplan.bench.report.style import line_style, look
from qplan.core.files import atomic_target
from qplan.core.records import RunResult

MIN_RUNS_FOR_BAND = 5
KINDS = {
    "success-vs-budget": "{domain}: share of runs that reached the goal within each WMQ budget B (a run solved "
                         "with W queries counts for every B ≥ W), with Wilson 95 % bands",
    "wmq-histogram": "{domain}: how many runs made each number of world-model queries; failed runs are counted "
                     "in the 'failed' bar",
    "success-by-length": "{domain}: success rate by the problem's optimal plan length, with Wilson 95 % intervals "
                         "and the number of runs per point",
    "tokens": "{domain}: mean prompt (solid) and completion (hatched) tokens per run, for the planners that call a "
              "model",
}


STARS = "; stars mark the paper's success at 20 WMQ for the planners run here"


def figure_caption(stem: str, reference: bool = False) -> str:
    """What the figure named ``stem`` shows (the HTML report's caption); the paper's stars are
    mentioned only when they were drawn (``--reference paper``)."""
    for kind, text in KINDS.items():
        if stem.endswith("-" + kind):
            return text.format(domain=stem[: -len(kind) - 1]) + (STARS if reference and kind == "success-vs-budget"
                                                                 else "")
    return stem.replace("-", " ").replace("_", " ")


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    # Text stays text in the SVG files: editable for a paper, searchable in tests.
    matplotlib.rcParams["svg.fonttype"] = "none"
    # A fixed salt gives the SVG's clip-path and marker ids the same names on every run
    # (matplotlib draws a random one per process otherwise), so a redrawn figure is the same file.
    matplotlib.rcParams["svg.hashsalt"] = "qplan"

    return plt


def _label(planner: str, model: str, n: int) -> str:
    return (planner if model == "-" else f"{planner} ({model})") + f", n={n}"


FORMATS = ("png", "svg")


def _save(fig, out: Path, name: str, formats: tuple[str, ...] = FORMATS) -> list[Path]:
    paths = [out / f"{name}.{kind}" for kind in formats]
    for path in paths:
        # Fixed metadata keeps the files identical from one run to the next; a temporary file
        # renamed into place keeps a full disk from leaving a 0-byte figure.
        with atomic_target(path) as tmp:
            fig.savefig(tmp, format=path.suffix[1:], dpi=110, bbox_inches="tight",
                        metadata={"Date": None} if path.suffix == ".svg" else None)
    return paths


def _legend(ax) -> None:
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, frameon=False)


def _integer_axis(axis) -> None:
    from matplotlib.ticker import MaxNLocator

    axis.set_major_locator(MaxNLocator(integer=True))


def write_plots(results: list[RunResult], out: Path, reference: bool = False,
                recorded: dict[str, list[tuple[int, float]]] | None = None,
                formats: tuple[str, ...] = FORMATS) -> list[Path]:
    """Every figure as each of ``formats``; the HTML page alone needs only the PNG files, and
    drawing the SVG too costs about as much again."""
    plt = _pyplot()
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    by_domain: dict[str, list[RunResult]] = {}
    for r in results:
        by_domain.setdefault(canonical_domain(r.domain), []).append(r)
    for domain, runs in sorted(by_domain.items()):
        groups = grouped(runs)
        slug = domain.replace("/", "_")
        written += _success_vs_budget(plt, out, slug, domain, groups, reference, recorded, formats)
        written += _histogram(plt, out, slug, domain, runs, groups, formats)
        written += _by_length(plt, out, slug, domain, groups, formats)
        written += _tokens(plt, out, slug, domain, groups, formats)
    return written


def _success_vs_budget(plt, out, slug, domain, groups, reference, recorded, formats=FORMATS) -> list[Path]:
    fig, ax = plt.subplots(figsize=(7.2, 4.2))
    top = max((r.budget or max(r.wmq for r in g) or 1) for g in groups.values() for r in g)
    drawn_paper: set[str] = set()
    for index, ((_, planner, model), group) in enumerate(groups.items()):
        style = look(planner)
        label = _label(planner, model, len(group))
        curve = success_curve(group, max_budget=top)
        # One more point half a query on, so the level at the last budget shows as a step too.
        xs = [0] + [b for b, _ in curve] + [top + 0.5]
        ys = [0.0] + [s for _, s in curve] + [curve[-1][1] if curve else 0.0]
        width = max(1.2, 3.0 - 0.6 * index)  # the first curves wider, so an equal later one shows on top
        ax.step(xs, ys, where="post", color=style.colour, linestyle=line_style(index), linewidth=width,
                label=label, alpha=0.9)
        every = max(1, len(xs) // 5)
        ax.plot(xs, ys, linestyle="none", marker=style.marker, color=style.colour, markersize=4,
                markevery=(index % every, every))
        if len(group) >= MIN_RUNS_FOR_BAND:
            wins = [round(s * len(group)) for s in ys]
            low, high = zip(*(wilson(w, len(group)) for w in wins), strict=True)
            ax.fill_between(xs, low, high, step="post", color=style.colour, alpha=0.12, linewidth=0)
        if reference:
            value = paper_value(domain, planner)
            key = paper_planner(planner)
            if value is not None and key not in drawn_paper:
                drawn_paper.add(key)
                ax.plot([20], [value.success], marker="*", markersize=13, color=style.colour,
                        markeredgecolor="black", linestyle="none", label=f"paper: {key} at 20 WMQ")
            points = (recorded or {}).get(planner) or (recorded or {}).get(key)
            if points and domain == "blocksworld":
                ax.plot([b for b, _ in points], [s for _, s in points], linestyle=(0, (2, 2)), linewidth=1,
                        color=style.colour, label=f"paper run: {key}")
    ax.set_xlabel("world-model query budget B")
    ax.set_ylabel("success rate (solved with WMQ ≤ B)")
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlim(0, max(top, 20 if reference else top) + 0.5)
    _integer_axis(ax.xaxis)
    ax.set_title(f"{domain}: success within budget")
    ax.grid(alpha=0.3)
    _legend(ax)
    paths = _save(fig, out, f"{slug}-success-vs-budget", formats)
    plt.close(fig)
    return paths


def _histogram(plt, out, slug, domain, runs, groups, formats=FORMATS) -> list[Path]:
    fig, ax = plt.subplots(figsize=(7.2, 4.2))
    budget = max((r.budget or 0) for r in runs) or max(r.wmq for r in runs) or 1
    failed_at = budget + 2  # a separate bar, one gap right of the largest budget
    count = len(groups)
    width = 0.8 / max(1, count)
    for index, ((_, planner, model), group) in enumerate(groups.items()):
        style = look(planner)
        tally: dict[int, int] = {}
        for r in group:
            x = min(r.wmq, budget) if r.success else failed_at
            tally[x] = tally.get(x, 0) + 1
        xs = sorted(tally)
        offset = (index - (count - 1) / 2) * width
        ax.bar([x + offset for x in xs], [tally[x] for x in xs], width=width, color=style.colour,
               edgecolor="black", linewidth=0.4, label=_label(planner, model, len(group)),
               hatch=["", "//", "..", "xx", "\\\\", "oo"][index % 6])
    ticks = sorted({0, *range(0, budget + 1, max(1, budget // 10)), budget})
    ax.set_xticks([*ticks, failed_at], [*map(str, ticks), "failed"])
    ax.set_xlim(-1, failed_at + 1)
    ax.set_xlabel("world-model queries of a solved run")
    ax.set_ylabel("runs")
    _integer_axis(ax.yaxis)
    ax.set_title(f"{domain}: WMQ per run")
    ax.grid(alpha=0.3, axis="y")
    _legend(ax)
    paths = _save(fig, out, f"{slug}-wmq-histogram", formats)
    plt.close(fig)
    return paths


def _by_length(plt, out, slug, domain, groups, formats=FORMATS) -> list[Path]:
    fig, ax = plt.subplots(figsize=(7.2, 4.2))
    lengths: set[int] = set()
    count = len(groups)
    for index, ((_, planner, model), group) in enumerate(groups.items()):
        points = success_by_optimal_length(group)
        if not points:
            continue
        style = look(planner)
        offset = (index - (count - 1) / 2) * 0.12  # side by side, so equal points do not hide each other
        xs = [n + offset for n, _, _ in points]
        ys = [s for _, s, _ in points]
        bounds = [wilson(round(s * k), k) for _, s, k in points]
        # Clamped: at 0 % and 100 % rounding can put a bound a hair past the rate itself.
        errors = [[max(0.0, y - lo) for y, (lo, _) in zip(ys, bounds, strict=True)],
                  [max(0.0, hi - y) for y, (_, hi) in zip(ys, bounds, strict=True)]]
        ax.errorbar(xs, ys, yerr=errors, color=style.colour, marker=style.marker, linestyle=line_style(index),
                    capsize=3, label=_label(planner, model, len(group)))
        lengths.update(n for n, _, _ in points)
    if lengths:
        ax.set_xlim(min(lengths) - 1, max(lengths) + 1)
        _integer_axis(ax.xaxis)
    ax.set_xlabel("optimal plan length")
    ax.set_ylabel("success rate")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(f"{domain}: success by optimal plan length" + ("" if lengths else " (no optimal lengths known)"))
    ax.grid(alpha=0.3)
    _legend(ax)
    paths = _save(fig, out, f"{slug}-success-by-length", formats)
    plt.close(fig)
    return paths


def _tokens(plt, out, slug, domain, groups, formats=FORMATS) -> list[Path]:
    using = [(key, group) for key, group in groups.items() if any(r.llm_calls for r in group)]
    if not using:
        return []
    fig, ax = plt.subplots(figsize=(7.2, 4.2))
    for index, ((_, planner, model), group) in enumerate(using):
        style = look(planner)
        prompt = sum(r.prompt_tokens for r in group) / len(group)
        completion = sum(r.completion_tokens for r in group) / len(group)
        ax.bar([index], [prompt], color=style.colour, edgecolor="black", linewidth=0.4,
               label=_label(planner, model, len(group)))
        ax.bar([index], [completion], bottom=[prompt], color=style.colour, alpha=0.45, hatch="//",
               edgecolor="black", linewidth=0.4)
    ax.set_xticks(range(len(using)), [planner for (_, planner, _), _ in using], rotation=20, fontsize=8)
    ax.set_ylabel("tokens per run (mean)")
    ax.set_title(f"{domain}: tokens per run (hatched: completion)")
    ax.grid(alpha=0.3, axis="y")
    _legend(ax)
    paths = _save(fig, out, f"{slug}-tokens", formats)
    plt.close(fig)
    return paths
