#!/usr/bin/env python3
"""Figures of `otsv report`, drawn with matplotlib (Debian's python3-matplotlib).

    scripts/plots.py --out REPORT_DIR --input KIND DIR [--input KIND DIR ...]

KIND is the eval kind `otsv report` detected for the result folder DIR (klt_bench,
pathfollow_sim, pathfollow_grief, pathfollow_corridor, doors, person, other). Writes REPORT_DIR/figures/*.png
and REPORT_DIR/figures.json = {"figures": [{"kind", "file", "title", "caption",
"command", "sources"}], "warnings": [...]}, which `otsv report` embeds in the page.

Exit status: 0 done; 3 matplotlib is not installed (nothing written; the report says the
plots were skipped); 1 any other failure (one "plots.py: error: ..." line).

Each figure names the command and the data that made it: the summary's config.command
when the eval recorded it, else the config's key=value pairs.
"""
import argparse
import csv
import json
import math
import os
import struct
import sys
import tempfile

# Table 3.1 of the dissertation (accuracy / repeatability / max error, metres) for the
# scenarios whose table_3_1.csv came without the reference columns.
TABLE_3_1 = {
    ("lab", "combination"): (0.14, 0.08, 0.23), ("lab", "vision_only"): (0.30, 0.18, 0.45),
    ("parking", "combination"): (0.60, 0.55, 1.20), ("parking", "vision_only"): (0.77, 0.74, 1.20),
    ("rough", "combination"): (1.47, 0.66, 1.76), ("rough", "vision_only"): (3.87, 1.85, 5.68),
}
VARIANT_COLORS = {"combination": "tab:blue", "vision_only": "tab:orange", "teach": "black"}
TRACKER_STYLE = {  # (colour, line style) of the KLT benchmark's trackers
    "ours": ("tab:blue", "-"), "opencv": ("tab:red", "-"), "ours_mean_std": ("tab:green", "--"),
    "ours_no_gain": ("tab:gray", ":"), "ours_a22_pyramid": ("tab:purple", "--"),
}


class PlotError(Exception):
    pass


def read_csv(path):
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError as e:
        raise PlotError(f"{path}: {e.strerror}") from e


def num(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return math.nan
    return v


def read_summary(folder):
    path = os.path.join(folder, "summary.json")
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        raise PlotError(f"{path}: {e}") from e


def command_text(summary):
    config = summary.get("config", {})
    if isinstance(config.get("command"), str):
        return config["command"]
    pairs = [f"{k}={v}" for k, v in config.items()
             if not isinstance(v, (dict, list)) and k != "command"]
    return "config: " + ", ".join(pairs)


class Figures:
    """Collects the figures and the manifest entries."""

    def __init__(self, out_dir, plt):
        self.out_dir = out_dir
        self.fig_dir = os.path.join(out_dir, "figures")
        os.makedirs(self.fig_dir, exist_ok=True)
        self.plt = plt
        self.entries = []
        self.warnings = []

    def save(self, fig, name, kind, title, caption, sources):
        rel = f"figures/{name}.png"
        final = os.path.join(self.out_dir, rel)
        # Written to a temporary name and renamed, like every other output.
        fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".png", dir=self.fig_dir)
        os.close(fd)
        fig.savefig(tmp, dpi=110, bbox_inches="tight", format="png")
        self.plt.close(fig)
        os.replace(tmp, final)
        with open(final, "rb") as f:
            width_px, height_px = struct.unpack(">II", f.read(24)[16:24])  # the PNG IHDR chunk
        self.entries.append({
            "kind": kind, "file": rel, "title": title, "caption": caption,
            "width_px": width_px, "height_px": height_px,
            "command": [command_text(s) for _, s in sources],
            "sources": [d for d, _ in sources],
        })

    def warn(self, text):
        self.warnings.append(text)
        print(f"plots.py: warning: {text}", file=sys.stderr)


def safe_name(text):
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in text)


# ---- path following in the simulator (Table 3.1, Fig. 3.8/3.11, Fig. 3.17a) ----------

def offsets_of(summary):
    c = summary.get("config", {})
    return (float(c.get("start_offset_lateral_m", 0) or 0), float(c.get("start_offset_heading_deg", 0) or 0),
            float(c.get("start_offset_along_m", 0) or 0))


def plot_table_3_1(figs, inputs):
    """Ours beside the dissertation's Table 3.1: accuracy and repeatability per scenario and variant."""
    rows, sources = [], []
    for folder, summary in inputs:
        if offsets_of(summary) != (0.0, 0.0, 0.0):
            continue  # the sensitivity runs start off the path on purpose
        table = read_csv(os.path.join(folder, "table_3_1.csv"))
        sources.append((folder, summary))
        for r in table:
            key = (r.get("scenario", ""), r.get("variant", ""))
            ref = (num(r.get("dissertation_accuracy_m")), num(r.get("dissertation_repeatability_m")))
            if math.isnan(ref[0]) and key in TABLE_3_1:
                ref = TABLE_3_1[key][:2]
            rows.append((f"{key[0] or os.path.basename(folder)}\n{key[1]}", num(r["accuracy_m"]),
                         num(r["repeatability_m"]), ref[0], ref[1]))
    if not rows:
        return
    plt = figs.plt
    fig, axes = plt.subplots(1, 2, figsize=(max(6.0, 1.6 * len(rows) + 2), 3.6))
    x = range(len(rows))
    w = 0.38
    for ax, col, title in ((axes[0], 1, "accuracy (RMS final error), m"), (axes[1], 2, "repeatability (std), m")):
        ours = [r[col] for r in rows]
        ref = [r[col + 2] for r in rows]
        ax.bar([i - w / 2 for i in x], ours, w, label="ours (simulator)", color="tab:blue")
        ax.bar([i + w / 2 for i in x], [0 if math.isnan(v) else v for v in ref], w,
               label="dissertation (Table 3.1)", color="tab:gray")
        for i, v in enumerate(ours):
            ax.annotate(f"{v:.2f}", (i - w / 2, v), ha="center", va="bottom", fontsize=7)
        for i, v in enumerate(ref):
            if not math.isnan(v):
                ax.annotate(f"{v:.2f}", (i + w / 2, v), ha="center", va="bottom", fontsize=7)
        ax.set_xticks(list(x))
        ax.set_xticklabels([r[0] for r in rows], fontsize=8)
        ax.set_title(title, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    for ax in axes:
        ax.set_ylim(0, ax.get_ylim()[1] * 1.08)  # room for the value labels
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=8, bbox_to_anchor=(0.5, -0.13))
    figs.save(fig, "pathfollow_table_3_1", "pathfollow_sim", "Table 3.1: ours beside the dissertation",
              "Accuracy sqrt(mean |x_i - x_gt|^2) and repeatability sqrt(mean |x_i - mu|^2) of the "
              "final positions (Sec. 3.4.4); grey bars are the dissertation's numbers on the real robot.",
              sources)


def read_runs(path, x_col, y_col):
    """{(variant, run): ([x...], [y...])} from a per-run CSV (paths.csv, error_vs_distance.csv)."""
    runs = {}
    for r in read_csv(path):
        xs, ys = runs.setdefault((r["variant"], r["run"]), ([], []))
        xs.append(num(r[x_col]))
        ys.append(num(r[y_col]))
    return runs


def runs_or_warn(figs, folder, name, x_col, y_col, what):
    runs = read_runs(os.path.join(folder, name), x_col, y_col)
    if not runs:
        figs.warn(f"{folder}/{name}: no rows; {what} not drawn")
    return runs


def plot_paths(figs, folder, summary):
    """Taught and replayed paths seen from above (Fig. 3.8 and 3.11, top)."""
    runs = runs_or_warn(figs, folder, "paths.csv", "x_m", "y_m", "paths")
    if not runs:
        return
    plt = figs.plt
    fig, ax = plt.subplots(figsize=(6.0, 5.0))
    labelled = set()
    for (variant, run), (xs, ys) in sorted(runs.items(), key=lambda kv: kv[0][0] != "teach"):
        teach = variant == "teach"
        label = None if variant in labelled else ("taught" if teach else f"replay, {variant}")
        labelled.add(variant)
        ax.plot(xs, ys, color=VARIANT_COLORS.get(variant, None), lw=2.2 if teach else 1.0,
                alpha=1.0 if teach else 0.75, label=label, zorder=3 if teach else 2)
        if teach:
            ax.plot(xs[0], ys[0], "o", color="black", ms=6)
            ax.plot(xs[-1], ys[-1], "s", color="black", ms=6)
        else:
            ax.plot(xs[-1], ys[-1], "x", color=VARIANT_COLORS.get(variant, "k"), ms=6)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    scenario = summary.get("config", {}).get("scenario", os.path.basename(folder))
    ax.set_title(f"{scenario}: taught and replayed paths from above", fontsize=10)
    figs.save(fig, f"pathfollow_paths_{safe_name(os.path.basename(os.path.normpath(folder)))}", "pathfollow_sim",
              f"Paths from above, {scenario}",
              "Ground-truth positions of the teach run (black; circle: start, square: end) and of every "
              "replay (x: where it stopped), as in Fig. 3.8 and 3.11 (top).", [(folder, summary)])


def plot_error_vs_distance(figs, folder, summary):
    """Distance to the taught path against distance travelled (Fig. 3.8 and 3.11, bottom)."""
    runs = runs_or_warn(figs, folder, "error_vs_distance.csv", "distance_m", "path_error_m", "error against distance")
    if not runs:
        return
    plt = figs.plt
    fig, ax = plt.subplots(figsize=(6.5, 3.2))
    labelled = set()
    for (variant, run), (d, e) in sorted(runs.items()):
        ax.plot(d, e, color=VARIANT_COLORS.get(variant), lw=1.0, alpha=0.8,
                label=None if variant in labelled else variant)
        labelled.add(variant)
    ax.set_xlabel("distance travelled (m)")
    ax.set_ylabel("distance to taught path (m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    scenario = summary.get("config", {}).get("scenario", os.path.basename(folder))
    ax.set_title(f"{scenario}: error against distance", fontsize=10)
    figs.save(fig, f"pathfollow_error_{safe_name(os.path.basename(os.path.normpath(folder)))}", "pathfollow_sim",
              f"Error against distance, {scenario}",
              "Each replay's distance to the taught path every 0.5 m travelled (Fig. 3.8 and 3.11, bottom).",
              [(folder, summary)])


def plot_sensitivity(figs, inputs):
    """Fig. 3.17a: distance to the path from lateral start offsets, when several offsets ran."""
    by_scenario = {}
    for folder, summary in inputs:
        by_scenario.setdefault(summary.get("config", {}).get("scenario", ""), []).append((folder, summary))
    for scenario, group in sorted(by_scenario.items()):
        offsets = {offsets_of(s) for _, s in group}
        if len(offsets) < 2:
            continue
        plt = figs.plt
        fig, ax = plt.subplots(figsize=(6.5, 3.4))
        cmap = plt.get_cmap("viridis")
        group.sort(key=lambda fs: offsets_of(fs[1]))
        for i, (folder, summary) in enumerate(group):
            lateral, heading, along = offsets_of(summary)
            runs = read_runs(os.path.join(folder, "error_vs_distance.csv"), "distance_m", "path_error_m")
            color = cmap(i / max(1, len(group) - 1))
            label = f"{lateral:g} m, {heading:g} deg" + (f", {along:g} m ahead" if along else "")
            for k, (_, (d, e)) in enumerate(sorted(runs.items())):
                ax.plot(d, e, color=color, lw=1.2, label=label if k == 0 else None)
        ax.set_xlabel("distance travelled (m)")
        ax.set_ylabel("distance to taught path (m)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, title="start offset, heading", title_fontsize=8)
        ax.set_title(f"{scenario}: sensitivity to the initial location (Fig. 3.17a)", fontsize=10)
        figs.save(fig, f"pathfollow_sensitivity_{safe_name(scenario)}", "pathfollow_sim",
                  f"Initial-offset sensitivity, {scenario}",
                  "Replays started off the taught start by a lateral offset, heading turned back "
                  "towards the path (scripts/pathfollow_sensitivity); the dissertation halves the "
                  "error after about 20 m.", group)


# ---- GRIEF turn direction --------------------------------------------------------------

def plot_grief(figs, folder, summary):
    rows = read_csv(os.path.join(folder, "grief_sets.csv"))
    sets = sorted({r["set"] for r in rows}, key=lambda s: (s == "all", s))
    methods = []
    for r in rows:
        if r["method"] not in methods:
            methods.append(r["method"])
    if not rows:
        figs.warn(f"{folder}/grief_sets.csv: no rows; GRIEF figure not drawn")
        return
    value = {(r["set"], r["method"]): r for r in rows}
    plt = figs.plt
    fig, axes = plt.subplots(1, 2, figsize=(max(7.0, 1.5 * len(sets) + 4), 3.6))
    w = 0.8 / max(1, len(methods))
    for ax, col, title in ((axes[0], "turn_direction_accuracy", "turn direction accuracy"),
                           (axes[1], "dont_turn_share", "share of still pairs: don't turn")):
        for mi, m in enumerate(methods):
            ys = [num(value.get((s, m), {}).get(col)) for s in sets]
            label = m + (" (baseline)" if m == "histogram" else "")
            ax.bar([i + (mi - (len(methods) - 1) / 2) * w for i in range(len(sets))],
                   [0 if math.isnan(y) else y for y in ys], w, label=label,
                   hatch="//" if m == "histogram" else None)
        for i, st in enumerate(sets):
            if all(math.isnan(num(value.get((st, m), {}).get(col))) for m in methods):
                ax.text(i, 0.05, "no such pairs", ha="center", fontsize=7, color="gray", rotation=90)
        ax.set_xticks(range(len(sets)))
        ax.set_xticklabels(sets, fontsize=7, rotation=15)
        ax.set_ylim(0, 1.05)
        ax.set_title(title, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(methods), fontsize=8, bbox_to_anchor=(0.5, -0.2))
    figs.save(fig, f"grief_turn_{safe_name(os.path.basename(os.path.normpath(folder)))}", "pathfollow_grief",
              "GRIEF: funnel-lane turn direction beside the baseline",
              "Share of place pairs with a known turn whose funnel-lane decision turns the right way, per "
              "set and correspondence method; 'histogram' is the SIFT histogram-voting baseline.",
              [(folder, summary)])


# ---- KLT benchmark ---------------------------------------------------------------------

def plot_klt(figs, folder, summary):
    rows = read_csv(os.path.join(folder, "conditions.csv"))
    curves, others = {}, {}
    for r in rows:
        if r["gain"] != "ramp" and num(r["bias"]) == 0:
            curves.setdefault(r["tracker"], []).append((num(r["gain"]), num(r["survival"])))
        else:
            label = ("vignetting ramp" if r["gain"] == "ramp"
                     else f"a = {num(r['gain']):g}, b = {num(r['bias']):+g}")
            key = (math.inf if r["gain"] == "ramp" else num(r["gain"]), num(r["bias"]), label)
            others.setdefault(key, {})[r["tracker"]] = num(r["survival"])
    if not curves:
        figs.warn(f"{folder}/conditions.csv: no bias-0 rows; KLT figure not drawn")
        return
    plt = figs.plt
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.6), gridspec_kw={"width_ratios": [3, 2]})
    ax = axes[0]
    for tracker, pts in curves.items():
        pts.sort()
        color, style = TRACKER_STYLE.get(tracker, (None, "-"))
        ax.plot([p[0] for p in pts], [p[1] for p in pts], style, marker="o", ms=3.5, color=color,
                lw=2.0 if tracker in ("ours", "opencv") else 1.0, label=tracker)
    ax.set_xscale("log")
    gains = sorted({p[0] for pts in curves.values() for p in pts})
    ax.set_xticks(gains)
    ax.set_xticklabels([f"{g:g}" for g in gains])
    ax.minorticks_off()
    ax.set_xlabel("brightness gain a (J' = a J)")
    ax.set_ylabel("survival within 1 px")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("survival against brightness gain", fontsize=10)
    ax = axes[1]
    conds = sorted(others)
    trackers = [t for t in curves if t in ("ours", "opencv", "ours_mean_std")]
    w = 0.8 / max(1, len(trackers))
    for ti, t in enumerate(trackers):
        ax.barh([i + (ti - (len(trackers) - 1) / 2) * w for i in range(len(conds))],
                [others[c].get(t, 0) for c in conds], w, label=t, color=TRACKER_STYLE.get(t, (None,))[0])
    ax.set_yticks(range(len(conds)))
    ax.set_yticklabels([c[2] for c in conds], fontsize=7)
    ax.invert_yaxis()
    ax.legend(fontsize=7, loc="lower left")
    ax.set_xlim(0, 1.02)
    ax.set_xlabel("survival within 1 px")
    ax.set_title("with a bias, and the vignetting ramp", fontsize=10)
    ax.grid(axis="x", alpha=0.3)
    source = summary.get("config", {}).get("source", "")
    figs.save(fig, f"klt_survival_{safe_name(os.path.basename(os.path.normpath(folder)))}", "klt_bench",
              f"KLT survival, ours against OpenCV ({source} images)",
              "Fraction of features reported tracked and within 1 px of the known position after a known "
              "warp and brightness change (Sec. 3.2, App. A); OpenCV is cv::calcOpticalFlowPyrLK with "
              "the same window and pyramid.", [(folder, summary)])


# ---- door detection (Ch. 5, issue 5) ---------------------------------------------------
# The door eval's files: roc_<method>.csv (threshold, detection_rate_iou50, fp_per_image_iou50,
# and the same at IoU 0.3), table_5_1.csv, ablation.csv (name, cues, eer) and
# ablation_roc.csv (curve, false_positive_rate, true_positive_rate; curve = ablation.csv's
# name), candidates_roc.csv (every candidate scored by all cues), convergence.csv,
# examples.csv (file, method, image, tp, fp, missed) with examples/*.png, and the corridor
# drive's trials.csv.

# Sec. 5.9's text: "detects 90% of the doors with a false positive rate of 0.07 non-doors per
# image (on average) by MCMC and 86% of the doors with a false positive rate of 0.09 ... by
# DDMCMC" (477 test images).
DISSERTATION_DOOR_POINTS = {"mcmc": (0.07, 0.90), "ddmcmc": (0.09, 0.86)}
# Table 5.1 (true and false positives of 462 labelled doors on 477 test images).
DISSERTATION_TABLE_5_1 = {"mcmc": (430, 30), "ddmcmc": (407, 33), "adaboost": (392, 31)}
DISSERTATION_DOORS, DISSERTATION_DOOR_IMAGES = 462, 477
# Fig. 5.23's text: "the EERs of K5, K6, K7 are almost same (0.05)" (its K's are its own cue
# sets, ordered by its Adaboost weights, Fig. 5.21; the text gives no other EER).
DISSERTATION_EER = {"K5": 0.05, "K6": 0.05, "K7": 0.05}
DOOR_METHOD_STYLE = {"adaboost": ("tab:green", "-"), "mcmc": ("tab:orange", "-"), "ddmcmc": ("tab:blue", "-"),
                     "ddmcmc_90": ("tab:purple", "--"), "ddmcmc_uncalibrated": ("tab:red", "-")}


def read_optional_csv(figs, path, columns, what):
    """The rows of `path`; None when it is absent, or (with a warning) lacks one of `columns`."""
    if not os.path.exists(path):
        return None
    rows = read_csv(path)
    for col in columns:
        if rows and col not in rows[0]:
            figs.warn(f"{path}: no column '{col}'; {what} not drawn")
            return None
    return rows


def base_name(folder):
    return os.path.basename(os.path.normpath(folder))


def pick(columns, *needles):
    for needle in needles:
        for c in columns:
            if needle in c.lower():
                return c
    return None


def read_door_roc(figs, folder, method):
    """[(fp per image, detection rate)] at IoU 0.5 from roc_<method>.csv; None when absent."""
    path = os.path.join(folder, f"roc_{method}.csv")
    if not os.path.exists(path):
        return None
    rows = read_csv(path)
    if not rows:
        figs.warn(f"{path}: no rows; not drawn")
        return None
    cols = rows[0].keys()
    x = "fp_per_image_iou50" if "fp_per_image_iou50" in cols else pick(cols, "fp_per_image", "fppi")
    y = "detection_rate_iou50" if "detection_rate_iou50" in cols else pick(cols, "detection_rate", "recall")
    if x is None or y is None:
        figs.warn(f"{path}: no fp_per_image_iou50 or detection_rate_iou50 column; not drawn")
        return None
    return sorted((num(r[x]), num(r[y])) for r in rows)


def door_operating_points(folder):
    """{method: (fp per image, detection rate)} at the operating threshold, from table_5_1.csv."""
    path = os.path.join(folder, "table_5_1.csv")
    out = {}
    if os.path.exists(path):
        for r in read_csv(path):
            gt, images = num(r.get("gt_doors")), num(r.get("images"))
            if gt > 0 and images > 0:
                out[r.get("method", "")] = (num(r.get("false_positive")) / images, num(r.get("true_positive")) / gt)
    return out


def draw_door_rocs(ax, curves, ours):
    for method, pts in curves:
        color, style = DOOR_METHOD_STYLE.get(method, (None, "-"))
        ax.plot([p[0] for p in pts], [p[1] for p in pts], style, color=color, lw=1.5, label=method)
        if method in ours:
            ax.plot(*ours[method], "o", color=color, ms=5, mec="black", mew=0.6)
    ax.set_xlabel("false positives per image")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)


def plot_door_methods_roc(figs, folder, summary):
    """Fig. 5.18: detection ROC of Adaboost, MCMC and DDMCMC with the dissertation's points."""
    curves = [(m, pts) for m in ("adaboost", "mcmc", "ddmcmc", "ddmcmc_90")
              if (pts := read_door_roc(figs, folder, m))]
    if not curves:
        return
    ours = door_operating_points(folder)
    table = os.path.join(folder, "table_5_1.csv")
    no_doors = os.path.exists(table) and all(num(r.get("gt_doors")) == 0 for r in read_csv(table))
    plt = figs.plt
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.8))
    for k, ax in enumerate(axes):
        draw_door_rocs(ax, curves, ours)
        for method, (x, y) in DISSERTATION_DOOR_POINTS.items():
            color = DOOR_METHOD_STYLE[method][0]
            ax.plot(x, y, "*", color=color, ms=12, mec="black", mew=0.6,
                    label=f"dissertation {method} ({y:.2f} at {x:.2f}, Sec. 5.9)" if k == 0 else None)
        tp, fp = DISSERTATION_TABLE_5_1["adaboost"]
        ax.plot(fp / DISSERTATION_DOOR_IMAGES, tp / DISSERTATION_DOORS, "*", color=DOOR_METHOD_STYLE["adaboost"][0],
                ms=12, mec="black", mew=0.6,
                label=f"dissertation adaboost ({tp / DISSERTATION_DOORS:.2f} at "
                      f"{fp / DISSERTATION_DOOR_IMAGES:.2f}, Table 5.1)" if k == 0 else None)
    axes[0].set_ylabel("detection rate (IoU >= 0.5)")
    axes[0].set_title("whole range", fontsize=9)
    axes[1].set_xlim(0, 0.3)
    axes[1].set_title("up to 0.3 false positives per image", fontsize=9)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=4, fontsize=7, bbox_to_anchor=(0.5, 0.0), frameon=False)
    figs.save(fig, f"doors_roc_methods_{folder_name(folder)}", "doors",
              f"Fig. 5.18: door detection ROC, Adaboost, MCMC and DDMCMC ({base_name(folder)})",
              "Detection rate (a labelled door matched at IoU >= 0.5) against false positives per image as the "
              "score threshold moves; dots: our operating threshold (table_5_1.csv); stars: the dissertation's "
              "operating points (Sec. 5.9's text for MCMC and DDMCMC, Table 5.1 for Adaboost) on its 477 "
              "real test images." + (" This folder's images have no labelled doors: only the false positives "
                                     "per image tell anything." if no_doors else ""), [(folder, summary)])


def plot_door_calibration_roc(figs, folder, summary):
    """Fig. 5.19: DDMCMC with and without the camera calibration."""
    cal, uncal = read_door_roc(figs, folder, "ddmcmc"), read_door_roc(figs, folder, "ddmcmc_uncalibrated")
    if not cal or not uncal:
        return
    plt = figs.plt
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    draw_door_rocs(ax, [("ddmcmc", cal), ("ddmcmc_uncalibrated", uncal)], door_operating_points(folder))
    ax.set_ylabel("detection rate (IoU >= 0.5)")
    ax.legend(fontsize=7, loc="lower right")
    figs.save(fig, f"doors_roc_calibration_{folder_name(folder)}", "doors",
              f"Fig. 5.19: DDMCMC calibrated against uncalibrated ({base_name(folder)})",
              "roc_ddmcmc.csv (with the floor calibration of Sec. 5.2: the width and ratio cues f1, f2 in metres) "
              "against roc_ddmcmc_uncalibrated.csv (their uncalibrated variants, with the weights trained for "
              "them); dots: the operating threshold. The dissertation: the calibrated system reaches a higher "
              "detection rate at a lower false positive rate.", [(folder, summary)])


def is_combination(name):
    return len(name) > 1 and name[0] == "K" and name[1:].isdigit()


def read_ablation_rocs(figs, folder):
    """{curve: [(false positive rate, true positive rate)]} from ablation_roc.csv, in file order."""
    rows = read_optional_csv(figs, os.path.join(folder, "ablation_roc.csv"),
                             ("curve", "false_positive_rate", "true_positive_rate"), "the cue ROC curves")
    if rows is None:
        return {}
    curves = {}
    for r in rows:
        curves.setdefault(r["curve"], []).append((num(r["false_positive_rate"]), num(r["true_positive_rate"])))
    return {k: sorted(v) for k, v in curves.items()}


def ablation_eers(folder):
    path = os.path.join(folder, "ablation.csv")
    return {r["name"]: (r.get("cues", ""), num(r.get("eer"))) for r in read_csv(path)} if os.path.exists(path) else {}


def plot_cue_rocs(figs, folder, summary):
    """Fig. 5.20 (each cue alone against all cues) and Fig. 5.22 (the combinations K1..Kn)."""
    curves = read_ablation_rocs(figs, folder)
    if not curves:
        return
    eers = ablation_eers(folder)
    plt = figs.plt
    rows = read_optional_csv(figs, os.path.join(folder, "candidates_roc.csv"),
                             ("false_positive_rate", "true_positive_rate"), "the all-cues curve")
    allc = sorted((num(r["false_positive_rate"]), num(r["true_positive_rate"])) for r in rows) if rows else None
    for combos, name, title, caption in (
            (False, "single_cues", "Fig. 5.20: ROC of each cue alone",
             "Candidate-level ROC (true positive rate against false positive rate over the scored door "
             "candidates) of a detector with a single cue, beside all cues combined (black, candidates_roc.csv); "
             "the legend gives each curve's EER (ablation.csv)."),
            (True, "combinations", "Fig. 5.22: ROC of the cue combinations K1..Kn",
             "Candidate-level ROC of the combinations (K1: the first cue by Adaboost weight, each next K adds "
             "the next cue; ablation.csv lists them); the legend gives each EER. The dissertation's K's are "
             "its own cue sets (its Fig. 5.21).")):
        chosen = [(k, v) for k, v in curves.items() if is_combination(k) == combos]
        if not chosen:
            continue
        fig, ax = plt.subplots(figsize=(6.0, 4.4))
        cmap = plt.get_cmap("tab20" if len(chosen) > 10 else "tab10")
        for i, (k, pts) in enumerate(chosen):
            eer = eers.get(k, ("", math.nan))[1]
            ax.plot([p[0] for p in pts], [p[1] for p in pts], lw=1.2, color=cmap(i % cmap.N),
                    label=f"{k} [{eer:.3f}]" if not math.isnan(eer) else k)
        if allc and not combos:
            ax.plot([p[0] for p in allc], [p[1] for p in allc], color="black", lw=2.0, label="all cues")
        ax.plot([0, 1], [1, 0], color="gray", lw=0.6, ls=":")  # the EER line: fpr = 1 - tpr
        ax.set_xlabel("false positive rate")
        ax.set_ylabel("true positive rate")
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1.02)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6.5, loc="lower right", ncol=2 if len(chosen) > 8 else 1)
        figs.save(fig, f"doors_roc_{name}_{folder_name(folder)}", "doors",
                  f"{title} ({base_name(folder)})", caption, [(folder, summary)])


def plot_door_eers(figs, folder, summary):
    """Fig. 5.23: EER of each cue alone and of each combination, the dissertation's beside."""
    eers = ablation_eers(folder)
    if not eers:
        return
    names = [n for n in eers if not is_combination(n)] + [n for n in eers if is_combination(n)]
    plt = figs.plt
    fig, ax = plt.subplots(figsize=(max(7.0, 0.42 * len(names) + 2), 3.8))
    ours = [eers[n][1] for n in names]
    colors = ["tab:orange" if not is_combination(n) else "tab:blue" for n in names]
    ax.bar(range(len(names)), [0 if math.isnan(v) else v for v in ours], 0.6, color=colors)
    for i, v in enumerate(ours):
        if not math.isnan(v):
            ax.annotate(f"{v:.2f}", (i, v), ha="center", va="bottom", fontsize=6)
    ref = [(i, DISSERTATION_EER[n]) for i, n in enumerate(names) if n in DISSERTATION_EER]
    if ref:
        ax.plot([i for i, _ in ref], [v for _, v in ref], "D", color="black", ms=5,
                label="dissertation (its K5-K7: about 0.05)")
        ax.legend(fontsize=7, loc="upper left")
    ax.set_xticks(range(len(names)))
    ax.set_xticklabels(names, fontsize=7, rotation=45, ha="right")
    ax.set_ylabel("equal error rate")
    ax.grid(axis="y", alpha=0.3)
    ax.set_title("orange: one cue alone; blue: combinations K1..Kn", fontsize=9)
    figs.save(fig, f"doors_eer_{folder_name(folder)}", "doors",
              f"Fig. 5.23: EER of each cue and combination ({base_name(folder)})",
              "Equal error rate of the candidate classifier (ablation.csv) with each cue alone and with the "
              "combinations K1..Kn; black diamonds: the dissertation's EER of its K5-K7 (about 0.05; its "
              "combinations are other cue sets).", [(folder, summary)])


def plot_door_convergence(figs, folder, summary):
    """Fig. 5.14: score against iteration of MCMC and DDMCMC, weighted and unweighted."""
    rows = read_optional_csv(figs, os.path.join(folder, "convergence.csv"), ("iteration",), "convergence")
    if not rows:
        return
    it = "iteration"
    series = [c for c in rows[0].keys() if c != it and not math.isnan(num(rows[0][c]))]
    plt = figs.plt
    fig, ax = plt.subplots(figsize=(6.0, 3.6))
    for c in series:
        color = DOOR_METHOD_STYLE.get(c.split("_")[0], (None,))[0]
        ax.plot([num(r[it]) for r in rows], [num(r[c]) for r in rows], lw=1.2, color=color,
                ls="-" if c.endswith("_weighted") else "--", label=c)
    ax.set_xlabel("iteration")
    ax.set_ylabel("score (higher is better)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    n = summary.get("metrics", {}).get("convergence_images")
    figs.save(fig, f"doors_convergence_{folder_name(folder)}", "doors",
              f"Fig. 5.14: convergence of MCMC and DDMCMC ({base_name(folder)})",
              f"Best score so far against iteration, averaged over {n if n is not None else 'the'} images "
              "(the dissertation: 10 images; its score is an energy that falls, ours a score that rises); solid: "
              "cues weighted by Adaboost, dashed: all weights 1.", [(folder, summary)])


def plot_door_examples(figs, folder, summary):
    """The page of example detections: examples.csv's images, at most 12."""
    rows = read_optional_csv(figs, os.path.join(folder, "examples.csv"),
                             ("file", "method", "image", "tp", "fp", "missed"), "the example detections")
    if rows is None:
        return
    import matplotlib.image as mpimg
    from matplotlib.patches import Patch
    # One panel per image: an image listed under two categories (e.g. a false positive and a
    # miss) is drawn once, with both named.
    by_file = {}
    for r in rows:
        by_file.setdefault(r["file"], (r, []))[1].append(r.get("category", "").replace("_", " "))
    shown = []
    for r, categories in list(by_file.values())[:12]:
        try:
            shown.append((dict(r, categories=", ".join(c for c in categories if c)),
                          mpimg.imread(os.path.join(folder, r["file"]))))
        except (OSError, ValueError, SyntaxError) as e:
            figs.warn(f"{os.path.join(folder, r['file'])}: {e}; example not shown")
    if not shown:
        return
    cols = min(4, len(shown))
    rows_n = (len(shown) + cols - 1) // cols
    plt = figs.plt
    fig, axes = plt.subplots(rows_n, cols, figsize=(3.3 * cols, 2.9 * rows_n), squeeze=False)
    for ax in axes.flat:
        ax.set_axis_off()
    for ax, (r, img) in zip(axes.flat, shown):
        ax.imshow(img, cmap="gray" if img.ndim == 2 else None)
        what = f" ({r['categories']})" if r["categories"] else ""
        ax.set_title(f"{r['method']}: {os.path.basename(r['image'])}{what}\nTP {r['tp']}, FP {r['fp']}, "
                     f"missed {r['missed']}", fontsize=7)
    # The eval's BGR colours (eval/src/doors.cc, DrawExample).
    fig.legend(handles=[Patch(color="#00c800", label="true positive"), Patch(color="#ff0000", label="false positive"),
                        Patch(color="#a0a0a0", label="door that counts neither way"),
                        Patch(color="#0050ff", label="missed labelled door")],
               loc="lower center", ncol=4, fontsize=8, frameon=False, bbox_to_anchor=(0.5, -0.02))
    figs.save(fig, f"doors_examples_{folder_name(folder)}", "doors",
              f"Example detections ({base_name(folder)})",
              f"{len(shown)} of {len(by_file)} example images (examples.csv) drawn by the eval, with the "
              "detections above the operating threshold and their scores: green outlines are true positives, "
              "red false positives, grey detections of doors that count neither way, blue boxes the labelled "
              "doors that were missed.", [(folder, summary)])


def plot_door_corridor(figs, folder, summary):
    """Fig. 5.25's corridor drive: per trial the doors passed, found and the false tracks."""
    path = os.path.join(folder, "trials.csv")
    if "detection_rate_corridor" not in summary.get("metrics", {}) or not os.path.exists(path):
        return
    trials = read_csv(path)
    if not trials:
        return
    plt = figs.plt
    fig, ax = plt.subplots(figsize=(max(4.5, 0.9 * len(trials) + 2.5), 3.2))
    w = 0.27
    for k, (col, label, color) in enumerate((("doors_passed", "doors passed", "tab:gray"),
                                             ("doors_found", "found (tracked)", "tab:green"),
                                             ("false_tracks", "false tracks", "tab:red"))):
        ax.bar([i + (k - 1) * w for i in range(len(trials))], [num(r[col]) for r in trials], w, label=label,
               color=color)
    ax.set_xticks(range(len(trials)))
    ax.set_xticklabels([f"trial {r['trial']}\n{num(r['distance_m']):.1f} m" for r in trials], fontsize=7)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=7)
    m = summary["metrics"]
    figs.save(fig, f"doors_corridor_{folder_name(folder)}", "doors", "Corridor drive (Fig. 5.25)",
              f"Detection rate {num(m.get('detection_rate_corridor')):.3f} (the dissertation: 1.0), "
              f"{num(m.get('fp_per_m')):.3f} false tracks per metre (the dissertation: 0.008).",
              [(folder, summary)])



def plot_door_open(figs, folder, summary):
    """Fig. 5.28: the open-door test (Sec. 5.7) as an ROC, from eval doors --open."""
    rows = read_optional_csv(figs, os.path.join(folder, "open_roc.csv"),
                             ("false_positive_rate", "true_positive_rate"), "the open-door ROC")
    if not rows:
        return
    m = summary.get("metrics", {})
    plt = figs.plt
    fig, ax = plt.subplots(figsize=(4.8, 3.8))
    ax.plot([num(r["false_positive_rate"]) for r in rows], [num(r["true_positive_rate"]) for r in rows], lw=1.6,
            label=f"open or ajar against closed (EER {num(m.get('open_door_eer')):.3f})")
    ax.plot([0, 1], [1, 0], color="0.6", lw=0.6, ls=":")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("false positive rate (closed doors called open)")
    ax.set_ylabel("true positive rate")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    figs.save(fig, f"doors_open_{folder_name(folder)}", "doors", f"Fig. 5.28: open doors ({base_name(folder)})",
              f"The post-plane test of Sec. 5.7 between two views of each labelled door (the camera moved "
              f"{num(summary.get('config', {}).get('step_m')):.2f} m sideways): the score is the share of points "
              f"between the posts that the posts' homography does not explain. "
              f"{m.get('doors_closed', 0)} closed and {m.get('doors_open_or_ajar', 0)} open or ajar doors; "
              f"{m.get('doors_without_enough_points', 0)} more had too few tracked points and are left out. "
              f"Open doors alone against closed: EER {num(m.get('open_door_eer_open_only')):.3f}. The dissertation "
              "shows its ROC (Fig. 5.28) without a figure in the text.", [(folder, summary)])


def plot_doors(figs, folder, summary):
    plot_door_corridor(figs, folder, summary)
    plot_door_open(figs, folder, summary)
    plot_door_methods_roc(figs, folder, summary)
    plot_door_calibration_roc(figs, folder, summary)
    plot_cue_rocs(figs, folder, summary)
    plot_door_eers(figs, folder, summary)
    plot_door_convergence(figs, folder, summary)
    plot_door_examples(figs, folder, summary)


# ---- segment transitions on the recorded corridor (eval pathfollow --corridor) --------

def plot_pathfollow_corridor(figs, folder, summary):
    """Per segment: where each variant and gate entered it, against the true frames."""
    rows = read_csv(os.path.join(folder, "transitions.csv"))
    if not rows:
        figs.warn(f"{folder}/transitions.csv: no rows; transitions not drawn")
        return
    groups = {}
    for r in rows:
        groups.setdefault((r["variant"], r["min_progress"]), []).append(r)
    plt = figs.plt
    fig, ax = plt.subplots(figsize=(8.0, 3.8))
    segments = sorted({int(num(r["segment"])) for r in rows})
    for r in rows:  # the true frames of each milestone, once per segment
        if (r["variant"], r["min_progress"]) != next(iter(groups)):
            continue
        truth = [num(t) - num(r["milestone_ref_frame"]) for t in r["truth_query_frames"].split()]
        if truth:
            s = int(num(r["segment"]))
            ax.fill_between([s - 0.42, s + 0.42], min(truth) - 0.5, max(truth) + 0.5, color="0.85", lw=0,
                            label="true frames" if s == segments[0] else None)
    n = len(groups)
    lo, missed = 0.0, {}
    markers = "osD^v<>"
    for gi, ((variant, gate), grows) in enumerate(sorted(groups.items())):
        color = VARIANT_COLORS.get(variant)
        dx = (gi - (n - 1) / 2) * 0.7 / max(1, n)
        xs, ys = [], []
        for r in grows:
            s, q = int(num(r["segment"])), num(r["transition_query_frame"])
            if q < 0 or math.isnan(q):
                missed.setdefault((variant, gate), []).append(s + dx)
            else:
                xs.append(s + dx)
                ys.append(q - num(r["milestone_ref_frame"]))
        lo = min([lo] + ys)
        ax.plot(xs, ys, markers[gi % len(markers)], color=color, ms=5, mfc="none" if num(gate) < 0.5 else color,
                label=f"{variant}, gate {gate} ({len(xs)}/{len(grows)} found)")
    bottom = lo - 3  # the transitions never made, in a row below the others
    for (variant, gate), xs in missed.items():
        ax.plot(xs, [bottom] * len(xs), "x", color=VARIANT_COLORS.get(variant), ms=6)
    if missed:
        ax.text(segments[0] - 0.45, bottom + 0.6, "x: transition never made", fontsize=7, color="0.3")
    ax.axhline(0, color="black", lw=0.6)
    ax.set_xticks(segments)
    ax.set_xlabel("segment entered")
    ax.set_ylabel("query frame - milestone frame")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    c = summary.get("config", {})
    figs.save(fig, f"pathfollow_corridor_{folder_name(folder)}", "pathfollow_corridor",
              "Segment transitions on the corridor driven twice",
              f"For each segment, the query frame at which the replay entered it, relative to the taught "
              f"milestone frame (transitions.csv), per variant and min-progress gate; grey: the frames that are "
              f"the same place by the ground truth (+-2). {c.get('segments', '?')} segments of "
              f"{c.get('segment_s', '?')} s at an assumed {c.get('assumed_rate_hz', '?')} Hz.",
              [(folder, summary)])


# ---- person following (Ch. 4, issue 6) ------------------------------------------------

PERSON_COLORS = {"bsfs": "tab:blue", "bsfs_auto": "tab:cyan", "camshift": "tab:gray", "kcf": "tab:orange",
                 "csrt": "tab:green", "struck": "tab:purple", "meem": "tab:brown", "muster": "tab:pink"}


def folder_name(folder):
    return safe_name(os.path.basename(os.path.normpath(folder)))


def plot_person_scores(figs, folder, summary):
    metrics = summary.get("metrics", {})
    trackers = sorted({k[len("precision_20px_"):] for k in metrics if k.startswith("precision_20px_")} |
                      {k[len("success_auc_"):] for k in metrics if k.startswith("success_auc_")})
    if not trackers:
        return
    plt = figs.plt
    fig, ax = plt.subplots(figsize=(max(5.0, 1.0 * len(trackers) + 2), 3.4))
    w = 0.38
    for k, (prefix, label) in enumerate((("precision_20px_", "precision at 20 px"), ("success_auc_", "success AUC"))):
        ys = [num(metrics.get(prefix + t)) for t in trackers]
        ax.bar([i + (k - 0.5) * w for i in range(len(trackers))], [0 if math.isnan(y) else y for y in ys], w,
               label=label)
    ax.set_xticks(range(len(trackers)))
    ax.set_xticklabels(trackers, fontsize=8)
    ax.set_ylim(0, 1.02)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    figs.save(fig, f"person_scores_{folder_name(folder)}", "person", "Person tracking: precision and success",
              "Precision at 20 px and success AUC per tracker (OTB one-pass: every tracker from the first true box).",
              [(folder, summary)])


def plot_person_curves(figs, folder, summary):
    """OTB precision plot (share of frames with centre error <= t) and success plot (share
    with IoU > t) per tracker, from frames.csv."""
    path = os.path.join(folder, "frames.csv")
    if not os.path.exists(path):
        return
    rows = read_csv(path)
    for col in ("sequence", "tracker", "centre_error_px", "iou"):
        if rows and col not in rows[0]:
            figs.warn(f"{path}: no column '{col}'; precision and success plots not drawn")
            return
    by_seq = {}
    for r in rows:
        by_seq.setdefault(r["sequence"], {}).setdefault(r["tracker"], []).append(
            (num(r["centre_error_px"]), num(r["iou"])))
    plt = figs.plt
    for seq, trackers in sorted(by_seq.items()):
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9.0, 3.6))
        ts = [0.5 * k for k in range(101)]
        us = [0.01 * k for k in range(101)]
        for name, pts in sorted(trackers.items()):
            n = len(pts)
            # A lost target (no box) counts as an infinite error and zero overlap.
            err = [e if not math.isnan(e) else math.inf for e, _ in pts]
            iou = [o if not math.isnan(o) else 0.0 for _, o in pts]
            prec = [sum(1 for e in err if e <= t) / n for t in ts]
            succ = [sum(1 for o in iou if o > u) / n for u in us]
            auc = sum(sum(1 for o in iou if o > 0.05 * k) / n for k in range(21)) / 21
            color = PERSON_COLORS.get(name)
            ax1.plot(ts, prec, lw=1.4, color=color, label=f"{name} [{prec[40]:.3f}]")
            ax2.plot(us, succ, lw=1.4, color=color, label=f"{name} [{auc:.3f}]")
        ax1.axvline(20, color="black", lw=0.6, ls=":")
        ax1.set_xlabel("centre error threshold (px)")
        ax1.set_ylabel("share of frames")
        ax1.set_title("precision (at 20 px)", fontsize=9)
        ax2.set_xlabel("overlap (IoU) threshold")
        ax2.set_title("success (AUC)", fontsize=9)
        for ax in (ax1, ax2):
            ax.set_ylim(0, 1.02)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc="lower left" if ax is ax2 else "lower right")
        figs.save(fig, f"person_curves_{folder_name(folder)}_{safe_name(seq)}", "person",
                  f"Precision and success plots, {seq}",
                  "OTB one-pass evaluation: the share of frames within each centre-error threshold, and above each "
                  "overlap threshold; the legend gives precision at 20 px and the success AUC.",
                  [(folder, summary)])


def plot_person_examples(figs, folder, summary):
    """Four frames of the stereo sequence (left image) with the true box and each tracker's."""
    seq = summary.get("config", {}).get("seq")
    frames_path = os.path.join(folder, "frames.csv")
    if not isinstance(seq, str) or not os.path.exists(frames_path):
        return
    seq_frames, truth_path = os.path.join(seq, "frames.csv"), os.path.join(seq, "person.csv")
    if not (os.path.exists(seq_frames) and os.path.exists(truth_path)):
        figs.warn(f"{folder}: the sequence {seq} is not there; no example frames")
        return
    images = [r.get("image_left", "") for r in read_csv(seq_frames)]
    truth = read_csv(truth_path)
    first = int(num(summary.get("metrics", {}).get("first_frame", 0)) or 0)
    boxes = {}
    for r in read_csv(frames_path):
        boxes.setdefault(int(num(r["frame"])), []).append(
            (r["tracker"], num(r["x"]), num(r["y"]), num(r["w"]), num(r["h"])))
    if not boxes:
        return
    last = max(boxes)
    picks = sorted({round(last * f) for f in (0.1, 0.4, 0.7, 1.0)})
    import matplotlib.image as mpimg
    from matplotlib.patches import Rectangle
    plt = figs.plt
    fig, axes = plt.subplots(1, len(picks), figsize=(3.0 * len(picks), 2.6))
    axes = axes if len(picks) > 1 else [axes]
    for ax, k in zip(axes, picks):
        i = k + first
        if i >= len(images) or i >= len(truth):
            continue
        try:
            img = mpimg.imread(os.path.join(seq, images[i]))
        except (OSError, ValueError, SyntaxError) as e:
            figs.warn(f"{seq}/{images[i]}: {e}; no example frames")
            plt.close(fig)
            return
        ax.imshow(img, cmap="gray" if img.ndim == 2 else None)
        g = truth[i]
        gx, gy, gw, gh = (num(g[c]) for c in ("box_left_x_px", "box_left_y_px", "box_left_w_px", "box_left_h_px"))
        if gw > 0 and gh > 0:
            ax.add_patch(Rectangle((gx, gy), gw, gh, fill=False, lw=2.0, ec="lime", ls="--", label="truth"))
        for name, x, y, w, h in boxes.get(k, []):
            if w > 0 and h > 0:
                ax.add_patch(Rectangle((x, y), w, h, fill=False, lw=1.2, ec=PERSON_COLORS.get(name, "white"),
                                       label=name))
        ax.set_title(f"frame {k}", fontsize=8)
        ax.set_axis_off()
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=7, loc="lower center", ncol=max(1, len(labels)), frameon=False)
    figs.save(fig, f"person_examples_{folder_name(folder)}", "person", "Example frames with boxes",
              "Left images of the sequence: the true box (dashed green) and each tracker's box.",
              [(folder, summary)])


def plot_person_trials(figs, folder, summary):
    """The closed loop of Sec. 4.5: time followed per trial, and the distance to the person."""
    path = os.path.join(folder, "trials.csv")
    if not os.path.exists(path) or "trials_succeeded" not in summary.get("metrics", {}):
        return
    trials = read_csv(path)
    if not trials:
        return
    config = summary.get("config", {})
    duration = num(config.get("duration_s"))
    limit = num(config.get("follow_distance_m"))
    plt = figs.plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10.0, 3.6), gridspec_kw={"width_ratios": [1, 1.6]})
    names = [f"{r['trial']}\n{r['shirt']}\n{r['speed_mps']}" for r in trials]
    ok = [r["succeeded"] in ("1", "true") for r in trials]
    ax1.bar(range(len(trials)), [num(r["time_followed_s"]) for r in trials],
            color=["tab:green" if o else "tab:red" for o in ok])
    if not math.isnan(duration):
        ax1.axhline(duration, color="black", lw=0.8, ls=":")
    ax1.set_xticks(range(len(trials)))
    ax1.set_xticklabels(names, fontsize=6)
    ax1.set_ylabel("time followed (s)")
    ax1.set_title(f"{sum(ok)} of {len(trials)} followed to the end (green)", fontsize=9)
    for r in trials:
        trial_csv = os.path.join(folder, f"trial_{int(num(r['trial'])):02d}.csv")
        if not os.path.exists(trial_csv):
            continue
        rows = read_csv(trial_csv)
        if rows and "distance_m" in rows[0]:
            ax2.plot([num(x["t_s"]) for x in rows], [num(x["distance_m"]) for x in rows], lw=0.8,
                     label=f"trial {r['trial']}")
    if not math.isnan(limit):
        ax2.axhline(limit, color="black", lw=0.8, ls=":")
    ax2.set_xlabel("time (s)")
    ax2.set_ylabel("distance to the person (m)")
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=6, ncol=2)
    figs.save(fig, f"person_trials_{folder_name(folder)}", "person", "Closed-loop person following (Sec. 4.5)",
              "Left: time each trial followed its person (dotted: the trial's length). Right: the robot's distance "
              "to the person (dotted: the success limit).", [(folder, summary)])


def plot_person(figs, folder, summary):
    plot_person_scores(figs, folder, summary)
    plot_person_curves(figs, folder, summary)
    plot_person_examples(figs, folder, summary)
    plot_person_trials(figs, folder, summary)


def main(argv):
    parser = argparse.ArgumentParser(description="Figures of otsv report (matplotlib).")
    parser.add_argument("--out", required=True, help="report folder; figures go to OUT/figures")
    parser.add_argument("--input", nargs=2, action="append", default=[], metavar=("KIND", "DIR"),
                        help="an eval kind and its result folder")
    args = parser.parse_args(argv)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print(f"plots.py: matplotlib is not installed ({e}); install python3-matplotlib (scripts/setup)",
              file=sys.stderr)
        return 3
    plt.rcParams.update({"figure.dpi": 110, "font.size": 9})
    try:
        figs = Figures(args.out, plt)
        by_kind = {}
        for kind, folder in args.input:
            by_kind.setdefault(kind, []).append((folder, read_summary(folder)))
        sim = by_kind.get("pathfollow_sim", [])
        if sim:
            plot_table_3_1(figs, sim)
            for folder, summary in sim:
                plot_paths(figs, folder, summary)
                plot_error_vs_distance(figs, folder, summary)
            plot_sensitivity(figs, sim)
        single = {"pathfollow_grief": plot_grief, "klt_bench": plot_klt, "doors": plot_doors, "person": plot_person,
                  "pathfollow_corridor": plot_pathfollow_corridor}
        for kind, fn in single.items():
            for folder, summary in by_kind.get(kind, []):
                fn(figs, folder, summary)
        manifest = {"figures": figs.entries, "warnings": figs.warnings}
        fd, tmp = tempfile.mkstemp(prefix=".figures.", suffix=".json", dir=args.out)
        with os.fdopen(fd, "w") as f:
            json.dump(manifest, f, indent=1)
        os.replace(tmp, os.path.join(args.out, "figures.json"))
    except (PlotError, KeyError, ValueError, OSError) as e:
        detail = f"missing column {e}" if isinstance(e, KeyError) else str(e)
        print(f"plots.py: error: {detail}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
