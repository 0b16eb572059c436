"""Every figure of the thesis report shows its data: no legend box meets a plotted data line
and no label crosses a spine, measured on the figure as saved (matplotlib artist extents in
display coordinates, ``figures.overlaps``), and the check itself finds a legend set on the data."""
import matplotlib.pyplot as plt
import numpy as np
import pytest

import test_report
from gearfault.document import figures
from test_report import thesis_report


@pytest.fixture(scope="module")
def saved_figures(tmp_path_factory):
    """(figure size in inches, overlaps) of every figure of the session's thesis report build
    (test_report.thesis_report records them as ``figures._svg`` closes each after saving)."""
    thesis_report(tmp_path_factory)
    return test_report._BUILT["figures"]


def test_no_legend_covers_data_and_no_label_is_struck(saved_figures):
    assert len(saved_figures) >= 12
    bad = [(i, found) for i, (_, found) in enumerate(saved_figures) if found]
    assert not bad, bad


def test_figures_use_the_text_width(saved_figures):
    for size, _ in saved_figures:
        assert size[0] >= 6.5, size          # A4 less the margins: 180 mm = 7.09 in


def test_the_check_finds_a_legend_on_the_data():
    """The check is not blind: a legend put over a line is found, and _free_legends moves it."""
    fig, ax = plt.subplots(figsize=(4, 3))
    x = np.linspace(0, 1, 200)
    ax.plot(x, np.full_like(x, 0.5), label="a line through the middle")
    ax.set_ylim(0, 1)
    ax.legend(loc="center")
    assert figures.overlaps(fig)
    figures._free_legends(fig)
    assert figures.overlaps(fig) == []
    ax.annotate("struck", (0.5, 0.99), xytext=(0, 2), textcoords="offset points")
    assert any("struck" in w for w in figures.overlaps(fig))
    plt.close(fig)


def test_the_check_finds_colliding_texts():
    """The text-collision check is not blind: crowded tick labels and overprinted annotations
    are found; the same axes with few ticks and apart annotations pass."""
    fig, ax = plt.subplots(figsize=(2, 1.5))
    ax.plot([0, 1], [0, 1])
    ax.set_xticks(np.linspace(0, 1, 21), [f"{v:.4f}" for v in np.linspace(0, 1, 21)])
    assert any("collides" in w for w in figures.overlaps(fig))
    ax.set_xticks([0, 1], ["0", "1"])
    assert figures.collisions(fig) == []
    ax.annotate("$k_r$", (0.5, 0.5))
    ax.annotate("$c_r$", (0.5, 0.5), xytext=(1, 1), textcoords="offset points")
    assert figures.collisions(fig) == [("$k_r$", "$c_r$")]
    plt.close(fig)


def test_the_check_finds_clipped_markers_and_labels_in_another_panel():
    """Markers cut by the frame (at the corners of tight limits) and tick labels that run into
    the panel beside them are found; with room around the markers and no such labels, nothing."""
    fig, axes = plt.subplots(1, 2, figsize=(3, 1.5), gridspec_kw={"wspace": 0.05})
    axes[0].plot([0, 1], [0, 1], "o", ms=8, label="dots")
    axes[0].set_xlim(0, 1)
    axes[0].set_ylim(0, 1)
    axes[1].plot([0, 1], [0, 1])
    axes[1].set_yticks([0.0, 0.5, 1.0], ["0.00000", "0.50000", "1.00000"])
    found = figures.overlaps(fig)
    assert any("marker of 'dots' clipped" in w for w in found)
    assert any("runs into the panel" in w for w in found)
    axes[0].set_xlim(-0.2, 1.2)
    axes[0].set_ylim(-0.2, 1.2)
    axes[1].set_yticks([0.0, 0.5, 1.0], ["", "", ""])
    assert figures.overlaps(fig) == []
    plt.close(fig)


def _undrawn_figure():
    """A figure never drawn: an autoscaled rising line (its view still stale) beside a colour bar
    (an axes locator), and an equal-aspect panel whose limits the aspect widens; each axes with a
    legend over its data."""
    fig, (ax, disc) = plt.subplots(1, 2, figsize=(8, 2))
    x = np.linspace(0, 10, 200)
    ax.plot(x, 15 + 0.5 * x, label="rising")
    ax.legend(loc="upper right")
    mesh = ax.pcolormesh(np.linspace(0, 10, 5), np.linspace(15, 20, 4), np.arange(12.0).reshape(3, 4), alpha=0)
    fig.colorbar(mesh, ax=ax)
    disc.set_aspect("equal", adjustable="datalim")        # the x limits widen: the box is wide
    t = np.linspace(0, 2 * np.pi, 100)
    disc.plot(30 * np.cos(t), 30 * np.sin(t), label="a circle")
    disc.plot([-20, 20], [28, 28], label="a chord")      # under the upper right corner unless widened
    disc.legend(loc="center")
    return fig


def test_legends_are_placed_on_the_layout_a_draw_makes():
    """_free_legends reads the extents without drawing the figure (``_lay_out``: limits brought up
    to date, aspect and axes locators applied): on a figure never drawn it picks the places it
    picks after a full draw, and they are free on the drawn figure."""
    undrawn, drawn = _undrawn_figure(), _undrawn_figure()
    drawn.draw_without_rendering()
    figures._free_legends(undrawn)
    figures._free_legends(drawn)
    places = [[ax.get_legend()._loc for ax in fig.axes if ax.get_legend()] for fig in (undrawn, drawn)]
    assert places[0] == places[1] and places[0][0] != 1 and places[0][1] == 1      # 1: upper right
    assert [ax.get_ylim() for ax in undrawn.axes] == [ax.get_ylim() for ax in drawn.axes]
    assert figures.overlaps(undrawn) == []
    plt.close(undrawn)
    plt.close(drawn)
