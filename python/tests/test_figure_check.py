# SPDX-License-Identifier: MIT
"""The figure layout check (issue 35 item 10) finds each problem the issue reported, on figures
built to have it, and passes a clean one: the CLI tests run every figure script under it."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from granshock import figure_check  # noqa: E402


def _map(title, fontsize=9):
    fig, ax = plt.subplots(figsize=(8, 3.6), constrained_layout=True)
    im = ax.pcolormesh(np.arange(10), np.arange(5), np.random.default_rng(1).random((4, 9)))
    ax.set_aspect("equal")
    fig.colorbar(im, ax=ax, label="u_x [m/s]")
    ax.set_title(title, fontsize=fontsize)
    return fig


def test_a_title_into_the_colour_bar_is_found():
    # the old Fig. 3: a one-line title wider than its axes runs over the colour bar
    fig = _map("Fig. 3 analogue: expansion fans at the base corners (55 σ tall), MD, e = 0.97, "
               "plate μ = 0.15; white: too few particles")
    found = figure_check.problems(fig)
    assert any("runs into a colour bar" in p for p in found), found
    assert figure_check.problems(_map("Fig. 3 analogue\nMD, e = 0.97")) == []


def test_small_text_and_titles_off_the_edge_are_found():
    assert any("7.0 pt" in p for p in figure_check.problems(_map("short", fontsize=7)))
    fig, ax = plt.subplots(figsize=(3, 3), constrained_layout=True)
    ax.plot([0, 1], [0, 1])
    fig.suptitle("a suptitle far too long for a figure three inches wide, as the one-run Fig. 2 had")
    assert any("runs off the figure's edge" in p for p in figure_check.problems(fig))


def test_a_legend_over_the_data_is_found_and_one_outside_passes(tmp_path, monkeypatch):
    x = np.linspace(-80, 80, 200)
    fig, ax = plt.subplots(constrained_layout=True)
    ax.plot(x, np.exp(-((x - 60) / 10) ** 2), label="continuum peak near the right edge")
    ax.legend(loc="upper right")
    found = figure_check.problems(fig)
    assert any("legend" in p and "covers" in p for p in found), found
    fig2, ax2 = plt.subplots(constrained_layout=True)
    ax2.plot(x, np.exp(-((x - 60) / 10) ** 2), label="continuum")
    ax2.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0))
    assert figure_check.problems(fig2) == []
    # save() raises only when asked to check, naming the file
    monkeypatch.setenv("GRANSHOCK_FIGURE_CHECK", "1")
    with pytest.raises(figure_check.LayoutError, match="bad.png.*legend"):
        figure_check.save(fig, tmp_path / "bad.png")
    figure_check.save(fig2, tmp_path / "good.png")
    monkeypatch.delenv("GRANSHOCK_FIGURE_CHECK")
    figure_check.save(fig, tmp_path / "unchecked.png")
    assert (tmp_path / "good.png").stat().st_size > 1000 and (tmp_path / "unchecked.png").exists()
