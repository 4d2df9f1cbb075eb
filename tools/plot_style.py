"""The look shared by every figure of blowout (tools/plot_reproduction.py, plot_run.py,
plot_sweep.py): one colour and line style per controller, the same in every figure, and
the helpers that draw the lane and the blow-out onset.

A figure that shows two cases with the same controller (brush and Magic Formula tyres,
say) keeps the controller's colour and line style and tells them apart by markers.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DEG = 180.0 / 3.141592653589793
LANE_HALF_WIDTH_M = 3.75 / 2  # the lane's edges, straight road
LANE_EXIT_M = 0.975  # the CG's deviation at which a 1.8 m wide car leaves the lane

# controller.type -> style. Every figure draws a controller this way.
CONTROLLER_STYLES = {
    "none": dict(color="#c0392b", ls="-", lw=2.0),
    "smc": dict(color="#2471a3", ls="-", lw=1.8),
    "pid": dict(color="#27ae60", ls="--", lw=1.6),
}
# controller.type -> its name in legends (as the reproduction's figures name them).
CONTROLLER_NAMES = {"none": "no control", "smc": "SMC", "pid": "yaw-rate PID", "lqr": "LQR"}
# Controllers this table does not know yet (drawn after the known ones).
OTHER_STYLES = [dict(color="#8e44ad", ls="-.", lw=1.6), dict(color="#d68910", ls=":", lw=1.8)]
# The second, third... case of the same controller in one figure.
REPEAT_MARKERS = [None, "o", "s", "^", "D", "v"]
# A sweep's groups that are not controllers (plot_sweep.py --split on another key).
GROUP_COLORS = ["#c0392b", "#2471a3", "#27ae60", "#8e44ad", "#d68910", "#17a589", "#7f8c8d"]


def controller_style(controller):
    """The style of one controller (an unknown name gets a fixed one of OTHER_STYLES)."""
    if controller in CONTROLLER_STYLES:
        return dict(CONTROLLER_STYLES[controller])
    return dict(OTHER_STYLES[sum(map(ord, str(controller))) % len(OTHER_STYLES)])


def controller_name(controller):
    return CONTROLLER_NAMES.get(controller, "controller %s" % controller)


def run_styles(controllers):
    """One style per line of a figure, from each line's controller: the controller's colour
    and line style; repeats of a controller get markers."""
    seen = {}
    styles = []
    for c in controllers:
        n = seen.get(c, 0)
        seen[c] = n + 1
        st = controller_style(c)
        marker = REPEAT_MARKERS[n % len(REPEAT_MARKERS)]
        if marker:
            st.update(marker=marker, markevery=0.08, ms=4)
        styles.append(st)
    return styles


def group_style(index):
    return dict(color=GROUP_COLORS[index % len(GROUP_COLORS)], ls="-", lw=1.6)


def fail(message):
    """Bad input: one line on standard error and exit status 2 (blowout shows the line as
    its own error)."""
    print(message.replace("\n", " "), file=sys.stderr)
    sys.exit(2)


def save(fig, path):
    """Writes the figure through a temporary file: nothing half-written is left behind, and
    a figure that cannot be written is bad input (fail)."""
    tmp = path + ".tmp.png"
    try:
        fig.savefig(tmp, dpi=110)
        os.replace(tmp, path)
    except OSError as e:
        try:
            os.remove(tmp)
        except OSError:
            pass
        fail("%s: cannot write the figure: %s" % (path, e.strerror or e))
    finally:
        plt.close(fig)


def start_time_at_zero(ax):
    """A time axis starts at t = 0, the start of the run (matplotlib's margin would put it
    a little before)."""
    ax.set_xlim(left=0.0)


def unique_labels(labels, cases):
    """The legend's labels, each naming its line once: a label that two lines share gets its
    case's name appended (the lqr figure has "paper SMC, told the onset" for FL and RL)."""
    labels = list(labels)
    counts = {lab: labels.count(lab) for lab in labels}
    return ["%s (%s)" % (lab, c) if counts[lab] > 1 else lab for lab, c in zip(labels, cases)]


def figure_legend(fig, ax, top):
    """One legend for the whole figure, above its panels (in a panel, loc="best" hid data
    that filled the panel). ax: the panel whose lines it names; top: the figure fraction
    under the suptitle. Returns the top of the panels' area (for tight_layout's rect)."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return top
    ncol = min(len(handles), 2 if max(len(lab) for lab in labels) > 40 else 4)
    legend = fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, top),
                        ncol=ncol, fontsize=9, frameon=False)
    box = legend.get_window_extent(fig.canvas.get_renderer())
    return top - box.height / fig.bbox.height - 0.005


def mark_onset(ax, onset, text=True):
    """The blow-out onset: a dotted line, labelled at the top unless text is False."""
    if onset is None:
        return
    ax.axvline(onset, color="0.4", lw=0.8, ls=":")
    if not text:
        return
    ax.text(onset, 1.0, " blow-out", transform=ax.get_xaxis_transform(), va="top", ha="left",
            fontsize=8, color="0.3")


def draw_exit_lines(ax, exit_y=LANE_EXIT_M, name="Y"):
    """The lateral-deviation panel: where the car leaves its lane (name: the offset's
    symbol, "e_y" on a curved road). exit_y: one deviation, or several (overlaid runs of
    cars or lanes of different widths): a pair of lines each, and one label that lists
    them (a label each would overlap)."""
    values = sorted({float(v) for v in (exit_y if hasattr(exit_y, "__iter__") else [exit_y])})
    for v in values:
        for s in (-1, 1):
            ax.axhline(s * v, color="k", lw=0.8, ls="--")
    # At the right end, under the highest line: the blow-out label is at the top, at the onset.
    listed = ", ".join("%.3f" % v for v in values)
    ax.text(0.99, values[-1], "lane exit (|%s| = %s m) " % (name, listed), transform=ax.get_yaxis_transform(), va="top", ha="right", fontsize=8)


def draw_straight_lane(ax, exit_y=LANE_EXIT_M):
    """The trajectory panel of a straight road: lane edges (solid), lane exit (dashed)."""
    for s in (-1, 1):
        ax.axhline(s * LANE_HALF_WIDTH_M, color="k", lw=1.2)
        ax.axhline(s * exit_y, color="k", lw=0.7, ls="--")
