"""The figures of a diagnosis report (document.diagnosis_report), as SVG text in the report's
look (document.figures: its rcParams, page width and SVG clean-up).

Records and spectra: the measured record beside the best-matching simulated one (first
revolutions of the slower member; one-sided amplitude spectra, engine.signals.spectrum, mesh
harmonics dashed). Per member: its time-synchronous average and residual over one revolution
(engine.condition). The driving features against the model's healthy band (z = (observed -
healthy mean) / healthy SD, the band |z| <= 2). The posterior over the hypotheses and, per
hypothesis, over its severity. The validation's confusion matrix.
"""
import numpy as np

from gearfault.document import figures
from gearfault.document.figures import WIDTH, plt
from gearfault.engine import signals

#: Half-width of the healthy band drawn, in healthy standard deviations.
BAND_SD = 2.0


def _legend_above(fig, ax):
    """One legend for the figure, above its axes (off the data: nothing for figures._svg to move)."""
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, 0.98), ncol=min(len(labels), 3), frameon=False,
               fontsize=6.5)


def records_figure(records, mesh_Hz, shown_s):
    """Time histories (the first ``shown_s`` s) and amplitude spectra up to f_s / 2 of the records
    {label: (samples, rate in Hz)}, one column each."""
    fig, axes = plt.subplots(2, len(records), figsize=(WIDTH, 3.6), squeeze=False,
                             gridspec_kw={"hspace": 0.45, "wspace": 0.3})
    for j, (label, (x, rate_Hz)) in enumerate(records.items()):
        n = min(x.size, max(2, int(round(shown_s * rate_Hz))))
        t = np.arange(n) / rate_Hz
        top, bottom = axes[0][j], axes[1][j]
        top.plot(*figures.envelope(t * 1e3, x[:n]), color="black", lw=0.6, rasterized=True)
        top.set_title(label)
        top.set_xlabel("time (ms)")
        f, a = signals.spectrum(np.asarray(x, dtype=float), 1.0 / rate_Hz)
        bottom.semilogy(*figures.envelope(f, np.maximum(a, 1e-12 * max(a.max(), 1e-300)), 2000), color="black", lw=0.5,
                        rasterized=True)
        figures._harmonics(bottom, mesh_Hz, f[-1])
        bottom.set_ylim(a.max() * 1e-5, a.max() * 3)
        bottom.set_xlim(0, f[-1])
        bottom.set_xlabel("frequency (Hz); dashed: mesh harmonics")
        for ax in (top, bottom):
            ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("signal")
    axes[1][0].set_ylabel("amplitude")
    return figures._svg(fig)


def averages_figure(parts, members):
    """Per member (a row): its synchronous average and residual against its shaft angle
    (parts: {member: {"average", "residual", ...}}; members: {member: its diagnosis numbers})."""
    fig, axes = plt.subplots(len(parts), 1, figsize=(WIDTH, 1.7 * len(parts) + 0.3), squeeze=False,
                             gridspec_kw={"hspace": 0.6})
    for ax, (member, p) in zip(axes[:, 0], parts.items()):
        q = p["average"].size
        deg = np.arange(q) * 360.0 / q
        ax.plot(deg, p["average"] - p["average"].mean(), color="0.6", lw=0.7, label="average (mean removed)")
        ax.plot(deg, p["residual"], color="black", lw=0.8, label="residual")
        m = members[member]
        ax.set_title(f"{member} ({m['mesh_order']} teeth): {m['revolutions']} revolutions averaged, "
                     f"{q} samples per revolution")
        ax.set_xlim(0, 360)
        ax.set_xticks(range(0, 361, 45))
        ax.grid(alpha=0.3)
    _legend_above(fig, axes[0][0])
    axes[-1][0].set_xlabel("shaft angle of the member (deg)")
    return figures._svg(fig)


def drivers_figure(drivers):
    """The features of the inference as z-scores against the healthy band (shaded, |z| <= BAND_SD)."""
    labels = [f"{d['feature']} ({d['member']})" for d in drivers]
    z = np.array([d["z"] for d in drivers], dtype=float)
    fig, ax = plt.subplots(figsize=(WIDTH, 0.28 * len(drivers) + 0.9))
    y = np.arange(len(drivers))[::-1]
    ax.axvspan(-BAND_SD, BAND_SD, color="0.88", lw=0, label=f"healthy band (±{BAND_SD:g} SD)")
    ax.axvline(0, color="0.5", lw=0.6)
    ax.plot(z, y, "o", color="black", ms=4, label="this record")
    ax.set_yticks(y)
    ax.set_yticklabels(labels)
    ax.set_xlabel("(observed − healthy mean) / healthy standard deviation")
    ax.set_xlim(min(-3 * BAND_SD, z.min() * 1.1), max(3 * BAND_SD, z.max() * 1.1))
    ax.grid(alpha=0.3, axis="x")
    _legend_above(fig, ax)
    return figures._svg(fig)


def posterior_figure(hypotheses):
    """Left: the probability of each hypothesis; right: the posterior density over severity of
    each hypothesis that has one (its estimate a dot, its 90 % interval a bar), scaled by the
    hypothesis' probability."""
    names = list(hypotheses)
    graded = {n: h for n, h in hypotheses.items() if h.get("severity")}
    fig, axes = plt.subplots(1, 2 if graded else 1, figsize=(WIDTH, max(1.8, 0.3 * len(names) + 0.9)), squeeze=False,
                             gridspec_kw={"wspace": 0.55})
    left = axes[0][0]
    y = np.arange(len(names))[::-1]
    left.barh(y, [hypotheses[n]["probability"] for n in names], color="0.4")
    left.set_yticks(y)
    left.set_yticklabels(names)
    left.set_xlim(0, 1)
    left.set_xlabel("posterior probability")
    left.grid(alpha=0.3, axis="x")
    if graded:
        right = axes[0][1]
        units = {h["severity"]["unit"] for h in graded.values()}
        cmap = plt.get_cmap("viridis")
        for k, (name, h) in enumerate(graded.items()):
            s = h["severity"]
            colour = cmap(0.85 * k / max(len(graded) - 1, 1))
            grid, density = np.asarray(s["grid"], float), np.asarray(s["density"], float)
            right.plot(grid, density * h["probability"], color=colour, lw=1.0, marker=".", ms=3,
                       label=f"{name}: {s['label']}")
            top = float(np.max(density * h["probability"], initial=0.0))
            right.plot(s["interval90"], [1.05 * top] * 2, color=colour, lw=2.0)
            right.plot([s["estimate"]], [1.05 * top], "o", color=colour, ms=4)
        right.set_xlabel(f"severity ({', '.join(sorted(units))})")
        right.set_ylabel("probability per grid point")
        right.set_ylim(bottom=0)
        right.grid(alpha=0.3)
        _legend_above(fig, right)
    return figures._svg(fig)


def confusion_figure(labels, confusion):
    """The validation's confusion matrix: counts of records by true hypothesis (rows) and most
    probable hypothesis (columns), shaded by the share of their row."""
    c = np.asarray(confusion, dtype=float)
    share = c / np.maximum(c.sum(axis=1, keepdims=True), 1.0)
    size = 0.45 * len(labels) + 1.6
    fig, ax = plt.subplots(figsize=(min(WIDTH, size + 1.2), size))
    ax.imshow(share, cmap="Greys", vmin=0, vmax=1.6)
    for i in range(c.shape[0]):
        for j in range(c.shape[1]):
            ax.text(j, i, f"{int(c[i, j])}", ha="center", va="center", fontsize=7)
    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels(labels, rotation=35, ha="right")
    ax.set_yticks(range(len(labels)))
    ax.set_yticklabels(labels)
    ax.set_xlabel("most probable")
    ax.set_ylabel("true")
    return figures._svg(fig)
