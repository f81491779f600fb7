#!/usr/bin/env python3
"""mpapic report RUN [RUN_B]: writes RUN/report/index.html from RUN/compare/ (schema in
data_formats/metrics.md) and RUN/pair.json (mpapic pair, optional); with RUN_B (or
--against RUN_B) a section setting every metric of RUN beside RUN_B's with the difference.
A study directory of mpapic converge (DIR/convergence.json) gets the convergence page.

One self-contained page (PNG figures embedded as base64, copies in RUN/report/figures/;
no network). Plots: matplotlib, Agg backend. Exit 0 written, 2 bad input (the message
names the file and the key).
"""
import argparse
import base64
import csv
import datetime
import html
import json
import math
import os
import socket
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402

SCHEMA_VERSION = 2
RATIO_REGION = "bulk"  # the added-turbulence ratios (metrics.md ADDED)
QUANTITIES = [("high_k_energy", "high-k energy"), ("enstrophy", "enstrophy"), ("vortex_count", "vortex count")]
LABELS = {"kinetic_energy": "kinetic energy ½⟨|v|²⟩", "enstrophy": "enstrophy ½⟨|ω|²⟩",
          "vortex_count": "vortex count (Okubo-Weiss)", "high_k_energy": "energy above k_cut"}


class BadInput(Exception):
    pass


# ---------------------------------------------------------------- reading


def read_json(path, required=True):
    if not os.path.exists(path):
        if required:
            raise BadInput(f"{path}: cannot open (run mpapic compare or mpapic pair first)")
        return None
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        raise BadInput(f"{path}: not valid JSON: {e}")


def number(text):
    """CSV fields: empty means null (metrics.md), never 0."""
    if text is None or text == "":
        return None
    try:
        return float(text)
    except ValueError:
        return None


def read_csv(path, needed):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if rows:
        missing = [c for c in needed if c not in rows[0]]
        if missing:
            raise BadInput(f"{path}: missing column(s) {', '.join(missing)}")
    return rows


class RunData:
    def __init__(self, run_dir):
        self.run_dir = run_dir
        comp = os.path.join(run_dir, "compare")
        self.compare_dir = comp
        mpath = os.path.join(comp, "metrics.json")
        self.metrics_path = mpath
        self.metrics = m = read_json(mpath)
        if not isinstance(m, dict) or m.get("schema") != "mpapic.metrics":
            raise BadInput(f"{mpath}: schema: expected \"mpapic.metrics\"")
        if m.get("schema_version") != SCHEMA_VERSION:
            raise BadInput(f"{mpath}: schema_version: expected {SCHEMA_VERSION}, got {m.get('schema_version')!r} "
                           "(run mpapic compare again)")
        for key in ("reference", "runs"):
            if key not in m:
                raise BadInput(f"{mpath}: {key}: missing")
        if not isinstance(m["runs"], list):
            raise BadInput(f"{mpath}: runs: expected a list")
        self.reference = m["reference"]
        self.runs = [self.reference] + list(m["runs"])
        self.labels = [r.get("label", "?") for r in self.runs]
        self.dim = (m.get("case") or {}).get("dim") or (m.get("grid") or {}).get("dim") or 2
        self.settings = m.get("settings") or {}
        self.flat = m.get("metrics") or {}
        self.series = {}
        for row in read_csv(os.path.join(comp, "series.csv"), ["run", "region", "time"]):
            self.series.setdefault((row["run"], row["region"]), []).append(
                {k: (v if k in ("run", "region") else number(v)) for k, v in row.items()})
        self.spectra = {}
        for row in read_csv(os.path.join(comp, "spectra.csv"), ["run", "region", "kind", "signal", "time", "k", "energy"]):
            if row["time"] != "":
                continue  # per-frame rows: the report shows the means over the window
            key = (row["run"], row["region"], row["kind"], row["signal"])
            k, e = number(row["k"]), number(row["energy"])
            if k is not None and e is not None:
                self.spectra.setdefault(key, ([], []))
                self.spectra[key][0].append(k)
                self.spectra[key][1].append(e)
        self.pdf = {}
        for row in read_csv(os.path.join(comp, "pdf.csv"), ["run", "region", "kind", "time", "bin_center", "density"]):
            c, d = number(row["bin_center"]), number(row["density"])
            if c is not None and d is not None:
                # signal: vorticity (omega_z in 2D, components pooled in 3D), vorticity_x/y/z, vorticity_magnitude
                key = (row["run"], row["region"], row["kind"], row.get("signal") or "vorticity")
                self.pdf.setdefault(key, ([], []))
                self.pdf[key][0].append(c)
                self.pdf[key][1].append(d)
        self.pair = read_json(os.path.join(run_dir, "pair.json"), required=False)

    def baseline(self):
        """The APIC run with nu_t = 0 (plain APIC), if the batch has one."""
        for r in self.runs[1:]:
            p = r.get("parameters") or {}
            if r.get("solver") == "apic" and p.get("nu_t") == 0:
                return r
        return None

    def average(self, run, key, region="whole"):
        """(mean, standard error) of a summary entry (metrics.md AVERAGE)."""
        a = ((run.get("summary") or {}).get(region) or {}).get(key)
        if not isinstance(a, dict):
            return None, None
        return a.get("mean"), a.get("standard_error")

    def reference_mesh(self):
        rec = self.reference.get("record") or {}
        mesh = rec.get("mesh") or (self.reference.get("parameters") or {}).get("mesh")
        what = {"matched": "the matched mesh (the APIC grid's cells with the solid cells removed: a staircase around "
                           "the obstacle, the same resolution)",
                "bodyfitted": "the body-fitted mesh (an O-grid around the obstacle: the accurate reference)"}
        return mesh, what.get(mesh, "an unrecorded mesh")


# ---------------------------------------------------------------- formatting


def fmt(v, digits=4):
    if v is None:
        return "&ndash;"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, float)):
        if isinstance(v, float) and not math.isfinite(v):
            return "&ndash;"
        if v == 0:
            return "0"
        if isinstance(v, int):
            return str(v)
        if 1e-3 <= abs(v) < 1e5:
            return f"{v:.{digits}g}"
        return f"{v:.{digits - 1}e}"
    return html.escape(str(v))


def fmt_pm(value, error, digits=4):
    """value ± error, the error to 2 significant digits and the value to the same place."""
    if value is None:
        return "&ndash;"
    if error is None or not math.isfinite(error):
        return fmt(value, digits)
    if error == 0:
        return f"{fmt(value, digits)} ± 0"
    place = math.floor(math.log10(abs(error))) - 1
    if abs(value) >= 1e5 or (value != 0 and abs(value) < 1e-3):
        return f"{value:.3e} ± {error:.1e}"
    decimals = max(0, -place)
    return f"{value:.{decimals}f} ± {error:.2g}"


def fmt_ratio(est, strong=True):
    """A RATIO object {"ratio", "standard_error"} as 1.08 ± 0.02×, red above 1, blue below,
    grey when 1 lies within two standard errors (the difference is not resolved)."""
    if not isinstance(est, dict) or est.get("ratio") is None:
        return "&ndash;"
    r, se = est["ratio"], est.get("standard_error")
    resolved = se is None or abs(r - 1) > 2 * se
    cls = ("up" if r > 1 else "down") if resolved and strong else "same"
    text = f"{r:.3g}" if se is None else fmt_pm(r, se, 3)
    return f'<span class="{cls}">{text}&times;</span>'


def table(headers, rows, cls=""):
    out = [f'<table class="{cls}"><thead><tr>' + "".join(f"<th>{h}</th>" for h in headers) + "</tr></thead><tbody>"]
    for r in rows:
        out.append("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


def colours(labels):
    cmap = plt.get_cmap("viridis")
    tests = labels[1:]
    c = {labels[0]: "black"}
    for i, lab in enumerate(tests):
        c[lab] = cmap(0.15 + 0.7 * i / max(1, len(tests) - 1)) if len(tests) > 1 else "tab:blue"
    return c


def link(path, text, base):
    """A relative link from the report folder to a file of the run (no network)."""
    if not os.path.exists(path):
        return html.escape(text)
    rel = os.path.relpath(path, base)
    return f'<a href="{html.escape(rel)}">{html.escape(text)}</a>'


# ---------------------------------------------------------------- figures


class Figures:
    def __init__(self, out_dir):
        self.dir = os.path.join(out_dir, "figures")
        os.makedirs(self.dir, exist_ok=True)

    def save(self, fig, name, alt):
        path = os.path.join(self.dir, name)
        fig.savefig(path, dpi=110, bbox_inches="tight")
        plt.close(fig)
        return img_tag(path, alt)


def img_tag(path, alt, cls="fig"):
    with open(path, "rb") as f:
        data = base64.b64encode(f.read()).decode("ascii")
    return f'<img class="{cls}" alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'


def guide_slope(ax, pts, dim, label=True):
    """A dashed k^-3 (2D enstrophy cascade) or k^-5/3 (3D inertial range) line through the
    curve at an eighth of its points, three times above it."""
    slope, text = (-3.0, "k$^{-3}$ (2D enstrophy cascade)") if dim == 2 else (-5.0 / 3.0, "k$^{-5/3}$ (3D inertial range)")
    if len(pts) <= 4:
        return
    k0, e0 = pts[len(pts) // 8]
    k1 = pts[min(len(pts) - 1, len(pts) // 2)][0]
    ax.loglog([k0, k1], [3 * e0, 3 * e0 * (k1 / k0) ** slope], "k--", lw=1, label=text if label else None)


def positive(k, e, kmax=float("inf")):
    return [(a, b) for a, b in zip(k, e) if a > 0 and b > 0 and a <= kmax * (1 + 1e-9)]


def spectrum_figure(d, figs, cols):
    """Mean shell spectra of the bulk (log-log) with the cascade guide slope, and each run
    over the reference and over the nu_t = 0 run."""
    key = lambda lab: (lab, RATIO_REGION, "shell_mean", "velocity")  # noqa: E731
    have = [lab for lab in d.labels if key(lab) in d.spectra]
    if not have:
        return None
    base = d.baseline()
    base_spec = d.spectra.get(key(base.get("label"))) if base else None
    fig, axs = plt.subplots(1, 3 if base_spec else 2, figsize=(17 if base_spec else 12, 4.6))
    ax, axr = axs[0], axs[1]
    ref = d.spectra.get(key(d.labels[0]))
    kmax = d.settings.get("k_nyquist") or float("inf")
    kc = d.settings.get("k_cut")
    in_band = []
    for lab in have:
        pts = positive(*d.spectra[key(lab)])
        if not pts:
            continue
        ax.loglog([p[0] for p in pts], [p[1] for p in pts], color=cols[lab], lw=2.2 if lab == d.labels[0] else 1.5, label=lab)
        in_band += [p[1] for p in pts if p[0] <= kmax * (1 + 1e-9)]
        # Shells beyond the Nyquist wavenumber are incomplete corners of k-space: no ratios there.
        if base_spec and lab not in (d.labels[0], base.get("label")):
            bk = dict(zip(*base_spec))
            rb = [(a, b / bk[a]) for a, b in pts if bk.get(a, 0) > 0 and a <= kmax * (1 + 1e-9)]
            axs[2].semilogx([p[0] for p in rb], [p[1] for p in rb], color=cols[lab], label=f"{lab} / {base.get('label')}")
        if ref and lab != d.labels[0]:
            rk = dict(zip(*ref))
            rr = [(a, b / rk[a]) for a, b in pts if rk.get(a, 0) > 0 and a <= kmax * (1 + 1e-9)]
            axr.semilogx([p[0] for p in rr], [p[1] for p in rr], color=cols[lab], label=f"{lab} / {d.labels[0]}")
    if in_band:
        ax.set_ylim(bottom=min(in_band) / 10)
    guide_slope(ax, positive(*(ref or d.spectra[key(have[0])])), d.dim)
    panels = [(ax, "E(k)", f"Energy spectrum of the {RATIO_REGION}, time mean"),
              (axr, "E_run(k) / E_reference(k)", "Relative to the reference")]
    if base_spec:
        panels.append((axs[2], "E_run(k) / E_nu_t=0(k)", "What nu_t adds: relative to the nu_t = 0 run"))
    for a, ylabel, title in panels:
        if kc:
            a.axvline(kc, color="tab:red", ls=":", lw=1.2, label="k_cut (high-k band)" if a is ax else None)
        if a is not ax:
            a.axhline(1, color="black", lw=1)
        a.grid(True, which="both", alpha=0.25)
        a.set_xlabel("k (rad / length)")
        a.set_ylabel(ylabel)
        a.set_title(title)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=8)
    return figs.save(fig, "spectra.png", "energy spectra of the bulk, log-log, with guide slope")


def other_spectra_figure(d, figs, cols):
    """1D spectra along periodic axes and windowed spectra (bulk or whole), temporal PSDs."""
    panels = []
    for (lab, region, kind, signal) in d.spectra:
        if kind == "shell_mean":
            continue
        if kind != "temporal" and kind != "window_mean" and region != RATIO_REGION:
            continue
        if (region, kind, signal) not in panels:
            panels.append((region, kind, signal))
    if not panels:
        return None
    panels.sort(key=lambda p: (p[1] == "temporal", p[1], p[2]))
    n = len(panels)
    ncol = min(3, n)
    nrow = (n + ncol - 1) // ncol
    fig, axs = plt.subplots(nrow, ncol, figsize=(4.8 * ncol, 3.8 * nrow), squeeze=False)
    for i, (region, kind, signal) in enumerate(panels):
        ax = axs[i // ncol][i % ncol]
        first = None
        for lab in d.labels:
            s = d.spectra.get((lab, region, kind, signal))
            if not s:
                continue
            pts = positive(*s)
            if pts:
                first = first or pts
                ax.loglog([p[0] for p in pts], [p[1] for p in pts], color=cols[lab], label=lab)
        if kind == "temporal":
            ax.set_title(f"temporal PSD of {signal} (t ≥ {fmt(d.settings.get('average_from'))})")
            ax.set_xlabel("frequency f (1 / time)")
            ax.set_ylabel("PSD (signal² × time)")
        else:
            axis = kind.replace("_mean", "")
            ax.set_title(f"{'1D spectrum along ' + axis if axis in 'xyz' else 'windowed spectrum'} ({region}), time mean")
            ax.set_xlabel(f"k{'_' + axis if axis in 'xyz' else ''} (rad / length)")
            ax.set_ylabel(f"E(k{'_' + axis if axis in 'xyz' else ''})")
            if first:
                guide_slope(ax, first, d.dim)
        ax.grid(True, which="both", alpha=0.25)
        ax.legend(fontsize=7)
    for j in range(n, nrow * ncol):
        axs[j // ncol][j % ncol].axis("off")
    fig.tight_layout()
    return figs.save(fig, "spectra_other.png", "1D, windowed and temporal spectra")


def shade_window(ax, d):
    t = d.settings.get("times") or []
    start = (d.reference.get("summary") or {}).get("from")
    if t and start is not None:
        ax.axvspan(start, t[-1], color="tab:orange", alpha=0.12, lw=0, label="averaging window")


def series_figure(d, figs, cols):
    quantities = ["kinetic_energy", "enstrophy", "vortex_count", "high_k_energy"]
    if not d.series:
        return None
    fig, axs = plt.subplots(2, 2, figsize=(12, 7.2))
    for ax, q in zip(axs.flat, quantities):
        for lab in d.labels:
            for region, ls in (("whole", "-"), (RATIO_REGION, "--")):
                rows = d.series.get((lab, region), [])
                pts = [(r["time"], r.get(q)) for r in rows if r.get("time") is not None and r.get(q) is not None]
                if pts:
                    ax.plot([p[0] for p in pts], [p[1] for p in pts], color=cols[lab], ls=ls,
                            lw=2.0 if lab == d.labels[0] else 1.3, label=f"{lab} ({region})")
        shade_window(ax, d)
        ax.set_title(LABELS[q] + ", whole (solid) and bulk (dashed)")
        ax.set_xlabel("t")
        ax.set_ylabel(LABELS[q].split(" ½")[0] + (" (per unit mass)" if "energy" in q or q == "enstrophy" else ""))
        ax.grid(True, alpha=0.25)
    axs[0][0].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return figs.save(fig, "series.png", "kinetic energy, enstrophy, vortex count and high-k energy over time")


def added_figure(d, figs, cols):
    """The ratios of the table as points with ±1 standard-error bars: against the reference
    (top row) and against the nu_t = 0 run (bottom row, when the batch has one)."""
    rows = [("vs_reference", f"run / {d.labels[0]}")] + ([("vs_nut0", "run / nu_t = 0 run")] if d.baseline() else [])
    fig, axs = plt.subplots(len(rows), 3, figsize=(14, 3.3 * len(rows)), squeeze=False)
    any_point = False
    for row, (against, what) in enumerate(rows):
        for ax, (q, name) in zip(axs[row], QUANTITIES):
            names = []
            for r in d.runs[1:]:
                est = ((r.get("added_turbulence") or {}).get(against) or {}).get(q)
                if not isinstance(est, dict) or est.get("ratio") is None:
                    continue
                ax.errorbar([len(names)], [est["ratio"]], yerr=[est.get("standard_error") or 0], fmt="o",
                            color=cols[r["label"]], capsize=5, ms=6)
                names.append(r["label"])
                any_point = True
            ax.axhline(1, color="black", lw=1)
            ax.set_xticks(range(len(names)))
            ax.set_xticklabels(names, fontsize=8)
            ax.set_xlim(-0.6, max(len(names), 1) - 0.4)
            ax.set_ylabel(f"{what}")
            ax.set_title(f"{name} of the {RATIO_REGION}: {what}", fontsize=10)
            ax.grid(True, axis="y", alpha=0.3)
            ax.ticklabel_format(axis="y", useOffset=False)
    if not any_point:
        plt.close(fig)
        return None
    fig.tight_layout()
    return figs.save(fig, "added_turbulence.png", "added-turbulence ratios with standard-error bars")


def plot_pdfs(ax, d, cols, signal, lw_ref=2.2, lw=1.5):
    """The pooled bulk PDF of one pdf.csv signal for every run, log density."""
    for lab in d.labels:
        s = d.pdf.get((lab, RATIO_REGION, "pooled", signal))
        if s:
            pts = [(a, b) for a, b in zip(*s) if b > 0]
            ax.semilogy([p[0] for p in pts], [p[1] for p in pts], color=cols[lab], lw=lw_ref if lab == d.labels[0] else lw,
                        label=lab)


def pdf_figure(d, figs, cols):
    if not d.pdf:
        return None
    fig, ax = plt.subplots(figsize=(7.5, 4.4))
    plot_pdfs(ax, d, cols, "vorticity")
    ax.set_xlabel("vorticity ω" + ("_z" if d.dim == 2 else " (components pooled)"))
    ax.set_ylabel("probability density")
    ax.set_title(f"Vorticity PDF of the {RATIO_REGION}, pooled over the averaging window")
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=8)
    return figs.save(fig, "vorticity_pdf.png", "vorticity PDFs")


def budget_figure(d, figs, cols):
    runs = [r for r in d.runs if r.get("energy_budget") and r["energy_budget"].get("per_output")]
    if not runs:
        return None
    fig, axs = plt.subplots(1, len(runs), figsize=(4.8 * len(runs), 4.0), squeeze=False, sharey=True)
    zero = lambda vs: [v if v is not None else 0.0 for v in vs]  # noqa: E731  running totals from the first output
    for ax, r in zip(axs[0], runs):
        b = r["energy_budget"]
        po = b["per_output"]
        t = [p.get("time") for p in po]
        e0 = (b.get("kinetic_energy_start") or 0.0)
        ax.plot(t, zero([p.get("injection") for p in po]), color="tab:red", lw=1.2, label="injection (nu_t/2)|curl v|²")
        ax.plot(t, [-x for x in zero([p.get("dissipation") for p in po])], color="tab:purple", lw=1.2,
                label="− dissipation (nu_t/2)|curl v − 2w|²")
        ax.plot(t, zero([p.get("predicted_exchange_change") for p in po]), color="tab:orange", lw=2.2,
                label="predicted_exchange_change")
        ax.plot(t, zero([(p.get("measured_change") or {}).get("exchange") for p in po]), color="black", ls="--", lw=1.2,
                label="measured_change.exchange")
        ax.plot(t, [(p.get("kinetic_energy") or 0.0) + (p.get("microrotation_energy") or 0.0) - e0 for p in po],
                color="tab:blue", lw=1.5, label="total change")
        ax.axhline(0, color="black", lw=0.8)
        ax.set_title(r.get("label", "?"))
        ax.set_xlabel("t")
        ax.set_ylabel("cumulative energy change (per unit mass)")
        ax.grid(True, alpha=0.25)
    axs[0][0].legend(fontsize=8)
    fig.tight_layout()
    return figs.save(fig, "energy_budget.png", "micropolar energy budget over time")


def read_slice(path, labels):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or any(c not in rows[0] for c in ["x", "y", "bulk"] + labels):
        raise BadInput(f"{path}: expected columns x, y, bulk, {', '.join(labels)}")
    xs = sorted({float(r["x"]) for r in rows})
    ys = sorted({float(r["y"]) for r in rows})
    nx, ny = len(xs), len(ys)
    fields = {lab: [[math.nan] * nx for _ in range(ny)] for lab in labels}
    bulk = [[0] * nx for _ in range(ny)]
    for n, r in enumerate(rows):  # x fastest (metrics.md images/)
        j, i = divmod(n, nx)
        bulk[j][i] = int(r["bulk"])
        for lab in labels:
            v = number(r[lab])
            fields[lab][j][i] = math.nan if v is None else v
    return fields, bulk


def panel_grid(panels, ext, limit, label, cmap, bulk=None, lower=None):
    """(title, 2D array) panels, three to a row, with axes and a colour bar each, on the
    symmetric range [-limit, limit] (or [lower, limit]: magnitudes); the dotted line bounds
    the bulk when given."""
    import numpy as np

    aspect = (ext[3] - ext[2]) / (ext[1] - ext[0]) if ext else 0.5
    ncol = min(3, len(panels))
    nrow = (len(panels) + ncol - 1) // ncol
    width = 5.4
    fig, axs = plt.subplots(nrow, ncol, figsize=(width * ncol, width * aspect * nrow + 0.9 * nrow), squeeze=False)
    for n, (title, field) in enumerate(panels):
        ax = axs[n // ncol][n % ncol]
        m = ax.imshow(np.ma.masked_invalid(field), origin="lower", cmap=cmap, vmin=-limit if lower is None else lower,
                      vmax=limit, extent=ext, interpolation="nearest")
        if bulk is not None:
            ax.contour(bulk, levels=[0.5], colors="0.35", linewidths=0.6, extent=ext, linestyles=":")
        ax.set_title(title, fontsize=11)
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        fig.colorbar(m, ax=ax, shrink=0.8, label=label)
    for n in range(len(panels), nrow * ncol):
        axs[n // ncol][n % ncol].axis("off")
    fig.tight_layout()
    return fig


def field_figures(d, figs):
    """Vorticity panels with axes and colour bars on the robust range compare chose, and
    every difference at one time on one shared range."""
    import numpy as np

    out = []
    cmap = plt.get_cmap("RdBu_r").copy()
    cmap.set_bad("0.6")
    for im in d.metrics.get("images") or []:
        if im.get("kind") != "vorticity_slice":
            continue
        path = os.path.join(d.compare_dir, im.get("file", ""))
        if not os.path.exists(path):
            out.append(f'<p class="fail">missing {html.escape(path)}</p>')
            continue
        labels = im.get("runs") or []
        fields, bulk = read_slice(path, labels)
        ext = im.get("extent")
        t = im.get("time")
        w = im["range"][1]
        dw = im["difference_range"][1]
        ref = np.array(fields[labels[0]])
        bulk = np.array(bulk)
        panels = [(f"{lab}: ω_z at t = {fmt(t)}", np.array(fields[lab])) for lab in labels]
        out.append(figs.save(panel_grid(panels, ext, w, "ω_z", cmap, bulk), f"vorticity_t{t:.4f}.png", f"vorticity at t = {t}"))
        diffs = [(f"{lab} − {labels[0]}: Δω_z at t = {fmt(t)}", np.array(fields[lab]) - ref) for lab in labels[1:]]
        if diffs:
            out.append(figs.save(panel_grid(diffs, ext, dw, "Δω_z", cmap), f"difference_t{t:.4f}.png",
                                 f"vorticity differences at t = {t}"))
    return out


# ---------------------------------------------------------------- 3D: vortex statistics, slices, isosurfaces

VORTEX_3D = [("vortex_count", "Q vortex count"), ("enstrophy", "enstrophy ½⟨|ω|²⟩"), ("helicity", "helicity ⟨v·ω⟩"),
             ("relative_helicity", "relative helicity"), ("vorticity_rms", "ω rms"),
             ("vorticity_flatness_x", "flatness ω_x"), ("vorticity_flatness_y", "flatness ω_y"),
             ("vorticity_flatness_z", "flatness ω_z"), ("vorticity_magnitude_skewness", "skewness |ω|"),
             ("vorticity_magnitude_flatness", "flatness |ω|")]


def vortex_3d_section(d):
    """3D: Q count, enstrophy, helicity and vorticity moments per run and region."""
    rows = []
    for r in d.runs:
        for region in ("whole", "bulk"):
            rows.append([html.escape(r.get("label", "?")), region] + [fmt_pm(*d.average(r, q, region), 3) for q, _ in VORTEX_3D])
    c = d.settings.get("q_threshold")
    intro = ("Time means ± one standard error. Vortex count: connected regions of Q = ½(|Ω|² − |S|²) above "
             f"{fmt(c)} ⟨|Ω|²⟩ = {fmt(c / 2 if c is not None else None)} ⟨|ω|²⟩ of the region ([compare] q_threshold; "
             "at least " + fmt(d.settings.get("vortex_min_area")) + " points; "
             "compare/vortex_statistics.md). Relative helicity ⟨v·ω⟩ / (⟨|v|²⟩⟨|ω|²⟩)<sup>½</sup> is ±1 for a Beltrami "
             "flow (ABC) and 0 for a planar one. Flatness 3 is Gaussian; intermittent vorticity has more.")
    return section("Vortex statistics (3D)", table(["run", "region"] + [n for _, n in VORTEX_3D], rows, "num"), "vortex3d", intro)


def nut_adds_3d_section(d):
    """3D: each run against the nu_t = 0 run: the ratios of compare's ADDED with their
    errors, and the helicity, microrotation energy and intermittency side by side."""
    base = d.baseline()
    if not base:
        return section("What nu_t adds (3D)", "<p>No nu_t = 0 APIC run in this batch: nothing to set the runs against.</p>",
                       "nut3d")
    rows = []
    for r in d.runs[1:]:
        at = r.get("added_turbulence") or {}
        vs0 = at.get("vs_nut0") or {}
        p = r.get("parameters") or {}
        cells = [html.escape(r.get("label", "?")), fmt(p.get("nu_t"))]
        cells += [fmt_ratio(vs0.get(q)) if at.get("vs_nut0") else "(itself)" for q, _ in QUANTITIES]
        for q in ("relative_helicity", "vorticity_magnitude_flatness", "microrotation_energy"):
            v, se = d.average(r, q, RATIO_REGION)
            v0, _ = d.average(base, q, RATIO_REGION)
            cells.append(f"{fmt_pm(v, se, 3)}" + ("" if r is base else f" <span class=\"same\">(nu_t = 0: {fmt(v0, 3)})</span>"))
        rows.append(cells)
    headers = ["run", "nu_t"] + [f"{n}<br>vs nu_t = 0" for _, n in QUANTITIES] + \
              ["relative helicity", "flatness |ω|", "microrotation energy Θ/2⟨|w|²⟩"]
    intro = (f"Bulk time means of each APIC run against the plain APIC run ({html.escape(base.get('label', ''))}): "
             "ratios ± one standard error (red/blue beyond two), then the helicity and intermittency of the vorticity "
             "beside the nu_t = 0 values. A micropolar term that only adds small-scale energy raises the high-k energy "
             "and the enstrophy; more (or fewer) distinct Q vortices and a heavier |ω| tail say it changes structure.")
    return section("What nu_t adds (3D)", table(headers, rows, "num"), "nut3d", intro)


def magnitude_figures(d, figs):
    """3D: |v| and |ω| on the mid-plane slice, every run on one range per quantity and time."""
    import numpy as np

    out = []
    cmap = plt.get_cmap("magma").copy()
    cmap.set_bad("0.6")
    names = {"speed": ("|v|", "speed"), "vorticity_magnitude": ("|ω|", "vorticity magnitude")}
    for im in d.metrics.get("images") or []:
        if im.get("kind") != "field_slice" or im.get("quantity") not in names:
            continue
        path = os.path.join(d.compare_dir, im.get("file", ""))
        if not os.path.exists(path):
            out.append(f'<p class="fail">missing {html.escape(path)}</p>')
            continue
        labels = im.get("runs") or []
        fields, bulk = read_slice(path, labels)
        sym, what = names[im["quantity"]]
        t = im.get("time")
        z = im.get("slice_z")
        panels = [(f"{lab}: {sym}, z = {fmt(z, 3)}, t = {fmt(t)}", np.array(fields[lab])) for lab in labels]
        out.append(figs.save(panel_grid(panels, im.get("extent"), im["range"][1], sym, cmap, np.array(bulk), lower=0.0),
                             f"{im['quantity']}_t{t:.4f}.png", f"{what} on the mid-plane at t = {t}"))
    return out


def render_isosurfaces(d, figs):
    """The Q isosurfaces of every run at the last image time, by render_q.py in a child
    process (xvfb-run when no display). Returns (html, note)."""
    import shutil
    import subprocess

    q = [im for im in d.metrics.get("images") or [] if im.get("kind") == "q_field" and im.get("threshold") is not None]
    if not q:
        return "", "compare wrote no Q fields (a 3D run without vortical regions, or an older compare)."
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "render_q.py")
    t = q[0].get("time")
    out = os.path.join(figs.dir, f"q_isosurface_t{t:.4f}.png")
    specs = [f"{os.path.join(d.compare_dir, im['file'])}:{im['run']}:{im['threshold']!r}" for im in q]
    cmd = [sys.executable, script, out, f"Q isosurfaces at t = {fmt(t)}: each run at its own vortex threshold, {fmt(d.settings.get('q_threshold'))} of its mean squared rotation rate"] + specs
    if not os.environ.get("DISPLAY"):
        xvfb = shutil.which("xvfb-run")
        if not xvfb:
            return "", ("not rendered: no display and no xvfb-run (Debian's VTK renders off-screen only through X; "
                        "install xvfb). The Q fields are in " + ", ".join(html.escape(im["file"]) for im in q) + ".")
        cmd = [xvfb, "-a", "-s", "-screen 0 1600x1200x24"] + cmd
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    except (OSError, subprocess.TimeoutExpired) as e:
        return "", f"not rendered: {html.escape(str(e))}"
    if r.returncode != 0 or not os.path.exists(out):
        return "", f"not rendered: render_q.py exited {r.returncode}: {html.escape((r.stderr or '').strip()[-400:])}"
    return img_tag(out, f"Q isosurfaces at t = {t}"), ""


def images_3d_section(d, figs):
    mags = magnitude_figures(d, figs)
    iso, note = render_isosurfaces(d, figs)
    if not mags and not iso and not note:
        return ""
    intro = ("The mid-plane z = middle of every run: speed |v| and vorticity magnitude |ω| (each on [0, the 99.5th "
             "percentile over the bulk of every run]; masked points grey). Then the Q-criterion isosurface of each run at "
             "its own vortex threshold Q = q_threshold ⟨|Ω|²⟩ (the surfaces compare counts as vortices), coloured by height z, rendered "
             "off-screen with VTK; solids grey.")
    body = "\n".join(mags) + "<h3>Q isosurfaces</h3>" + (iso or f"<p>{note}</p>")
    return section("3D fields", body, "fields3d", intro)


def microrotation_spectrum_figure(d, figs, cols):
    """3D: the mean shell spectrum of the microrotation (APIC runs), Theta-scaled so that it
    integrates to Theta/2 <|w|^2>, beside the velocity spectrum of the same runs."""
    key = lambda lab, sig: (lab, RATIO_REGION, "shell_mean", sig)  # noqa: E731
    have = [lab for lab in d.labels if key(lab, "microrotation") in d.spectra]
    if not have:
        return None
    kmax = d.settings.get("k_nyquist") or float("inf")
    fig, ax = plt.subplots(figsize=(7.5, 4.6))
    for lab in have:
        pts = positive(*d.spectra[key(lab, "microrotation")], kmax)
        if pts:
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], color=cols[lab], lw=1.6, label=f"{lab}: microrotation")
        vel = d.spectra.get(key(lab, "velocity"))
        if vel:
            pv = positive(*vel, kmax)
            ax.loglog([p[0] for p in pv], [p[1] for p in pv], color=cols[lab], lw=0.9, ls=":", label=f"{lab}: velocity")
    ax.set_xlabel("k (rad / length)")
    ax.set_ylabel("E(k)")
    ax.set_title(f"Microrotation spectra (Θ/2|w|², {RATIO_REGION}) and velocity (dotted), time mean")
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=7)
    return figs.save(fig, "spectra_microrotation.png", "microrotation shell spectra")


def pdf_3d_figure(d, figs, cols):
    """3D: the PDFs of each vorticity component and of |ω| (bulk, pooled over the window)."""
    signals = [("vorticity_x", "ω_x"), ("vorticity_y", "ω_y"), ("vorticity_z", "ω_z"), ("vorticity_magnitude", "|ω|")]
    if not any((lab, RATIO_REGION, "pooled", s) in d.pdf for lab in d.labels for s, _ in signals):
        return None
    fig, axs = plt.subplots(1, 4, figsize=(18, 3.9))
    for ax, (sig, name) in zip(axs, signals):
        plot_pdfs(ax, d, cols, sig, 2.0, 1.3)
        ax.set_xlabel(name)
        ax.set_ylabel("probability density")
        ax.set_title(f"PDF of {name} ({RATIO_REGION})")
        ax.grid(True, which="both", alpha=0.25)
    axs[0].legend(fontsize=7)
    fig.tight_layout()
    return figs.save(fig, "vorticity_pdf_3d.png", "vorticity component and magnitude PDFs")


# ---------------------------------------------------------------- sections


def section(title, body, anchor, intro=""):
    intro_html = f'<p class="intro">{intro}</p>' if intro else ""
    return f'<section id="{anchor}"><h2>{html.escape(title)}</h2>{intro_html}{body}</section>'


def params_text(r):
    p = r.get("parameters") or {}
    if r.get("solver") == "openfoam":
        return f"OpenFOAM {p.get('openfoam_solver', '')}, {p.get('mesh', '')} mesh"
    return f"{p.get('model', '?')}, nu_t = {fmt(p.get('nu_t'))}, Θ = {fmt(p.get('theta'))}"


def added_turbulence_section(d, fig):
    base = d.baseline()
    rows = []
    for r in d.runs[1:]:
        at = r.get("added_turbulence") or {}
        vs_ref, vs0 = at.get("vs_reference") or {}, at.get("vs_nut0") or {}
        e_v, se_v = d.average(r, "error_velocity_l2_rel", RATIO_REGION)
        e_w, se_w = d.average(r, "error_vorticity_l2_rel", RATIO_REGION)
        rows.append([html.escape(r.get("label", "?")), params_text(r)]
                    + [fmt_ratio(vs_ref.get(q)) for q, _ in QUANTITIES]
                    + [fmt_ratio(vs0.get(q)) if at.get("vs_nut0") else "&ndash;" for q, _ in QUANTITIES]
                    + [fmt_pm(e_v, se_v, 3), fmt_pm(e_w, se_w, 3)])
    headers = (["run", "model"] + [f"{n}<br>vs reference" for _, n in QUANTITIES] + [f"{n}<br>vs nu_t = 0" for _, n in QUANTITIES]
               + ["velocity error<br>L2 rel.", "vorticity error<br>L2 rel."])
    mesh, mesh_text = d.reference_mesh()
    band = d.settings.get("wall_band")
    g = d.metrics.get("grid") or {}
    intro = (f"Time means over t ≥ {fmt((d.reference.get('summary') or {}).get('from'))} of the <b>bulk</b> "
             f"(the fluid points more than {fmt(band)} cells from walls, solids and non-periodic sides: "
             f"{fmt(g.get('bulk_points'))} of {fmt(g.get('fluid_points'))} points) of each run, divided by the reference "
             f"({html.escape(d.labels[0])}) and by the plain APIC run (nu_t = 0"
             + (f", {html.escape(base.get('label', ''))}" if base else ": none in this batch") + "). "
             f"The reference is OpenFOAM on {mesh_text}. "
             f"High-k energy is the spectrum summed above k_cut = {fmt(d.settings.get('k_cut'))} "
             f"({fmt(d.settings.get('high_k_fraction'))} of the Nyquist wavenumber). "
             "± is one standard error of the ratio of time means, from the autocorrelation of the paired per-frame "
             "series (effective sample size); red/blue: the ratio is more than two standard errors from 1, grey: it is not. "
             "The error columns (bulk, ± one standard error) say whether the rest of the flow stays close to the reference.")
    return section("Added turbulence", findings_html(d) + table(headers, rows, "num") + (fig or ""), "added", intro)


def findings_html(d):
    """One sentence per run: the answer the page exists for, in words, with uncertainties."""
    base = d.baseline()
    base_change = ((base or {}).get("energy_budget") or {}).get("total_change")
    items = []
    for r in d.runs[1:]:
        at = r.get("added_turbulence") or {}
        vs_ref, vs0 = at.get("vs_reference") or {}, at.get("vs_nut0") or {}
        parts = [f"<b>{html.escape(r.get('label', '?'))}</b> ({params_text(r)}): bulk high-k energy "
                 f"{fmt_ratio(vs_ref.get('high_k_energy'))} the reference's"]
        if at.get("vs_nut0"):
            parts.append(f" and {fmt_ratio(vs0.get('high_k_energy'))} the nu_t = 0 run's; bulk enstrophy "
                         f"{fmt_ratio(vs0.get('enstrophy'))} the nu_t = 0 run's and {fmt_ratio(vs_ref.get('enstrophy'))} "
                         "the reference's")
        else:
            parts.append(f"; bulk enstrophy {fmt_ratio(vs_ref.get('enstrophy'))} the reference's")
        parts.append(f"; vortex count {fmt_ratio(vs_ref.get('vortex_count'))} the reference's")
        b = r.get("energy_budget") or {}
        exch, tot = (b.get("measured_change") or {}).get("exchange"), b.get("total_change")
        if exch is not None and tot is not None and (b.get("injection") or 0) > 0:
            parts.append(f"; the micropolar exchange added a net {fmt(exch)} of energy (injection {fmt(b.get('injection'))} "
                         f"minus its own dissipation {fmt(b.get('dissipation'))})")
            if base_change is not None and r is not base and tot != base_change:
                parts.append(f", against a total energy change {fmt(tot - base_change)} above the nu_t = 0 run's: "
                             f"the exchange accounts for {fmt(exch / (tot - base_change), 3)} of that surplus")
        items.append("<li>" + "".join(parts) + ".</li>")
    return "<ul class=\"findings\">" + "".join(items) + "</ul>" if items else ""


def summary_section(d):
    qs = ["kinetic_energy", "enstrophy", "vorticity_rms", "vorticity_skewness", "vorticity_flatness", "vortex_count",
          "high_k_energy", "microrotation_energy", "error_velocity_l2_rel"]
    rows = []
    for r in d.runs:
        for region in ("whole", "bulk", "band"):
            rows.append([html.escape(r.get("label", "?")), region] + [fmt_pm(*d.average(r, q, region), 3) for q in qs])
    g = d.metrics.get("grid") or {}
    return section("Time-averaged statistics", table(["run", "region"] + [q.replace("_", " ") for q in qs], rows, "num"),
                   "summary",
                   f"Means ± one standard error over the averaging window (standard error from the series' autocorrelation "
                   f"time: the frames of a run are not independent). Regions: whole ({fmt(g.get('fluid_points'))} points, "
                   f"the common mask), band ({fmt(g.get('band_points'))} points within {fmt(d.settings.get('wall_band'))} "
                   f"cells of walls, solids and non-periodic sides) and bulk ({fmt(g.get('bulk_points'))} points, the rest).")


def budget_section(d, fig):
    runs = [r for r in d.runs if r.get("energy_budget")]
    if not runs:
        return section("Energy budget", "<p>No APIC run recorded an energy budget (run.json).</p>", "budget")
    base = d.baseline()
    base_change = ((base or {}).get("energy_budget") or {}).get("total_change")
    phases = []
    for r in runs:
        for ph in (r["energy_budget"].get("measured_change") or {}):
            if ph not in phases:
                phases.append(ph)
    rows, phase_rows = [], []
    for r in runs:
        b = r["energy_budget"]
        inj, dis, tot = b.get("injection"), b.get("dissipation"), b.get("total_change")
        pred, exch = b.get("predicted_exchange_change"), (b.get("measured_change") or {}).get("exchange")
        surplus = tot - base_change if (tot is not None and base_change is not None and r is not base) else None
        rows.append([html.escape(r.get("label", "?")), fmt(b.get("kinetic_energy_start")), fmt(b.get("kinetic_energy_end")),
                     fmt(b.get("microrotation_energy_end")), fmt(tot), fmt(inj), fmt(dis), fmt(pred), fmt(exch),
                     fmt(exch / pred, 3) if pred and exch is not None else "&ndash;", fmt(surplus),
                     fmt(exch / surplus, 3) if surplus and exch is not None else "&ndash;"])
        phase_rows.append([html.escape(r.get("label", "?"))] + [fmt((b.get("measured_change") or {}).get(ph)) for ph in phases])
    headers = ["run", "E start", "E end (kinetic)", "microrotation E end", "total_change",
               "injection<br>(nu_t/2)|curl v|²", "dissipation<br>(nu_t/2)|curl v − 2w|²", "predicted_exchange_change",
               "measured_change.exchange", "measured / predicted", "total_change minus the nu_t = 0 run's",
               "measured_change.exchange / that surplus"]
    intro = ("The micropolar exchange changes the energy E = ½|v|² + Θ/2|w|² by "
             "dE/dt = (nu_t/2)|curl v|² − (nu_t/2)|curl v − 2w|² (the graphics model adds no viscosity to balance "
             "the first term, so it grows unless nu ≥ nu_t/2). The names are run.json's (data_formats/run_json.md): "
             "injection and dissipation sum both terms over the steps; measured_change.exchange is the energy change of "
             "the exchange substep itself. The last two columns compare the run's total energy change with the plain APIC "
             "run's and say how much of the surplus the exchange accounts for (1 = all of it): energy the equations inject, "
             "not turbulence the model resolves. Energies per unit mass.")
    body = table(headers, rows, "num")
    if phases:
        body += ("<h3>measured_change per phase (summed over the run)</h3>"
                 + table(["run"] + [html.escape(p) for p in phases], phase_rows, "num"))
    return section("Energy budget", body + (fig or ""), "budget", intro)


def benchmark_section(d):
    checks = d.metrics.get("benchmark_checks") or []
    benches = [(r, r.get("benchmark")) for r in d.runs if r.get("benchmark")]
    notes = []
    for r in d.runs:
        b = r.get("benchmark") or {}
        if b.get("strouhal_note"):
            notes.append(f"<li>{html.escape(r.get('label', '?'))}: no Strouhal number: {html.escape(b['strouhal_note'])}</li>")
        for sig, p in (r.get("probes") or {}).items():
            if p.get("note"):
                notes.append(f"<li>{html.escape(r.get('label', '?'))}, probe {html.escape(sig)}: no peak frequency: "
                             f"{html.escape(p['note'])}</li>")
    body = ""
    if not checks:
        body += ("<p>This case has no published benchmark (no <code>[benchmark]</code> table in the case file), so no "
                 "benchmark rows are shown. Forces and probe signals are in each run's forces.csv and probes.csv"
                 + (", and their temporal spectra in the spectra section." if benches else ".") + "</p>")
    else:
        rows = [[html.escape(str(c.get("quantity"))), html.escape(str(c.get("run"))), fmt(c.get("value")),
                 f"[{fmt(c.get('low'))}, {fmt(c.get('high'))}]",
                 '<span class="pass">pass</span>' if c.get("pass") else '<span class="fail">outside</span>'] for c in checks]
        body += "<h3>Against the published intervals in the case ([benchmark]; for channel_2d Schäfer &amp; Turek 1996, 2D-2)</h3>"
        body += table(["quantity", "run", "value", "published", ""], rows, "num")
    if benches:
        body += forces_table(benches)
    probe_rows = [[html.escape(r.get("label", "?")), html.escape(sig), fmt(p.get("peak_frequency")), fmt(p.get("strouhal")),
                   fmt(p.get("psd_floor")), fmt(p.get("psd_floor_ratio"))]
                  for r in d.runs for sig, p in sorted((r.get("probes") or {}).items()) if p.get("psd_floor") is not None]
    if probe_rows:
        body += ("<h3>Probe signals: peak and noise floor</h3><p>The floor of each probe signal's PSD above its own third "
                 "harmonic (3.5 times its peak frequency, to f = 100), as the lift's above.</p>")
        body += table(["run", "signal", "peak frequency", "St", "PSD floor", "floor / peak"], probe_rows, "num")
    if notes:
        body += ("<p>A Strouhal number or peak frequency is given only when the window holds at least 3 periods of the "
                 "highest PSD bin and that bin stands at least 20 times above the median bin:</p><ul>" + "".join(notes) + "</ul>")
    return section("Benchmark", body, "benchmark")


def forces_table(benches):
    """Each run's BENCH (metrics.md; compare/benchmarks.md "Forces"): St both ways, c_D and c_L raw
    and filtered, and the lift PSD's noise floor above the third harmonic beside St, with the
    reference velocity and length St and the coefficients use."""
    rows = []
    for r, b in benches:
        floor = (b.get("lift_psd") or {}).get("floor") or {}
        rows.append([html.escape(r.get("label", "?")), html.escape(str(b.get("obstacle", ""))), fmt(b.get("strouhal")),
                     fmt(b.get("crossing_strouhal")), fmt(floor.get("median")), fmt(floor.get("ratio")),
                     fmt(b.get("cd_mean")), f"{fmt(b.get('cd_max'))} / {fmt(b.get('cd_max_filtered'))}",
                     f"{fmt(b.get('cl_max'))} / {fmt(b.get('cl_max_filtered'))}",
                     f"{fmt(b.get('cl_amplitude'))} / {fmt(b.get('cl_amplitude_filtered'))}", fmt(b.get("lift_frequency")),
                     fmt(b.get("reference_velocity")), fmt(b.get("reference_length"))])
    b0 = benches[0][1]
    window = fmt(b0.get("filter_window"))
    intro = ("<h3>Forces on the obstacle (t ≥ average_from)</h3><p>St = f L / U with the reference velocity U and length L "
             "in the last two columns (the case's obstacle.reference, the scale forces.csv's head states for c_D and c_L too). "
             "St is the peak of the c_L Hann PSD (what the [benchmark] rows gate), St (crossings) the mean period between "
             "upward zero crossings of the filtered c_L. Raw / filtered: before and after a centred moving average over "
             f"{window} time units. The c_L PSD floor is the median of the raw c_L's Kaiser-windowed PSD over "
             "3.5 f_L ≤ f ≤ 100 (above the third harmonic), and floor / peak its ratio to the shedding line's bin.</p>")
    return intro + table(["run", "obstacle", "St", "St (crossings)", "c_L PSD floor", "floor / peak", "c_D mean",
                          "c_D max raw / filtered", "c_L max raw / filtered", "c_L amplitude raw / filtered",
                          "lift frequency", "U", "L"], rows, "num")


def resolved_fraction(x):
    """2 nu Z / (-dE/dt) per frame of a DISSIPATION object, and at the -dE/dt peak (2 nu Z
    interpolated linearly to the peak time); None where -dE/dt is not positive."""
    t, eps, eps_z = x.get("time") or [], x.get("dissipation") or [], x.get("enstrophy_dissipation") or []
    series = [(a, z / e) for a, e, z in zip(t, eps, eps_z)
              if e is not None and z is not None and math.isfinite(e) and math.isfinite(z) and e > 0]
    p = x.get("peak")
    at_peak = None
    if isinstance(p, dict) and p.get("time") is not None and p.get("value") and len(t) >= 2:
        tp = p["time"]
        for i in range(len(t) - 1):
            if t[i] <= tp <= t[i + 1] and None not in (eps_z[i], eps_z[i + 1]):
                s = (tp - t[i]) / (t[i + 1] - t[i]) if t[i + 1] > t[i] else 0.0
                at_peak = ((1 - s) * eps_z[i] + s * eps_z[i + 1]) / p["value"]
                break
    return series, at_peak


def dissipation_section(d, figs, cols):
    """The decay of the 3D Taylor-Green vortex (metrics.md DISSIPATION, compare/benchmarks.md):
    -dE/dt and 2 nu Z of every run (the reference solver's too) over time against the DNS,
    the resolved fraction 2 nu Z / (-dE/dt), and their peaks and errors. None when no run
    has it (any other initial field)."""
    runs = [(r.get("label", "?"), r.get("dissipation")) for r in d.runs if isinstance(r.get("dissipation"), dict)]
    if not runs:
        return None
    dns = next((x["reference"] for _, x in runs if isinstance(x.get("reference"), dict)), None)
    fig, (ax_e, ax_r, ax_k) = plt.subplots(1, 3, figsize=(16, 4.4))
    if dns and isinstance(dns.get("curve"), dict):
        # The DNS over the runs' time range (and a tenth more), so a short run is not a speck.
        end = 1.1 * max((max(x["time"]) for _, x in runs if x.get("time")), default=float("inf"))
        c = dns["curve"]
        keep = [i for i, t in enumerate(c["time"]) if t <= end]
        ax_e.plot([c["time"][i] for i in keep], [c["dissipation"][i] for i in keep], color="0.55", lw=4, alpha=0.6,
                  label="DNS 512³ (−dE/dt)")
        ax_k.plot([c["time"][i] for i in keep], [c["kinetic_energy"][i] for i in keep], color="0.55", lw=4, alpha=0.6,
                  label="DNS 512³")
        # The DNS resolves its dissipation: 2 nu Z = -dE/dt (to 1e-4).
        ax_r.axhline(1.0, color="0.55", lw=4, alpha=0.6, label="DNS 512³ (resolved)")
    fractions = {}
    for lab, x in runs:
        col = cols.get(lab, "tab:blue")
        ax_e.plot(x["time"], x["dissipation"], color=col, lw=1.6, label=f"{lab}: −dE/dt")
        ax_e.plot(x["time"], x["enstrophy_dissipation"], color=col, lw=1.2, ls="--", label=f"{lab}: 2ν⟨Z⟩")
        ax_k.plot(x["time"], x["kinetic_energy"], color=col, lw=1.6, label=lab)
        series, at_peak = resolved_fraction(x)
        fractions[lab] = at_peak
        ax_r.plot([a for a, _ in series], [f for _, f in series], color=col, lw=1.6, label=lab)
        p = x.get("peak")
        if at_peak is not None:
            ax_r.plot([p["time"]], [at_peak], "o", color=col, ms=5)
    ax_e.set_title("dissipation: −dE/dt (solid) and 2ν⟨Z⟩ (dashed)")
    ax_e.set_ylabel("ε (per unit mass)")
    ax_r.set_title("resolved fraction 2ν⟨Z⟩ / (−dE/dt) (dot: at the −dE/dt peak)")
    ax_r.set_ylabel("2ν⟨Z⟩ / (−dE/dt)")
    # Early frames, where -dE/dt is tiny, can put the ratio far off: show 0..1.5.
    ax_r.set_ylim(0, 1.5)
    ax_k.set_title("kinetic energy E = ½⟨|u|²⟩")
    ax_k.set_ylabel("E (per unit mass)")
    for ax in (ax_e, ax_r, ax_k):
        ax.set_xlabel("t")
        ax.grid(True, alpha=0.25)
        ax.legend(fontsize=7)
    fig.tight_layout()
    img = figs.save(fig, "dissipation.png",
                    "dissipation rate, its resolved fraction and the kinetic energy of every run against the DNS")

    def peak(p):
        return f"{fmt(p.get('value'))} at t = {fmt(p.get('time'), 3)}" if isinstance(p, dict) else "–"

    rows = []
    if dns:
        rows.append(["DNS (van Rees et al. 2011)", peak(dns.get("peak")), peak(dns.get("peak")), "1", "1", "0", "–", "–",
                     "–"])
    for lab, x in runs:
        r = x.get("reference") if isinstance(x.get("reference"), dict) else {}
        rows.append([html.escape(lab), peak(x.get("peak")), peak(x.get("enstrophy_peak")), fmt(fractions.get(lab), 3),
                     fmt(r.get("peak_ratio")), fmt(r.get("peak_time_shift"), 3), fmt(r.get("dissipation_error_l2")),
                     fmt(r.get("enstrophy_dissipation_error_l2")), fmt(r.get("kinetic_energy_error_l2"))])
    body = img + table(["run", "peak −dE/dt", "peak 2ν⟨Z⟩", "2ν⟨Z⟩ / −dE/dt at its peak", "peak / DNS",
                        "peak t − DNS", "L2 error −dE/dt", "L2 error 2ν⟨Z⟩", "L2 error E"], rows, "num")
    notes = sorted({x.get("reference_note") for _, x in runs if x.get("reference_note")})
    if notes:
        body += "<p>No DNS comparison: " + html.escape("; ".join(notes)) + ".</p>"
    src = html.escape(dns.get("source", "")) if dns else ""
    intro = ("−dE/dt from each run's kinetic-energy history (second-order differences between frames) is all the "
             "energy the run removes, the scheme's included; 2ν⟨Z⟩ from its enstrophy is the resolved viscous part. "
             "They agree in a resolved run (in the DNS to 1e-4); where 2ν⟨Z⟩ falls below −dE/dt the grid cannot hold the "
             "small scales and the numerical dissipation takes the rest: the middle panel and the table's fourth "
             "column give that resolved fraction (at the −dE/dt peak, 2ν⟨Z⟩ interpolated to the peak's time). "
             "L2 errors are relative, over the frames inside "
             "the DNS's t = 0..20" + (f"; DNS: {src}" if src else "") + " (compare/benchmarks.md).")
    return section("Taylor-Green decay against the DNS", body, "dissipation", intro)


def images_section(d, figs):
    parts = field_figures(d, figs)
    if not parts:
        return section("Field images", "<p>compare wrote no vorticity slices.</p>", "images")
    pngs = [im for im in d.metrics.get("images") or [] if im.get("file", "").endswith(".png")]
    files = ", ".join(link(os.path.join(d.compare_dir, im["file"]), os.path.basename(im["file"]), os.path.join(d.run_dir, "report"))
                      for im in pngs)
    intro = ("Vorticity ω_z as compare resampled it (masked points grey; the dotted line bounds the bulk). The colour range "
             "is the 99.5th percentile of |ω_z| over the bulk of every run, so a few extreme cells at a wall do not wash "
             "out the shear layer; values beyond it saturate. Every difference panel at one time shares one range. "
             "The same pictures straight from compare (VTK): " + files + ".")
    return section("Field images", "\n".join(parts), "images", intro)


def record_section(d):
    rows = []
    for r in d.runs:
        rec = r.get("record") or {}
        pi = rec.get("pressure_iterations") or {}
        wall = rec.get("wall_seconds")
        log = rec.get("log")
        rows.append([html.escape(r.get("label", "?")), html.escape(str(r.get("solver", ""))), fmt(wall),
                     fmt(rec.get("solver_seconds")) if r.get("solver") == "openfoam" else "&ndash;",
                     fmt(rec.get("steps")), fmt(pi.get("mean"), 3), fmt(pi.get("max")),
                     html.escape(str(rec.get("status") or "")),
                     link(log, os.path.basename(log), os.path.join(d.run_dir, "report")) if log else "&ndash;"])
    intro = ("What each solver recorded: wall seconds of the whole run (OpenFOAM: mesh utilities and solver, plus reconstructPar and foamToVTK when asked for; "
             "the solver alone in the next column), time steps, and pressure-solver iterations per step (APIC: MGPCG; "
             "OpenFOAM: every p solve of the PIMPLE correctors of a step added). Wall times depend on the machine's load.")
    return section("Runs: time, steps, pressure iterations",
                   table(["run", "solver", "wall s", "solver s", "steps", "p iterations / step (mean)", "max", "status", "log"],
                         rows, "num"), "record", intro)


def parameters_section(d):
    keys = []
    for r in d.runs:
        for k in (r.get("parameters") or {}):
            if k not in keys:
                keys.append(k)
    rows = []
    for r in d.runs:
        p = r.get("parameters") or {}
        rows.append([html.escape(r.get("label", "?")), html.escape(str(r.get("solver", ""))), fmt(r.get("frames_read"))]
                    + [html.escape(", ".join(p[k])) if isinstance(p.get(k), list) else fmt(p.get(k)) for k in keys])
    body = table(["run", "solver", "frames"] + [html.escape(k) for k in keys], rows, "num")
    g = d.metrics.get("grid") or {}
    s = d.settings
    kv = [("case", (d.metrics.get("case") or {}).get("name")), ("case file", (d.metrics.get("case") or {}).get("file")),
          ("grid cells", " × ".join(str(c) for c in (g.get("cells") or [])[: d.dim])), ("spacing h", g.get("spacing")),
          ("fluid points", g.get("fluid_points")), ("bulk points", g.get("bulk_points")), ("band points", g.get("band_points")),
          ("wall_band (cells)", s.get("wall_band")), ("k_cut", s.get("k_cut")), ("k_nyquist", s.get("k_nyquist")),
          ("average from", s.get("average_from")), ("comparison times", len(s.get("times") or [])), ("window", s.get("window"))]
    body += table(["setting", "value"], [[html.escape(k), fmt(v) if not isinstance(v, list) else html.escape(str(v))]
                                         for k, v in kv], "kv")
    return section("Run parameters", body, "parameters")


def files_html(d):
    base = os.path.join(d.run_dir, "report")
    items = [link(os.path.join(d.compare_dir, f), f, base) for f in ("metrics.json", "series.csv", "spectra.csv", "pdf.csv")]
    logs = []
    logdir = os.path.join(d.run_dir, "logs")
    if os.path.isdir(logdir):
        logs = [link(os.path.join(logdir, f), f, base) for f in sorted(os.listdir(logdir)) if f.endswith(".log")]
    if d.pair:
        items.append(link(os.path.join(d.run_dir, "pair.json"), "pair.json", base))
    out = "<p class=\"files\">Data: " + " · ".join(items)
    if logs:
        out += " &middot; logs: " + " · ".join(logs)
    return out + " (schema: data_formats/metrics.md)</p>"


def failures_html(d):
    if not d.pair:
        return ""
    failed = [s for s in d.pair.get("steps", []) if s.get("status") == "failed"]
    if not failed:
        return ""
    parts = ['<div class="failed"><h2>Failed steps</h2><p>These steps of the batch failed; the rest were compared '
             'and are shown below.</p>']
    for s in failed:
        log = os.path.join(d.run_dir, s.get("log", ""))
        tail = ""
        if s.get("log") and os.path.exists(log):
            with open(log, errors="replace") as f:
                tail = "".join(f.readlines()[-15:])
        parts.append(f"<h3>{html.escape(s.get('name', '?'))}: {html.escape(s.get('failure', 'failed'))}</h3>"
                     f"<p>log: {link(log, log, os.path.join(d.run_dir, 'report'))}</p><pre>{html.escape(tail)}</pre>")
    parts.append("</div>")
    return "\n".join(parts)


def provenance_section(d, script_args):
    body = ""
    prov = d.metrics.get("provenance") or {}
    body += "<h3>compare</h3>" + table(["key", "value"], [[html.escape(k), html.escape(str(v))] for k, v in prov.items()], "kv")
    if d.pair:
        p = d.pair
        pair_rows = [[k, p.get(k, "")] for k in ("case", "overrides")] + list((p.get("provenance") or {}).items())
        body += "<h3>pair batch</h3>" + table(["key", "value"], [[html.escape(k), html.escape(str(v))] for k, v in pair_rows],
                                              "kv")
        rows = []
        for s in p.get("steps", []):
            if s.get("name") == "report" and s.get("status") == "running":
                continue  # this page, being written
            secs = s.get("seconds")
            rows.append([html.escape(s.get("name", "")), html.escape(s.get("kind", "")),
                         f'<span class="{"fail" if s.get("status") == "failed" else "pass"}">{html.escape(s.get("status", ""))}</span>',
                         fmt(secs) + " s" if secs is not None else "&ndash;", html.escape(s.get("failure", "")),
                         link(os.path.join(d.run_dir, s.get("log", "")), s.get("log", ""), os.path.join(d.run_dir, "report"))
                         if s.get("log") else ""])
        body += table(["step", "kind", "status", "time", "failure", "log"], rows)
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    body += "<h3>report</h3>" + table(["key", "value"], [["written", now], ["host", html.escape(socket.gethostname())],
                                                          ["by", html.escape(" ".join(script_args))],
                                                          ["matplotlib", matplotlib.__version__]], "kv")
    return section("Provenance", body, "provenance")


def against_section(d, other):
    """Every flat metric of this batch beside the other's (same key), the difference, and
    whether it exceeds two combined standard errors (where both have one)."""
    a, b = d.flat, other.flat
    rows = []
    for k in sorted(set(a) | set(b)):
        if k.endswith("_stderr"):
            continue
        va, vb = a.get(k), b.get(k)
        sa, sb = a.get(k + "_stderr"), b.get(k + "_stderr")
        diff = va - vb if va is not None and vb is not None else None
        rel = diff / abs(vb) if diff is not None and vb else None
        sig = "&ndash;"
        if diff is not None and sa is not None and sb is not None:
            s = math.hypot(sa, sb)
            sig = ('<span class="up">yes</span>' if abs(diff) > 2 * s else "no") if s > 0 else ("yes" if diff else "no")
        rows.append([html.escape(k), fmt_pm(va, sa), fmt_pm(vb, sb), fmt(diff), fmt(rel, 3) if rel is not None else "&ndash;", sig])
    ga, gb = d.metrics.get("grid") or {}, other.metrics.get("grid") or {}
    intro = (f"This batch (A: {html.escape(os.path.abspath(d.run_dir))}, grid {fmt(' × '.join(map(str, (ga.get('cells') or [])[:d.dim])))}, "
             f"revision {html.escape(str((d.metrics.get('provenance') or {}).get('git_revision')))}) against "
             f"B: {html.escape(os.path.abspath(other.run_dir))} (grid {fmt(' × '.join(map(str, (gb.get('cells') or [])[:other.dim])))}, "
             f"revision {html.escape(str((other.metrics.get('provenance') or {}).get('git_revision')))}). Every metric of the flat "
             "map; 'beyond 2σ': |A − B| exceeds twice the combined standard error (only where both carry one).")
    return section("Against another batch", table(["metric", "A", "B", "A − B", "(A − B) / |B|", "beyond 2σ"], rows, "num"),
                   "against", intro)


CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;margin:0 auto;max-width:1300px;padding:1em 2em;color:#222}
h1{margin-bottom:0.2em} h2{border-bottom:2px solid #ccd;padding-bottom:0.2em;margin-top:1.6em}
nav a{margin-right:1em} .intro{color:#444;max-width:75em}
table{border-collapse:collapse;margin:0.6em 0 1em 0;font-size:0.92em}
th,td{border:1px solid #ccd;padding:0.25em 0.6em;text-align:left;vertical-align:top}
th{background:#eef} table.num td{text-align:right} table.num td:first-child{text-align:left}
.up{color:#b03000;font-weight:600} .down{color:#0050a0;font-weight:600} .same{color:#666}
.pass{color:#107010;font-weight:600} .fail{color:#c00000;font-weight:600}
.failed{border:2px solid #c00000;background:#fff3f3;padding:0.5em 1em;margin:1em 0}
.failed pre{background:#fff;border:1px solid #ecc;padding:0.5em;overflow-x:auto}
img.fig{max-width:100%;display:block;margin:0.5em 0} ul.findings li{margin:0.3em 0} .files{font-size:0.9em}
"""

# Records how many images the browser decoded (used by the browser test; harmless otherwise).
IMAGE_CHECK = """<script>
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  var el = document.getElementById('image-check');
  el.setAttribute('data-loaded', ok); el.setAttribute('data-total', imgs.length);
  el.textContent = ok + ' of ' + imgs.length + ' images loaded';
});
</script>"""


def page(title, header, nav, body):
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>{CSS}</style></head><body>
<h1>{html.escape(title)}</h1>
{header} &middot; <span id="image-check"></span>
<nav>{nav}</nav>
{body}
{IMAGE_CHECK}
</body></html>
"""


def write_report(run_dir, against, script_args):
    d = RunData(run_dir)
    if d.dim == 3:
        LABELS["vortex_count"] = "vortex count (Q-criterion)"
    other = RunData(against) if against else None
    out_dir = os.path.join(run_dir, "report")
    os.makedirs(out_dir, exist_ok=True)
    figs = Figures(out_dir)
    cols = colours(d.labels)
    case = (d.metrics.get("case") or {}).get("name", "?")
    print(f"report: {len(d.runs)} runs ({', '.join(d.labels)}), writing figures", flush=True)
    slope = "k<sup>-3</sup> (2D enstrophy cascade)" if d.dim == 2 else "k<sup>-5/3</sup> (3D inertial range)"
    spec, spec_other = spectrum_figure(d, figs, cols), other_spectra_figure(d, figs, cols)
    spec_micro = microrotation_spectrum_figure(d, figs, cols) if d.dim == 3 else None
    sections = [
        added_turbulence_section(d, added_figure(d, figs, cols)),
        section("Energy spectra", (spec or "<p>spectra.csv has no mean shell spectrum.</p>") + (spec_other or "")
                + (spec_micro or ""), "spectra",
                f"Shell-summed E(k) of the bulk averaged over the window, with the guide slope {slope} on every spatial "
                "spectrum; the middle panel divides each run by the reference, the right one by the nu_t = 0 run, so "
                "energy a run adds at high k shows as a curve above 1 right of k_cut."),
        section("Energy and enstrophy over time", series_figure(d, figs, cols) or "<p>series.csv is empty.</p>", "series",
                "The shaded band is the averaging window of every time mean on this page."),
        section("Vorticity PDFs", (pdf_figure(d, figs, cols) or "<p>pdf.csv is empty.</p>")
                + ((pdf_3d_figure(d, figs, cols) or "") if d.dim == 3 else ""), "pdf",
                "Heavier tails than the reference mean more intense vortices."),
        images_section(d, figs),
        budget_section(d, budget_figure(d, figs, cols)),
        benchmark_section(d),
        dissipation_section(d, figs, cols) or "",
        summary_section(d),
        record_section(d),
        parameters_section(d),
    ]
    if d.dim == 3:
        # After the added-turbulence table: the 3D vortex statistics, what nu_t adds, the 3D fields.
        sections[1:1] = [vortex_3d_section(d), nut_adds_3d_section(d)]
        at = next(i for i, sct in enumerate(sections) if 'id="images"' in sct)
        sections.insert(at + 1, images_3d_section(d, figs))
    if other:
        sections.append(against_section(d, other))
    sections.append(provenance_section(d, script_args))
    anchors = [("added", "added turbulence"), ("spectra", "spectra"), ("series", "time series"), ("pdf", "PDFs"),
               ("images", "fields"), ("budget", "energy budget"), ("benchmark", "benchmark")] + \
              ([("dissipation", "TG decay")] if any(isinstance(r.get("dissipation"), dict) for r in d.runs) else []) + [
               ("summary", "statistics"),
               ("record", "runs"), ("parameters", "parameters")] + ([("against", "against B")] if other else []) + \
              [("provenance", "provenance")]
    if d.dim == 3:
        anchors[1:1] = [("vortex3d", "vortices (3D)"), ("nut3d", "what nu_t adds (3D)")]
        anchors.insert(anchors.index(("images", "fields")) + 1, ("fields3d", "3D fields"))
    nav = " ".join(f'<a href="#{a}">{t}</a>' for a, t in anchors)
    mesh, _ = d.reference_mesh()
    header = (f"<p>{html.escape(os.path.abspath(run_dir))} &middot; reference <b>{html.escape(d.labels[0])}</b> "
              f"(OpenFOAM, {html.escape(str(mesh))} mesh) &middot; runs: {html.escape(', '.join(d.labels[1:]))}</p>"
              + files_html(d))
    body = failures_html(d) + "".join(sections)
    path = os.path.join(out_dir, "index.html")
    with open(path, "w") as f:
        f.write(page(f"mpapic report: {case}", header, nav, body))
    print(f"report: {os.path.abspath(path)}", flush=True)


# ---------------------------------------------------------------- convergence study


def write_convergence_report(study_dir, script_args):
    cpath = os.path.join(study_dir, "convergence.json")
    c = read_json(cpath)
    if not isinstance(c, dict) or c.get("schema") != "mpapic.convergence":
        raise BadInput(f"{cpath}: schema: expected \"mpapic.convergence\"")
    out_dir = os.path.join(study_dir, "report")
    figs = Figures(out_dir)
    levels = c.get("levels") or []
    level_names = [" × ".join(str(n) for n in l.get("cells", [])) for l in levels]
    lrows = []
    for l, name in zip(levels, level_names):
        rep = os.path.join(study_dir, l.get("dir", ""), "report", "index.html")
        lrows.append([html.escape(name), fmt(l.get("h")), html.escape(l.get("status", "")), fmt(l.get("seconds")),
                      link(rep, "report", out_dir), link(os.path.join(study_dir, l.get("log", "")), "log", out_dir)])
    body = table(["level", "h", "status", "wall s", "report", "log"], lrows, "num")

    dist = c.get("distance") or []
    drows = []
    for r in dist:
        drows.append([html.escape(r["run"]), html.escape(r["distance"])] + [fmt(v, 3) for v in r.get("values", [])]
                     + [", ".join(fmt(o, 3) for o in r.get("orders", []))]
                     + ["yes" if r.get("shrinks") else ("no" if r.get("shrinks") is False else "&ndash;")])
    dist_html = table(["run", "distance from " + html.escape(c.get("reference", "the reference"))] + level_names
                      + ["observed order per refinement", "shrinks with h"], drows, "num") if drows else \
        "<p>Not every level was compared: no distance table.</p>"
    fig = None
    if dist:
        hs = [l.get("h") for l in levels]
        f, ax = plt.subplots(figsize=(7, 4.6))
        for r in dist:
            if "velocity L2" not in r["distance"] and "enstrophy" not in r["distance"]:
                continue
            pts = [(h, v) for h, v in zip(hs, r["values"]) if v]
            if pts:
                ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=f"{r['run']}: {r['distance']}")
        if ax.lines:
            h0, v0 = hs[0], max(l.get_ydata()[0] for l in ax.lines)
            ax.loglog([h0, hs[-1]], [v0, v0 * (hs[-1] / h0)], "k:", lw=1, label="h¹")
            ax.loglog([h0, hs[-1]], [v0, v0 * (hs[-1] / h0) ** 2], "k--", lw=1, label="h²")
            ax.set_xlabel("grid spacing h")
            ax.set_ylabel("distance from OpenFOAM")
            ax.set_title("APIC-OpenFOAM distance against h")
            ax.grid(True, which="both", alpha=0.25)
            ax.legend(fontsize=7)
            fig = figs.save(f, "distance.png", "distance from OpenFOAM against h")
        else:
            plt.close(f)
    show = ("kinetic_energy", "enstrophy", "bulk_kinetic_energy", "bulk_enstrophy", "final_kinetic_energy", "vortex_count",
            "error_velocity_l2_rel", "ratio_enstrophy", "ratio_enstrophy_vs_nut0", "ratio_high_k_energy", "cd_mean",
            "energy_total_change", "energy_measured_change_projection")
    mrows = []
    for r in c.get("metrics") or []:
        if r["quantity"] not in show:
            continue
        mrows.append([html.escape(r["run"]), html.escape(r["quantity"])] + [fmt(v) for v in r["values"]]
                     + [html.escape(r["behaviour"]), fmt(r.get("order"), 3), fmt(r.get("richardson")),
                        f"{100 * r['gci_fine']:.3g} %" if r.get("gci_fine") is not None else "&ndash;"])
    metrics_html = table(["run", "metric"] + level_names + ["behaviour", "observed order p", "Richardson estimate",
                                                            "GCI (finest)"], mrows, "num")
    intro = ("Each level is a full mpapic pair with domain.cells doubled. For a metric f on grids with spacing h, h/2, h/4 "
             "(f₃, f₂, f₁): observed order p = ln((f₃ − f₂)/(f₂ − f₁)) / ln 2, Richardson estimate f₁ + (f₁ − f₂)/(2ᵖ − 1), "
             "and the grid convergence index of the finest grid GCI = 1.25 |(f₁ − f₂)/f₁| / (2ᵖ − 1) (Roache; the three-grid "
             "procedure of ASME V&amp;V 20). 'oscillatory': the differences change sign, 'diverging': they grow; then no "
             "order is given. All metrics are in convergence.json; the table shows a selection.")
    body = (section("Levels", body, "levels")
            + section("Distance from OpenFOAM per level", dist_html + (fig or ""), "distance",
                      "The same distances at every level, each measured on that level's own grid; the order is "
                      "log₂(d(2h)/d(h)) between successive levels.")
            + section("Observed order, Richardson estimate, GCI", metrics_html, "metrics", intro)
            + section("Provenance", table(["key", "value"], [[k, html.escape(str(c.get(k)))] for k in
                                                              ("case", "case_file", "overrides", "nu_t")]
                                          + [[html.escape(k), html.escape(str(v))]
                                             for k, v in (c.get("provenance") or {}).items()]
                                          + [["report by", html.escape(" ".join(script_args))]], "kv"), "provenance"))
    nav = " ".join(f'<a href="#{a}">{t}</a>' for a, t in [("levels", "levels"), ("distance", "distance"),
                                                           ("metrics", "orders"), ("provenance", "provenance")])
    header = (f"<p>{html.escape(os.path.abspath(study_dir))} &middot; {len(levels)} levels &middot; "
              f"{link(cpath, 'convergence.json', out_dir)}</p>")
    path = os.path.join(out_dir, "index.html")
    with open(path, "w") as f:
        f.write(page(f"mpapic convergence: {c.get('case', '?')}", header, nav, body))
    print(f"report: {os.path.abspath(path)}", flush=True)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("other", nargs="?", help="a second batch to set beside RUN (same as --against)")
    ap.add_argument("--against", default=None)
    a = ap.parse_args(argv[1:])
    against = a.against or a.other
    try:
        if not os.path.exists(os.path.join(a.run, "compare", "metrics.json")) and \
                os.path.exists(os.path.join(a.run, "convergence.json")):
            write_convergence_report(a.run, ["mpapic report"] + argv[1:])
        else:
            write_report(a.run, against, ["mpapic report"] + argv[1:])
    except BadInput as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except (KeyError, TypeError, AttributeError, IndexError) as e:
        # A metrics.json that does not follow data_formats/metrics.md.
        print(f"error: {os.path.join(a.run, 'compare', 'metrics.json')}: unexpected content ({type(e).__name__}: {e})",
              file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
