"""Where and how the methods of paradox studies fell, from the studies' own files.

Each study directory is the output of one ``python -m cart.experiments.snow_grass`` run (what
``benchmarks/paradox.py`` drives). Per study and method, every fall
(:func:`cart.eval.paradox.fall_anatomy`: the look/feel surface, decisions into the visit, the
command at the fall, the highest alpha over the visit and over the ``before`` decisions before
it) and the falls per surface. Across studies of the same held-out seeds (e.g. the two
directions of one paradox, whose courses share every tile but the paradox ones, or two training
seeds' models), the trials that are one run in both (:func:`cart.eval.paradox.same_run`), the
falls among them (events a pooled count takes twice) and the mean share of a trial the other study
repeats from its start (``shared_prefix``).
Where a study was run with ``record=mcap`` (its ``recordings/``), each fall's last ``window``
seconds before the fall and the last 0.2 s, beside every other method's run on the same visit at
the same time into it (``cart.logs.motion_trace``): was anything different before the fall?

    python benchmarks/paradox_falls.py studies=DIR[,DIR...] [before=5] [window=2] [result=STEM] [figure=PNG]

Writes benchmarks/results/STEM.json (default paradox_falls) and, where there are recorded falls, a
figure of each one's trunk pitch beside the other methods' (docs/STEM.png unless ``figure=``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from command_line import rerun_command
from evaluation_bench import ROOT, check_stem, number_list, run, split_arg, write_result
from matplotlib.figure import Figure
from paradox_replicates import study_rows

from cart.errors import ConfigError
from cart.eval import paradox
from cart.logs.motion_trace import MotionTrace, motion_stats, read_motion

ONSET_S = 0.2  # the fall itself: the last stretch before the trial ends
PLOT_S = 4.0  # the figure's stretch before each fall


def visit_times(trace: MotionTrace) -> dict[tuple[str, int], tuple[float, float]]:
    """(surface, k) -> the visit's entry time and its exit time (or the trace's end), s."""
    ends = [*trace.decision_t[1:], trace.t[-1]]
    return {(s, k): (float(trace.decision_t[i]), float(ends[j - 1]))
            for s, k, i, j in paradox.surface_runs(list(trace.surfaces))}


def fall_traces(study: Path, falls: dict[str, list[dict]], window: float, curves: list | None = None) -> list[dict]:
    """Each recorded fall: the faller's motion over the ``window`` s before the fall's last
    ``ONSET_S`` and over that last stretch, and every other recorded method's on the same visit at
    the same times into it (None where it had left the tile by then). ``curves`` collects, per fall,
    each method's pitch over the ``PLOT_S`` s before, on the time to the fall, for the figure."""
    recordings = study / "recordings"
    out = []
    for method, rows in falls.items():
        for fall in rows:
            path = recordings / f"compare-{method}-seed{fall['seed']}.mcap"
            if not path.is_file():
                continue
            faller = read_motion(path)
            visit = (fall["surface"], fall["visit"])
            entered, end = visit_times(faller)[visit]
            into = end - entered
            entry = {"method": method, "seed": fall["seed"], "surface": fall["surface"], "fall_s_into_visit": into,
                     "before": {}, "onset": {}}
            others = sorted(recordings.glob(f"compare-*-seed{fall['seed']}.mcap"))
            pitch: dict[str, tuple] = {}
            for other in others:
                name = other.name[len("compare-"):-len(f"-seed{fall['seed']}.mcap")]
                trace = faller if name == method else read_motion(other)
                visits = visit_times(trace)
                if visit not in visits:
                    continue
                start, stop = visits[visit]
                at = start + into  # the fall's time into the visit, on this run's clock
                fits = at <= stop + 1e-9  # still on the tile then
                entry["before"][name] = motion_stats(trace, at - ONSET_S - window, at - ONSET_S) if fits else None
                entry["onset"][name] = motion_stats(trace, at - ONSET_S, at + 1e-9) if fits else None
                s = (trace.t >= max(start, at - PLOT_S)) & (trace.t <= min(stop, at))
                pitch[name] = (trace.t[s] - at, trace.pitch[s])
            out.append(entry)
            if curves is not None:
                curves.append((f"{method} fell: {study.name}, {fall['seed']}, {fall['surface']}", method, pitch))
    return out


def plot(path: Path, curves: list) -> None:
    """One panel per recorded fall: each method's trunk pitch on the time to the fall (0), on the
    same visit; a colour per method, the faller's line the thicker."""
    cols = min(4, len(curves))
    rows = -(-len(curves) // cols)
    names = sorted({name for _, _, pitch in curves for name in pitch})
    colour = {name: f"C{i}" for i, name in enumerate(names)}
    fig = Figure(figsize=(3.2 * cols, 2.4 * rows))
    for i, (title, faller, pitch) in enumerate(curves):
        ax = fig.add_subplot(rows, cols, i + 1)
        for name, (t, p) in sorted(pitch.items()):
            ax.plot(t, p, color=colour[name], lw=1.6 if name == faller else 0.8, label=name)
        ax.set_xlim(-PLOT_S, 0.05)
        ax.set_ylim(-0.2, 0.6)
        ax.set_title(title, fontsize=7)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
        if i % cols == 0:
            ax.set_ylabel("pitch (rad)", fontsize=7)
        if i >= len(curves) - cols:
            ax.set_xlabel("time to the fall (s)", fontsize=7)
    fig.legend(*fig.axes[0].get_legend_handles_labels(), loc="upper right", fontsize=7)
    fig.tight_layout(rect=(0, 0, 0.93, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)


def main(argv: list[str]) -> dict:
    studies_arg, argv = split_arg(argv, "studies", "")
    before_text, argv = split_arg(argv, "before", "5")
    window_text, argv = split_arg(argv, "window", "2")
    stem, argv = split_arg(argv, "result", "paradox_falls")
    check_stem("result=", stem)
    figure_text, argv = split_arg(argv, "figure", "")
    figure = Path(figure_text) if figure_text else ROOT / "docs" / f"{stem}.png"
    if argv:
        raise ConfigError(f"{argv[0]}: unknown argument; allowed: studies=, before=, window=, result=, figure=")
    before, window = number_list("before", before_text)[0], number_list("window", window_text)[0]
    if before < 1 or before != int(before) or window <= 0:
        raise ConfigError(f"before={before_text} window={window_text}: before a whole number >= 1, window > 0 (s)")
    paths = [Path(p) for p in studies_arg.split(",") if p]
    if not paths or len({p.resolve() for p in paths}) != len(paths):
        raise ConfigError(f"studies={studies_arg!r}: one or more different study directories, comma-separated")
    loaded = [study_rows(p) for p in paths]
    for path, (_, by_method) in zip(paths, loaded, strict=True):
        if not all("surface_profile" in r for rows in by_method.values() for r in rows):
            raise ConfigError(f"studies: {path} has no profiles.csv row for every trial (a study of an older "
                              f"version); rerun it")
    studies, curves = [], []
    for path, (result, by_method) in zip(paths, loaded, strict=True):
        falls = {m: [{"seed": r["seed"], **paradox.fall_anatomy(r, int(before))} for r in rows if r["fell"]]
                 for m, rows in by_method.items()}
        by_surface = {m: {s: sum(f["surface"] == s for f in fs) for s in sorted({f["surface"] for f in fs})}
                      for m, fs in falls.items()}
        studies.append({"dir": str(path), "terrain": result["terrain"], "trials": {m: len(r) for m, r in
                                                                                  by_method.items()},
                        "falls": falls, "falls_by_surface": by_surface,
                        "traces": fall_traces(path, falls, window, curves)})
    shared = []
    for i in range(len(loaded)):
        for j in range(i + 1, len(loaded)):
            a, b = loaded[i][1], loaded[j][1]
            runs, falls, prefix = {}, {}, {}
            for method in sorted(a.keys() & b.keys()):
                theirs = {r["seed"]: r for r in b[method]}
                both = [(r, theirs[r["seed"]]) for r in a[method] if r["seed"] in theirs]
                same = [r for r, o in both if paradox.same_run(r, o)]
                runs[method], falls[method] = len(same), sum(r["fell"] for r in same)
                prefix[method] = float(np.mean([paradox.common_prefix(r, o) / len(r["surface_profile"])
                                                for r, o in both])) if both else None
            shared.append({"studies": [i, j], "same_runs": runs, "same_run_falls": falls, "shared_prefix": prefix})
    out = {"command": rerun_command("benchmarks/paradox_falls.py",
                                    [f"studies={studies_arg}", f"before={before_text}", f"window={window_text}",
                                     f"result={stem}", *([f"figure={figure_text}"] if figure_text else [])]),
           "before": int(before), "window_s": window, "onset_s": ONSET_S, "studies": studies, "shared_falls": shared}
    if curves:
        plot(figure, curves)
        out["figure"] = str(figure.relative_to(ROOT) if figure.is_relative_to(ROOT) else figure)
    return write_result(stem, out)


if __name__ == "__main__":
    run(main)
