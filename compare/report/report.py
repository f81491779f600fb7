#!/usr/bin/env python3
"""mpapic report RUN: writes RUN/report/index.html from RUN/compare/ (data_formats/metrics.md)
and RUN/pair.json (written by mpapic pair, optional).

One self-contained page (PNG figures embedded as base64, also kept in RUN/report/figures/;
no network): spectra with a guide slope, energy and enstrophy over time, vorticity PDFs,
field images side by side, the added-turbulence table, the micropolar energy budget per
phase, benchmark numbers, run parameters and provenance.
Plots: matplotlib, Agg backend. Exit 0 written, 2 bad input (message names file and key).
"""
import argparse
import base64
import csv
import datetime
import html
import io
import json
import math
import os
import socket
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402


class BadInput(Exception):
    pass


# ---------------------------------------------------------------- reading RUN/compare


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
        self.metrics = m = read_json(mpath)
        if not isinstance(m, dict) or m.get("schema") != "mpapic.metrics":
            raise BadInput(f"{mpath}: schema: expected \"mpapic.metrics\"")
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
        self.series = {}
        for row in read_csv(os.path.join(comp, "series.csv"), ["run", "time"]):
            self.series.setdefault(row["run"], []).append({k: (v if k == "run" else number(v)) for k, v in row.items()})
        self.spectra = {}
        for row in read_csv(os.path.join(comp, "spectra.csv"), ["run", "kind", "signal", "time", "k", "energy"]):
            key = (row["run"], row["kind"], row["signal"], row["time"])
            k, e = number(row["k"]), number(row["energy"])
            if k is not None and e is not None:
                self.spectra.setdefault(key, ([], []))
                self.spectra[key][0].append(k)
                self.spectra[key][1].append(e)
        self.pdf = {}
        for row in read_csv(os.path.join(comp, "pdf.csv"), ["run", "time", "bin_center", "density"]):
            c, d = number(row["bin_center"]), number(row["density"])
            if c is not None and d is not None:
                self.pdf.setdefault((row["run"], row["time"]), ([], []))
                self.pdf[(row["run"], row["time"])][0].append(c)
                self.pdf[(row["run"], row["time"])][1].append(d)
        self.pair = read_json(os.path.join(run_dir, "pair.json"), required=False)

    def run(self, label):
        for r in self.runs:
            if r.get("label") == label:
                return r
        return None

    def baseline(self):
        """The APIC run with nu_t = 0 (plain APIC), if the batch has one."""
        for r in self.runs[1:]:
            p = r.get("parameters") or {}
            if r.get("solver") == "apic" and p.get("nu_t") == 0:
                return r
        return None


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
        if abs(v) >= 1e-3 and abs(v) < 1e5:
            return f"{v:.{digits}g}"
        return f"{v:.{digits - 1}e}"
    return html.escape(str(v))


def ratio(a, b):
    if a is None or b is None or b == 0:
        return None
    return a / b


def fmt_ratio(r):
    if r is None:
        return "&ndash;"
    cls = "up" if r > 1.05 else ("down" if r < 0.95 else "same")
    return f'<span class="{cls}">{r:.3g}&times;</span>'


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


def spectrum_figure(d, figs, cols):
    """Mean shell spectra (log-log) with the cascade guide slope, and each run over the
    reference: where the micropolar runs add energy shows up as a ratio above 1 at high k."""
    kind = "shell"
    have = [lab for lab in d.labels if (lab, kind, "velocity", "mean") in d.spectra]
    if not have:
        return None
    base = d.baseline()
    base_spec = d.spectra.get((base.get("label"), kind, "velocity", "mean")) if base else None
    fig, axs = plt.subplots(1, 3 if base_spec else 2, figsize=(17 if base_spec else 12, 4.6))
    ax, axr = axs[0], axs[1]
    ref = d.spectra.get((d.labels[0], kind, "velocity", "mean"))
    kmax = d.settings.get("k_nyquist") or float("inf")
    kc = d.settings.get("k_cut")
    in_band = []
    for lab in have:
        k, e = d.spectra[(lab, kind, "velocity", "mean")]
        pts = [(a, b) for a, b in zip(k, e) if a > 0 and b > 0]
        if not pts:
            continue
        ax.loglog([p[0] for p in pts], [p[1] for p in pts], color=cols[lab], lw=2.2 if lab == d.labels[0] else 1.5,
                  label=lab)
        in_band += [p[1] for p in pts if p[0] <= kmax * (1 + 1e-9)]
        if base_spec and lab not in (d.labels[0], base.get("label")):
            bk = dict(zip(*base_spec))
            rb = [(a, b / bk[a]) for a, b in pts if bk.get(a, 0) > 0 and a <= kmax * (1 + 1e-9)]
            axs[2].semilogx([p[0] for p in rb], [p[1] for p in rb], color=cols[lab], label=f"{lab} / {base.get('label')}")
        if ref and lab != d.labels[0]:
            # Shells beyond the Nyquist wavenumber are incomplete corners of k-space where
            # the reference falls by orders of magnitude: their ratios say nothing.
            kmax = d.settings.get("k_nyquist") or float("inf")
            rk = dict(zip(*ref))
            rr = [(a, b / rk[a]) for a, b in pts if rk.get(a, 0) > 0 and a <= kmax * (1 + 1e-9)]
            axr.semilogx([p[0] for p in rr], [p[1] for p in rr], color=cols[lab], label=f"{lab} / {d.labels[0]}")
    if in_band:
        ax.set_ylim(bottom=min(in_band) / 10)  # the corners beyond k_Nyquist would squash the rest
    if base_spec:
        a3 = axs[2]
        a3.axhline(1, color="black", lw=1)
        if kc:
            a3.axvline(kc, color="tab:red", ls=":", lw=1.2)
        a3.grid(True, which="both", alpha=0.25)
        a3.set_xlabel("k (rad / length)")
        a3.set_ylabel("E_run(k) / E_nu_t=0(k)")
        a3.set_title("What nu_t adds: relative to the nu_t = 0 run")
        if a3.lines[2:]:
            a3.legend(fontsize=8)
    # Guide slope through the reference's spectrum at a quarter of the shells.
    slope, slope_text = (-3.0, "k$^{-3}$ (2D enstrophy cascade)") if d.dim == 2 else (-5.0 / 3.0, "k$^{-5/3}$ (3D inertial range)")
    base = ref or d.spectra[(have[0], kind, "velocity", "mean")]
    pts = [(a, b) for a, b in zip(*base) if a > 0 and b > 0]
    if len(pts) > 4:
        k0, e0 = pts[len(pts) // 8]
        k1 = pts[min(len(pts) - 1, len(pts) // 2)][0]
        ax.loglog([k0, k1], [3 * e0, 3 * e0 * (k1 / k0) ** slope], "k--", lw=1, label=slope_text)
    for a in (ax, axr):
        if kc:
            a.axvline(kc, color="tab:red", ls=":", lw=1.2, label="k_cut (high-k band)" if a is ax else None)
        a.grid(True, which="both", alpha=0.25)
        a.set_xlabel("k (rad / length)")
    ax.set_ylabel("E(k)")
    ax.set_title("Energy spectrum, time mean")
    axr.axhline(1, color="black", lw=1)
    ratios = [y for line in axr.lines[1:] for y in line.get_ydata() if y > 0]
    if ratios and max(ratios) / min(ratios) > 20:  # log only when the ratios span decades
        axr.set_yscale("log")
        axr.yaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
        axr.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    axr.set_ylabel("E_run(k) / E_reference(k)")
    axr.set_title("Spectrum relative to the reference")
    ax.legend(fontsize=8)
    if axr.lines[1:]:
        axr.legend(fontsize=8)
    return figs.save(fig, "spectra.png", "energy spectra, log-log, with guide slope")


def other_spectra_figure(d, figs, cols):
    """1D spectra along periodic axes, windowed (wake) spectra, temporal probe spectra."""
    panels = []
    kinds = sorted({(k[1], k[2]) for k in d.spectra if k[3] == "mean" and k[1] != "shell"})
    for kind, signal in kinds:
        panels.append((kind, signal))
    if not panels:
        return None
    n = len(panels)
    ncol = min(3, n)
    nrow = (n + ncol - 1) // ncol
    fig, axs = plt.subplots(nrow, ncol, figsize=(4.6 * ncol, 3.6 * nrow), squeeze=False)
    for i, (kind, signal) in enumerate(panels):
        ax = axs[i // ncol][i % ncol]
        for lab in d.labels:
            s = d.spectra.get((lab, kind, signal, "mean"))
            if not s:
                continue
            pts = [(a, b) for a, b in zip(*s) if a > 0 and b > 0]
            if pts:
                ax.loglog([p[0] for p in pts], [p[1] for p in pts], color=cols[lab], label=lab)
        ax.set_title(f"{kind} spectrum ({signal})" if kind != "temporal" else f"temporal PSD of {signal}")
        ax.set_xlabel("frequency (1 / time)" if kind == "temporal" else f"k{'_' + kind if kind in 'xyz' else ''}")
        ax.grid(True, which="both", alpha=0.25)
        ax.legend(fontsize=7)
    for j in range(n, nrow * ncol):
        axs[j // ncol][j % ncol].axis("off")
    fig.tight_layout()
    return figs.save(fig, "spectra_other.png", "1D, windowed and temporal spectra")


def series_figure(d, figs, cols):
    quantities = [("kinetic_energy", "kinetic energy ½⟨|v|²⟩"), ("enstrophy", "enstrophy ½⟨|ω|²⟩"),
                  ("vortex_count", "vortex count (Okubo-Weiss)"), ("high_k_energy", "energy above k_cut")]
    if not d.series:
        return None
    fig, axs = plt.subplots(2, 2, figsize=(12, 7))
    for ax, (q, title) in zip(axs.flat, quantities):
        for lab in d.labels:
            rows = d.series.get(lab, [])
            pts = [(r["time"], r.get(q)) for r in rows if r.get("time") is not None and r.get(q) is not None]
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], color=cols[lab], lw=2.2 if lab == d.labels[0] else 1.5,
                        label=lab)
        ax.set_title(title)
        ax.set_xlabel("t")
        ax.grid(True, alpha=0.25)
    axs[0][0].legend(fontsize=8)
    fig.tight_layout()
    return figs.save(fig, "series.png", "kinetic energy, enstrophy, vortex count and high-k energy over time")


def pdf_figure(d, figs, cols):
    if not d.pdf:
        return None
    fig, ax = plt.subplots(figsize=(7.5, 4.4))
    for lab in d.labels:
        s = d.pdf.get((lab, "mean"))
        if s:
            pts = [(a, b) for a, b in zip(*s) if b > 0]
            ax.semilogy([p[0] for p in pts], [p[1] for p in pts], color=cols[lab], lw=2.2 if lab == d.labels[0] else 1.5,
                        label=lab)
    ax.set_xlabel("vorticity ω" + ("_z" if d.dim == 2 else " (components pooled)"))
    ax.set_ylabel("probability density")
    ax.set_title("Vorticity PDF, pooled over the averaging window")
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=8)
    return figs.save(fig, "vorticity_pdf.png", "vorticity PDFs")


def running_total(values):
    """per_output entries are running totals from the first output (metrics.md, BUDGET)."""
    return [v if v is not None else 0.0 for v in values]


def budget_figure(d, figs, cols):
    runs = [r for r in d.runs if r.get("energy_budget") and r["energy_budget"].get("per_output")]
    if not runs:
        return None
    fig, axs = plt.subplots(1, len(runs), figsize=(4.8 * len(runs), 4.0), squeeze=False, sharey=True)
    for ax, r in zip(axs[0], runs):
        b = r["energy_budget"]
        po = b["per_output"]
        t = [p.get("time") for p in po]
        inj = running_total([p.get("injected_predicted") for p in po])
        dis = running_total([p.get("dissipated_predicted") for p in po])
        net = running_total([p.get("exchange_change_predicted") for p in po])
        exch = running_total([(p.get("phase_change") or {}).get("exchange") for p in po])
        e0 = b.get("kinetic_energy_start") or 0.0
        tot = [(p.get("kinetic_energy") or 0.0) + (p.get("microrotation_energy") or 0.0) - e0 for p in po]
        ax.plot(t, inj, color="tab:red", lw=1.2, label="injection (nu_t/2)|curl v|²")
        ax.plot(t, [-x for x in dis], color="tab:purple", lw=1.2, label="− dissipation (nu_t/2)|curl v − 2w|²")
        ax.plot(t, net, color="tab:orange", lw=2.2, label="exchange net, predicted")
        ax.plot(t, exch, color="black", ls="--", lw=1.2, label="exchange net, measured")
        ax.plot(t, tot, color="tab:blue", lw=1.5, label="total energy change")
        ax.axhline(0, color="black", lw=0.8)
        ax.set_title(r.get("label", "?"))
        ax.set_xlabel("t")
        ax.grid(True, alpha=0.25)
    axs[0][0].set_ylabel("cumulative energy change (per unit mass)")
    axs[0][0].legend(fontsize=8)
    fig.tight_layout()
    return figs.save(fig, "energy_budget.png", "micropolar energy budget over time")


# ---------------------------------------------------------------- sections


def section(title, body, anchor, intro=""):
    intro_html = f'<p class="intro">{intro}</p>' if intro else ""
    return f'<section id="{anchor}"><h2>{html.escape(title)}</h2>{intro_html}{body}</section>'


def params_text(r):
    p = r.get("parameters") or {}
    if r.get("solver") == "openfoam" or r.get("role") == "reference":
        return f"OpenFOAM {p.get('solver', '')}, {p.get('mesh', '')} mesh"
    return f"{p.get('model', '?')}, nu_t = {fmt(p.get('nu_t'))}, Θ = {fmt(p.get('theta'))}"


def added_turbulence_section(d):
    base = d.baseline()
    rows = []
    for r in d.runs[1:]:
        at = r.get("added_turbulence") or {}
        s = r.get("summary") or {}
        bs = (base or {}).get("summary") or {}
        vs0 = [fmt_ratio(ratio(s.get(q), bs.get(q))) if base and r is not base else "&ndash;"
               for q in ("high_k_energy", "enstrophy", "vortex_count")]
        rows.append([html.escape(r.get("label", "?")), params_text(r),
                     fmt_ratio(at.get("high_k_energy")), fmt_ratio(at.get("enstrophy")), fmt_ratio(at.get("vortex_count"))]
                    + vs0 + [fmt(s.get("error_velocity_l2_rel")), fmt(s.get("error_vorticity_l2_rel"))])
    headers = ["run", "model", "high-k energy<br>vs reference", "enstrophy<br>vs reference", "vortices<br>vs reference",
               "high-k energy<br>vs nu_t = 0", "enstrophy<br>vs nu_t = 0", "vortices<br>vs nu_t = 0",
               "velocity error<br>L2 rel.", "vorticity error<br>L2 rel."]
    intro = (f"Time means over t ≥ {fmt(d.settings.get('average_from'))} of each run divided by the reference "
             f"({html.escape(d.labels[0])}) and by the plain APIC run (nu_t = 0"
             + (f", {html.escape(base.get('label', ''))}" if base else ": none in this batch") + "). "
             f"High-k energy is the spectrum summed above k_cut = {fmt(d.settings.get('k_cut'))} "
             f"({fmt(d.settings.get('high_k_fraction'))} of the Nyquist wavenumber). "
             "Above 1: the run has more small-scale energy, enstrophy or vortices. The error columns say "
             "whether the rest of the flow stays close to the reference.")
    return section("Added turbulence", findings_html(d) + table(headers, rows, "num"), "added", intro)


def findings_html(d):
    """One sentence per run: the answer the page exists for, in words."""
    base = d.baseline()
    bs = (base or {}).get("summary") or {}
    base_change = ((base or {}).get("energy_budget") or {}).get("total_change_measured")
    items = []
    for r in d.runs[1:]:
        at = r.get("added_turbulence") or {}
        s = r.get("summary") or {}
        parts = [f"<b>{html.escape(r.get('label', '?'))}</b> ({params_text(r)}): high-k energy "
                 f"{fmt_ratio(at.get('high_k_energy'))} the reference's"]
        if base and r is not base:
            parts.append(f" and {fmt_ratio(ratio(s.get('high_k_energy'), bs.get('high_k_energy')))} the nu_t = 0 run's")
        parts.append(f"; enstrophy {fmt_ratio(at.get('enstrophy'))}, vortex count {fmt_ratio(at.get('vortex_count'))} the reference's")
        b = r.get("energy_budget") or {}
        exch, tot = b.get("exchange_change_measured"), b.get("total_change_measured")
        if exch is not None and tot is not None and (b.get("injected_predicted") or 0) > 0:
            parts.append(f"; the micropolar exchange added a net {fmt(exch)} of energy (injection "
                         f"{fmt(b.get('injected_predicted'))} minus its own dissipation {fmt(b.get('dissipated_predicted'))})")
            if base_change is not None and r is not base and tot != base_change:
                parts.append(f", against a total energy change {fmt(tot - base_change)} above the nu_t = 0 run's: "
                             f"the exchange accounts for {fmt(exch / (tot - base_change), 3)} of that surplus")
        items.append("<li>" + "".join(parts) + ".</li>")
    return "<ul class=\"findings\">" + "".join(items) + "</ul>" if items else ""


def summary_section(d):
    qs = ["kinetic_energy", "enstrophy", "vorticity_rms", "vorticity_skewness", "vorticity_flatness",
          "vortex_count", "high_k_energy", "microrotation_energy"]
    rows = []
    for r in d.runs:
        s = r.get("summary") or {}
        rows.append([html.escape(r.get("label", "?"))] + [fmt(s.get(q)) for q in qs])
    return section("Time-averaged statistics", table(["run"] + [q.replace("_", " ") for q in qs], rows, "num"), "summary",
                   "Means over the averaging window on the common mask (every run measured on the same grid points).")


def budget_section(d, fig):
    runs = [r for r in d.runs if r.get("energy_budget")]
    if not runs:
        return section("Energy budget", "<p>No APIC run recorded an energy budget (run.json).</p>", "budget")
    base = d.baseline()
    base_change = ((base or {}).get("energy_budget") or {}).get("total_change_measured")
    rows, phases = [], []
    for r in runs:
        b = r["energy_budget"]
        for p in b.get("per_output") or []:
            for ph in (p.get("phase_change") or {}):
                if ph not in phases:
                    phases.append(ph)
    phase_rows = []
    for r in runs:
        b = r["energy_budget"]
        inj, dis, tot = b.get("injected_predicted"), b.get("dissipated_predicted"), b.get("total_change_measured")
        net_pred, exch = b.get("exchange_change_predicted"), b.get("exchange_change_measured")
        if net_pred is None and inj is not None and dis is not None:
            net_pred = inj - dis
        surplus = tot - base_change if (tot is not None and base_change is not None and r is not base) else None
        rows.append([html.escape(r.get("label", "?")), fmt(b.get("kinetic_energy_start")), fmt(b.get("kinetic_energy_end")),
                     fmt(b.get("microrotation_energy_end")), fmt(tot), fmt(inj), fmt(dis), fmt(net_pred), fmt(exch),
                     fmt(ratio(exch, net_pred), 3) if net_pred else "&ndash;", fmt(surplus),
                     fmt(ratio(exch, surplus), 3) if surplus else "&ndash;"])
        sums = {}
        po = b.get("per_output") or []
        for ph in phases:
            vals = [(p.get("phase_change") or {}).get(ph) for p in po]
            c = running_total(vals)
            sums[ph] = c[-1] if c else None
        phase_rows.append([html.escape(r.get("label", "?"))] + [fmt(sums.get(ph)) for ph in phases])
    headers = ["run", "E start", "E end (kinetic)", "microrotation E end", "total change (measured)",
               "injection (nu_t/2)|curl v|² (predicted)", "dissipation (nu_t/2)|curl v − 2w|² (predicted)",
               "exchange net (predicted)", "exchange net (measured)", "measured / predicted",
               "total change minus the nu_t = 0 run's", "exchange net / that surplus"]
    intro = ("The micropolar exchange changes the energy E = ½|v|² + Θ/2|w|² by "
             "dE/dt = (nu_t/2)|curl v|² − (nu_t/2)|curl v − 2w|² (the graphics model adds no viscosity to balance "
             "the first term, so it grows unless nu ≥ nu_t/2). 'Predicted' sums both terms over the steps; "
             "'measured' is the energy change of the exchange substep itself. The last two columns compare the run's "
             "total energy change with the plain APIC run's and say how much of the surplus the exchange accounts for "
             "(1 = all of it): energy the equations inject, not turbulence the model resolves. Energies per unit mass.")
    body = table(headers, rows, "num")
    if phases:
        body += "<h3>Energy change per phase (summed over the run)</h3>" + table(["run"] + [html.escape(p) for p in phases], phase_rows, "num")
    if fig:
        body += fig
    return section("Energy budget", body, "budget", intro)


def benchmark_section(d):
    checks = d.metrics.get("benchmark_checks") or []
    benches = [(r, r.get("benchmark")) for r in d.runs if r.get("benchmark")]
    if not checks and not benches:
        return section("Benchmark", "<p>This case has no forces or benchmark intervals.</p>", "benchmark")
    body = ""
    if checks:
        rows = [[html.escape(str(c.get("quantity"))), html.escape(str(c.get("run"))), fmt(c.get("value")),
                 f"[{fmt(c.get('low'))}, {fmt(c.get('high'))}]",
                 '<span class="pass">pass</span>' if c.get("pass") else '<span class="fail">outside</span>'] for c in checks]
        body += "<h3>Against the published intervals in the case ([benchmark]; for channel_2d Schäfer &amp; Turek 1996, 2D-2)</h3>"
        body += table(["quantity", "run", "value", "published", ""], rows, "num")
    if benches:
        qs = ["strouhal", "cd_mean", "cd_max", "cl_max", "cl_amplitude", "lift_frequency"]
        rows = [[html.escape(r.get("label", "?")), html.escape(str(b.get("obstacle", "")))] + [fmt(b.get(q)) for q in qs]
                for r, b in benches]
        body += "<h3>Forces on the obstacle (t ≥ average_from)</h3>"
        body += table(["run", "obstacle", "St", "c_D mean", "c_D max", "c_L max", "c_L amplitude", "lift frequency"], rows, "num")
    return section("Benchmark", body, "benchmark")


def images_section(d, times_filter):
    imgs = d.metrics.get("images") or []
    if not imgs:
        return section("Field images", "<p>compare wrote no images.</p>", "images")
    by_time = {}
    for im in imgs:
        t = im.get("time")
        if times_filter and (t is None or not any(abs(t - x) < 1e-6 for x in times_filter)):
            continue
        by_time.setdefault(t, []).append(im)
    body = []
    for t in sorted(by_time, key=lambda x: (x is None, x)):
        group = by_time[t]
        body.append(f"<h3>t = {fmt(t)}</h3>")
        order = {"vorticity_side_by_side": 0, "legend": 1, "vorticity_difference": 2, "difference": 2}
        for im in sorted(group, key=lambda i: order.get(i.get("kind"), 3)):
            path = os.path.join(d.compare_dir, im.get("file", ""))
            if not os.path.exists(path):
                body.append(f'<p class="fail">missing image {html.escape(path)}</p>')
                continue
            runs = ", ".join(im.get("runs") or [])
            rng = im.get("range")
            cap = f"{html.escape(im.get('kind', ''))}: {html.escape(runs)}"
            if rng:
                cap += f" (colour range {fmt(rng[0])} to {fmt(rng[1])})"
            if im.get("kind") == "legend" and rng:
                # The colour bar carries no numbers: put its range under it.
                body.append(f'<figure class="field legend">{img_tag(path, cap, "legendimg")}'
                            f'<div class="ticks"><span>{fmt(rng[0])}</span><span>0</span><span>{fmt(rng[1])}</span></div>'
                            f'<figcaption>colour scale of the panels above (ω_z)</figcaption></figure>')
                continue
            cls = "field wide" if im.get("kind") == "vorticity_side_by_side" else "field"
            body.append(f'<figure class="{cls}">{img_tag(path, cap, "fieldimg")}<figcaption>{cap}</figcaption></figure>')
    intro = ("Vorticity ω_z from compare (reference left, then each run, one colour scale; masked points grey), "
             "and each run minus the reference on its own scale.")
    return section("Field images", "\n".join(body), "images", intro)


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
          ("fluid points", g.get("fluid_points")), ("k_cut", s.get("k_cut")), ("k_nyquist", s.get("k_nyquist")),
          ("average from", s.get("average_from")), ("comparison times", len(s.get("times") or [])),
          ("window", s.get("window"))]
    body += table(["setting", "value"], [[html.escape(k), fmt(v) if not isinstance(v, list) else html.escape(str(v))]
                                         for k, v in kv], "kv")
    return section("Run parameters", body, "parameters")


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
                     f"<p>log: {html.escape(log)}</p><pre>{html.escape(tail)}</pre>")
    parts.append("</div>")
    return "\n".join(parts)


def provenance_section(d, script_args):
    body = ""
    prov = d.metrics.get("provenance") or {}
    body += "<h3>compare</h3>" + table(["key", "value"], [[html.escape(k), html.escape(str(v))] for k, v in prov.items()], "kv")
    if d.pair:
        p = d.pair
        body += "<h3>pair batch</h3>" + table(["key", "value"], [[html.escape(k), html.escape(str(p.get(k, "")))] for k in
                                                                 ("command", "case", "overrides", "started", "finished")], "kv")
        rows = []
        for s in p.get("steps", []):
            if s.get("name") == "report" and s.get("status") == "running":
                continue  # this page, being written
            secs = s.get("seconds")
            rows.append([html.escape(s.get("name", "")), html.escape(s.get("kind", "")),
                         f'<span class="{"fail" if s.get("status") == "failed" else "pass"}">{html.escape(s.get("status", ""))}</span>',
                         fmt(secs) + " s" if secs is not None else "&ndash;", html.escape(s.get("failure", "")),
                         html.escape(s.get("log", ""))])
        body += table(["step", "kind", "status", "time", "failure", "log"], rows)
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    body += "<h3>report</h3>" + table(["key", "value"], [["written", now], ["host", html.escape(socket.gethostname())],
                                                          ["by", html.escape(" ".join(script_args))],
                                                          ["matplotlib", matplotlib.__version__]], "kv")
    return section("Provenance", body, "provenance")


CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;margin:0 auto;max-width:1300px;padding:1em 2em;color:#222}
h1{margin-bottom:0.2em} h2{border-bottom:2px solid #ccd;padding-bottom:0.2em;margin-top:1.6em}
nav a{margin-right:1em} .intro{color:#444;max-width:75em}
table{border-collapse:collapse;margin:0.6em 0 1em 0;font-size:0.92em}
th,td{border:1px solid #ccd;padding:0.25em 0.6em;text-align:left;vertical-align:top}
th{background:#eef} table.num td{text-align:right} table.num td:first-child{text-align:left}
.up{color:#b03000;font-weight:600} .down{color:#0050a0;font-weight:600} .same{color:#444}
.pass{color:#107010;font-weight:600} .fail{color:#c00000;font-weight:600}
.failed{border:2px solid #c00000;background:#fff3f3;padding:0.5em 1em;margin:1em 0}
.failed pre{background:#fff;border:1px solid #ecc;padding:0.5em;overflow-x:auto}
img.fig{max-width:100%;display:block;margin:0.5em 0}
figure.field{display:inline-block;margin:0.4em 0.8em 0.8em 0;vertical-align:top}
figure.field.wide{display:block} figure.field img{max-width:100%}
figure.field:not(.wide) img{max-width:420px} ul.findings li{margin:0.3em 0}
figure.field.legend{display:block;width:420px} figure.field.legend img{width:100%;max-width:none;height:16px;display:block}
.ticks{display:flex;justify-content:space-between;font-size:0.85em} figcaption{font-size:0.85em;color:#444}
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


def write_report(run_dir, times_filter, script_args):
    d = RunData(run_dir)
    out_dir = os.path.join(run_dir, "report")
    os.makedirs(out_dir, exist_ok=True)
    figs = Figures(out_dir)
    cols = colours(d.labels)
    case = (d.metrics.get("case") or {}).get("name", "?")
    print(f"report: {len(d.runs)} runs ({', '.join(d.labels)}), writing figures", flush=True)

    spec = spectrum_figure(d, figs, cols)
    spec_other = other_spectra_figure(d, figs, cols)
    ser = series_figure(d, figs, cols)
    pdf = pdf_figure(d, figs, cols)
    bud = budget_figure(d, figs, cols)
    slope = "k<sup>-3</sup> (2D enstrophy cascade)" if d.dim == 2 else "k<sup>-5/3</sup> (3D inertial range)"

    sections = [
        added_turbulence_section(d),
        section("Energy spectra", (spec or "<p>spectra.csv has no mean shell spectrum.</p>") + (spec_other or ""), "spectra",
                f"Shell-summed E(k) averaged over the window, with the guide slope {slope}; the right panel divides each "
                "run by the reference, so energy a run adds at high k shows as a curve above 1 right of k_cut."),
        section("Energy and enstrophy over time", ser or "<p>series.csv is empty.</p>", "series"),
        section("Vorticity PDFs", pdf or "<p>pdf.csv is empty.</p>", "pdf",
                "Heavier tails than the reference mean more intense vortices."),
        images_section(d, times_filter),
        budget_section(d, bud),
        benchmark_section(d),
        summary_section(d),
        parameters_section(d),
        provenance_section(d, script_args),
    ]
    nav = " ".join(f'<a href="#{a}">{t}</a>' for a, t in [
        ("added", "added turbulence"), ("spectra", "spectra"), ("series", "time series"), ("pdf", "PDFs"),
        ("images", "fields"), ("budget", "energy budget"), ("benchmark", "benchmark"), ("summary", "statistics"),
        ("parameters", "parameters"), ("provenance", "provenance")])
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>mpapic report: {html.escape(case)}</title>
<style>{CSS}</style></head><body>
<h1>mpapic report: {html.escape(case)}</h1>
<p>{html.escape(os.path.abspath(run_dir))} &middot; reference <b>{html.escape(d.labels[0])}</b> &middot;
runs: {html.escape(', '.join(d.labels[1:]))} &middot; <span id="image-check"></span></p>
<nav>{nav}</nav>
{failures_html(d)}
{''.join(sections)}
{IMAGE_CHECK}
</body></html>
"""
    path = os.path.join(out_dir, "index.html")
    with open(path, "w") as f:
        f.write(page)
    print(f"report: {os.path.abspath(path)}", flush=True)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--times", default="", help="comma-separated times of the field images to show")
    a = ap.parse_args(argv[1:])
    try:
        times = [float(x) for x in a.times.split(",") if x.strip()]
    except ValueError:
        print(f"error: --times: expected numbers separated by commas, got {a.times!r}", file=sys.stderr)
        return 2
    try:
        write_report(a.run, times, ["mpapic report"] + argv[1:])
    except BadInput as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except (KeyError, TypeError, AttributeError) as e:
        # A metrics.json that does not follow data_formats/metrics.md.
        print(f"error: {os.path.join(a.run, 'compare', 'metrics.json')}: unexpected content ({type(e).__name__}: {e})",
              file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
