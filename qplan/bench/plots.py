"""Report figures with matplotlib (headless Agg), written as PNG and SVG."""

from __future__ import annotations

from pathlib import Path

from qplan.bench.metrics import grouped, success_by_optimal_length, success_curve
from qplan.bench.reference import PAPER, domain_family
from qplan.core.records import RunResult


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _label(planner: str, model: str) -> str:
    return planner if model == "-" else f"{planner} ({model})"


def _save(fig, out: Path, name: str) -> list[Path]:
    paths = [out / f"{name}.png", out / f"{name}.svg"]
    for path in paths:
        # Fixed metadata keeps the files identical from one run to the next.
        fig.savefig(path, dpi=110, bbox_inches="tight", metadata={"Date": None} if path.suffix == ".svg" else None)
    return paths


def write_plots(results: list[RunResult], out: Path, reference: bool = False,
                recorded: dict[str, list[tuple[int, float]]] | None = None) -> list[Path]:
    plt = _pyplot()
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    by_domain: dict[str, list[RunResult]] = {}
    for r in results:
        by_domain.setdefault(r.domain, []).append(r)
    for domain, runs in sorted(by_domain.items()):
        groups = grouped(runs)
        slug = domain.replace("/", "_")

        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        for (_, planner, model), group in groups.items():
            curve = success_curve(group)
            ax.plot([b for b, _ in curve], [s for _, s in curve], marker=".", label=_label(planner, model))
        if reference:
            family = domain_family(domain)
            for planner, points in sorted((recorded or {}).items()) if family == "blocksworld" else []:
                ax.plot([b for b, _ in points], [s for _, s in points], linestyle="--", alpha=0.6,
                        label=f"paper run: {planner}")
            for planner, (success, _) in sorted(PAPER.get(family, {}).items()):
                ax.plot([20], [success], marker="x", linestyle="none", markersize=8, label=f"paper: {planner}")
        ax.set_xlabel("world-model query budget")
        ax.set_ylabel("success rate")
        ax.set_ylim(0, 1.02)
        ax.set_title(f"{domain}: success within budget")
        ax.grid(alpha=0.3)
        ax.xaxis.get_major_locator().set_params(integer=True)
        ax.legend(fontsize=7, loc="upper left")
        written += _save(fig, out, f"{slug}-success-vs-budget")
        plt.close(fig)

        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        budget = max((r.budget or 0) for r in runs) or max(r.wmq for r in runs) or 1
        bins = range(0, budget + 2)
        for (_, planner, model), group in groups.items():
            capped = [min(r.wmq, budget) if r.success else budget for r in group]
            ax.hist(capped, bins=bins, histtype="step", linewidth=1.4, label=_label(planner, model))
        ax.set_xlabel(f"world-model queries (failures at {budget})")
        ax.set_ylabel("runs")
        ax.set_title(f"{domain}: WMQ per run")
        ax.legend(fontsize=7)
        written += _save(fig, out, f"{slug}-wmq-histogram")
        plt.close(fig)

        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        drawn = False
        for (_, planner, model), group in groups.items():
            points = success_by_optimal_length(group)
            if points:
                drawn = True
                ax.plot([n for n, _, _ in points], [s for _, s, _ in points], marker="o", label=_label(planner, model))
        ax.set_xlabel("optimal plan length")
        ax.set_ylabel("success rate")
        ax.set_ylim(0, 1.02)
        ax.set_title(f"{domain}: success by optimal plan length" + ("" if drawn else " (no optimal lengths known)"))
        if drawn:
            ax.legend(fontsize=7)
        written += _save(fig, out, f"{slug}-success-by-length")
        plt.close(fig)

        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        labels, prompt, completion = [], [], []
        for (_, planner, model), group in groups.items():
            labels.append(_label(planner, model))
            prompt.append(sum(r.prompt_tokens for r in group) / len(group))
            completion.append(sum(r.completion_tokens for r in group) / len(group))
        ax.bar(labels, prompt, label="prompt")
        ax.bar(labels, completion, bottom=prompt, label="completion")
        ax.set_ylabel("tokens per run (mean)")
        ax.set_title(f"{domain}: tokens per run")
        ax.tick_params(axis="x", rotation=30, labelsize=7)
        ax.legend(fontsize=7)
        written += _save(fig, out, f"{slug}-tokens")
        plt.close(fig)
    return written
