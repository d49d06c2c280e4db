"""Layout checks for granshock's figures, from matplotlib's own bounding boxes (issue 35 item 10:
titles that ran into colour bars, legends over the data, 7-pt panel titles).

`problems(fig)` draws the figure and lists, as sentences:

- a title (an axes' title or the figure's suptitle) that overlaps any axes with data, or a colour
  bar with its labels, or runs off the figure's edge;
- a colour bar (with its tick labels and label) that overlaps an axes with data;
- a legend that covers any point of a line drawn in its own axes;
- a title, axis label or tick label smaller than 8 pt.

`save(fig, path, **kw)` is `fig.savefig` that first raises `LayoutError` listing the problems
when the environment sets GRANSHOCK_FIGURE_CHECK=1 (the tests do; a user's run only saves).
"""
import os

MIN_FONT_PT = 8.0


class LayoutError(RuntimeError):
    pass


def _is_colorbar(ax):
    return ax.get_label() == "<colorbar>" or hasattr(ax, "_colorbar")


def _overlap(a, b, tol=1.0):
    """Bounding boxes that share more than `tol` pixels in both directions."""
    return (min(a.x1, b.x1) - max(a.x0, b.x0) > tol) and (min(a.y1, b.y1) - max(a.y0, b.y0) > tol)


def _name(ax):
    t = ax.get_title() or ax.get_ylabel() or ax.get_xlabel() or "an axes"
    return repr(t.split("\n")[0][:50])


def problems(fig):
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    axes = [ax for ax in fig.axes if ax.get_visible()]
    data = [ax for ax in axes if not _is_colorbar(ax) and ax.axison]
    cbars = [ax for ax in axes if _is_colorbar(ax)]
    out = []
    titles = [(f"the title of {_name(ax)}", t) for ax in data
              for t in (ax.title, ax._left_title, ax._right_title) if t.get_text()]
    if fig._suptitle is not None and fig._suptitle.get_text():
        titles.append(("the figure's title", fig._suptitle))
    fb = fig.bbox
    for what, t in titles:
        tb = t.get_window_extent(r)
        if tb.x0 < fb.x0 - 1 or tb.x1 > fb.x1 + 1 or tb.y1 > fb.y1 + 1:
            out.append(f"{what} ({t.get_text()[:40]!r}) runs off the figure's edge")
        for ax in data:
            if _overlap(tb, ax.get_window_extent(r)):
                out.append(f"{what} ({t.get_text()[:40]!r}) overlaps the data of {_name(ax)}")
        for cax in cbars:
            if _overlap(tb, cax.get_tightbbox(r)):
                out.append(f"{what} ({t.get_text()[:40]!r}) runs into a colour bar")
        if t.get_fontsize() < MIN_FONT_PT:
            out.append(f"{what} is {t.get_fontsize():.1f} pt (< {MIN_FONT_PT:.0f})")
    for cax in cbars:
        cb = cax.get_tightbbox(r)
        for ax in data:
            if _overlap(cb, ax.get_window_extent(r)):
                out.append(f"a colour bar overlaps the data of {_name(ax)}")
    for ax in data:
        for lab in (ax.xaxis.label, ax.yaxis.label):
            if lab.get_text() and lab.get_fontsize() < MIN_FONT_PT:
                out.append(f"the axis label {lab.get_text()!r} is {lab.get_fontsize():.1f} pt")
        ticks = [t for t in ax.get_xticklabels() + ax.get_yticklabels() if t.get_text()]
        if ticks and min(t.get_fontsize() for t in ticks) < MIN_FONT_PT:
            out.append(f"tick labels of {_name(ax)} are below {MIN_FONT_PT:.0f} pt")
        leg = ax.get_legend()
        if leg is None or not leg.get_visible():
            continue
        lb = leg.get_window_extent(r)
        for line in ax.get_lines():
            xy = line.get_xydata()
            if not len(xy):
                continue
            pts = line.get_transform().transform(xy)
            inside = ((pts[:, 0] > lb.x0) & (pts[:, 0] < lb.x1) & (pts[:, 1] > lb.y0) & (pts[:, 1] < lb.y1))
            if inside.any():
                out.append(f"the legend of {_name(ax)} covers {int(inside.sum())} points of "
                           f"{line.get_label()!r}")
    return out


def save(fig, path, **kw):
    if os.environ.get("GRANSHOCK_FIGURE_CHECK") == "1":
        found = problems(fig)
        if found:
            raise LayoutError(f"{path}: " + "; ".join(found))
    fig.savefig(path, **kw)
