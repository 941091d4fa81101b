"""The pictures engineers look at before the numbers (matplotlib, PNG).

Each function draws one figure of a model and saves it; titles name the model and the
load case, axes carry units, colour bars their quantity and unit.
"""

from __future__ import annotations

import numpy as np

from cellwall.formats.model import Model

KINDS = ("pattern", "stress", "deformed", "buckling", "groups", "segments")
# colour maps (matplotlib names), shared with the browser view (cellwall.tools.view_html)
STRESS_CMAP, DEFORMED_CMAP, BUCKLING_CMAP, GROUP_CMAP = "jet", "viridis", "plasma", "tab10"
MODE_SIZE = 0.05  # a buckling mode's largest displacement, drawn as this share of the wall


def group_colours(sections) -> dict[str, tuple[float, float, float, float]]:
    """RGBA per section, thickest first, in the order of the groups picture."""
    import matplotlib

    cmap = matplotlib.colormaps[GROUP_CMAP]
    uniq = sorted(set(np.asarray(sections, str).tolist()), key=_thickness_key, reverse=True)
    return {s: cmap(k % 10) for k, s in enumerate(uniq)}


def mode_scale(xyz: np.ndarray, u: np.ndarray) -> float:
    """The factor drawing mode shape ``u`` with its largest displacement MODE_SIZE of the
    wall's size."""
    mag = np.linalg.norm(u, axis=1)
    return MODE_SIZE * float(np.ptp(xyz, axis=0).max()) / max(float(mag.max(initial=0)), 1e-300)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _segments(model: Model, xyz: np.ndarray) -> np.ndarray:
    ends = model.line_nodes()
    return np.stack([xyz[ends[:, 0]], xyz[ends[:, 1]]], axis=1)


def _domain_xy(model: Model) -> np.ndarray:
    n = model.nodes
    if "u" in n and "v" in n:
        return np.column_stack([n["u"], n["v"]]).astype(float)
    return np.column_stack([n["x"], n["y"]]).astype(float)


def _axes3d(plt, xyz: np.ndarray, title: str):
    fig = plt.figure(figsize=(13, 6.5), dpi=110)
    ax = fig.add_subplot(projection="3d")
    lo, hi = xyz.min(axis=0), xyz.max(axis=0)
    pad = np.maximum(0.02 * (hi - lo).max(), 1e-9)
    flat = (hi - lo) < pad
    lo, hi = np.where(flat, lo - pad, lo), np.where(flat, hi + pad, hi)
    ax.set_box_aspect((hi - lo) / (hi - lo).max())
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(title)
    ax.view_init(elev=20, azim=-60)
    return fig, ax


#: the margins tight_layout gives the 13 x 6.5 in 3-D pictures (title above, axis labels,
#: a colour bar beside): set directly, since finding them draws the 3-D scene once more
MARGINS_3D = dict(left=0.012, right=0.988, bottom=0.023, top=0.945)


def _save(fig, path: str) -> None:
    from cellwall.formats.io import atomic_path

    if any(ax.name == "3d" for ax in fig.axes) and tuple(fig.get_size_inches()) == (13, 6.5):
        fig.subplots_adjust(**MARGINS_3D)
    else:
        fig.tight_layout()
    with atomic_path(path, suffix=".png") as tmp:
        fig.savefig(tmp, format="png")
    import matplotlib.pyplot as plt

    plt.close(fig)


def _case_values(model: Model, table: str, case: str, key: str, col: str) -> dict[int, float]:
    t = model.tables[table]
    sel = t["case"] == case
    return dict(zip(t[key][sel].tolist(), np.asarray(t[col][sel], float).tolist(), strict=True))


def node_vectors(model: Model, table: str, sel: np.ndarray) -> np.ndarray:
    """(n, 3) translations of the nodes from the rows ``sel`` of a results table."""
    t = model.tables[table]
    u = np.zeros((len(model.nodes), 3))
    u[model.node_index(t["node"][sel])] = np.column_stack(
        [t["ux"][sel], t["uy"][sel], t["uz"][sel]]
    )
    return u


def pattern(model: Model, path: str, name: str) -> None:
    """The unfolded pattern: lines, boundary tags and the realised cell size field."""
    plt = _plt()
    from matplotlib.collections import LineCollection, PolyCollection

    uv = _domain_xy(model)
    fig, ax = plt.subplots(figsize=(14, 4.8), dpi=110)
    if len(model.cells):
        rows = model.node_index(model.cells["nodes"].values)
        offs = model.cells["nodes"].offsets
        polys = [uv[rows[offs[k] : offs[k + 1]]] for k in range(len(model.cells))]
        x, y = zip(*[(p[:, 0], p[:, 1]) for p in polys], strict=True)
        area = np.array(
            [
                0.5 * abs(np.dot(a, np.roll(b, -1)) - np.dot(b, np.roll(a, -1)))
                for a, b in zip(x, y, strict=True)
            ]
        )
        size = np.sqrt(area)
        pc = PolyCollection(polys, array=size, cmap="viridis", edgecolors="none", alpha=0.75)
        ax.add_collection(pc)
        fig.colorbar(pc, ax=ax, label="cell size sqrt(area) [m]", shrink=0.8)
    if "size" in model.nodes:
        sc = ax.scatter(uv[:, 0], uv[:, 1], c=model.nodes["size"], s=6, cmap="magma")
        fig.colorbar(sc, ax=ax, label="target spacing [m]", shrink=0.8)
    if len(model.lines):
        ends = model.line_nodes()
        ax.add_collection(LineCollection(uv[ends], colors="k", linewidths=0.6))
    for tag, colour in (
        ("bottom", "tab:brown"),
        ("top", "tab:green"),
        ("left", "tab:blue"),
        ("right", "tab:red"),
    ):
        m = model.has_tag(tag)
        if m.any():
            ax.plot(uv[m, 0], uv[m, 1], "o", ms=2.5, color=colour, label=tag)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("unfolded length u [m]")
    ax.set_ylabel("height v [m]")
    ax.legend(loc="upper left", fontsize=8, ncols=4)
    ax.set_title(
        f"{name}: unfolded pattern ({len(model.nodes)} nodes, {len(model.lines)} lines, "
        f"{len(model.cells)} cells)"
    )
    _save(fig, path)


def stress(model: Model, path: str, name: str, case: str, allowable: float = 400.0) -> None:
    """The 3-D wall with lines coloured by their maximum von Mises stress."""
    plt = _plt()
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    vm = _case_values(model, "stresses", case, "line", "von_mises")
    v = np.array([vm.get(int(k), np.nan) for k in model.lines["id"]])
    xyz = model.xyz
    fig, ax = _axes3d(plt, xyz, f"{name}: von Mises stress, {case} (max {np.nanmax(v):.0f} MPa)")
    lc = Line3DCollection(_segments(model, xyz), array=v, cmap=STRESS_CMAP, linewidths=1.2)
    lc.set_clim(0, max(allowable, np.nanmax(v)))
    ax.add_collection3d(lc)
    fig.colorbar(lc, ax=ax, label="von Mises [MPa]", shrink=0.6, pad=0.08)
    _save(fig, path)


def deformed(model: Model, path: str, name: str, case: str, scale: float = 100.0) -> None:
    """Undeformed (grey) and deformed shape magnified ``scale`` times, coloured by |U|."""
    plt = _plt()
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    u = node_vectors(model, "displacements", model.tables["displacements"]["case"] == case)
    xyz = model.xyz
    mag = np.linalg.norm(u, axis=1)
    title = f"{name}: deformed shape x{scale:g}, {case} (max |U| {mag.max() * 1000:.1f} mm)"
    fig, ax = _axes3d(plt, np.vstack([xyz, xyz + scale * u]), title)
    ax.add_collection3d(Line3DCollection(_segments(model, xyz), colors="0.75", linewidths=0.5))
    ends = model.line_nodes()
    lc = Line3DCollection(
        _segments(model, xyz + scale * u),
        array=mag[ends].mean(axis=1) * 1000,
        cmap=DEFORMED_CMAP,
        linewidths=1.2,
    )
    ax.add_collection3d(lc)
    fig.colorbar(lc, ax=ax, label="|U| [mm]", shrink=0.6, pad=0.08)
    _save(fig, path)


def buckling(model: Model, path: str, name: str, case: str, mode: int = 1) -> None:
    """A buckling mode shape (largest displacement drawn as 5 % of the wall size)."""
    plt = _plt()
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    t = model.tables["modes"]
    u = node_vectors(model, "modes", (t["case"] == case) & (t["mode"] == mode))
    b = model.tables["buckling"]
    f = b["factor"][(b["case"] == case) & (b["mode"] == mode)]
    xyz = model.xyz
    mag = np.linalg.norm(u, axis=1)
    k = mode_scale(xyz, u)
    title = f"{name}: buckling mode {mode}, {case}, factor {f[0]:.2f}" if len(f) else name
    fig, ax = _axes3d(plt, np.vstack([xyz, xyz + k * u]), title)
    ax.add_collection3d(Line3DCollection(_segments(model, xyz), colors="0.8", linewidths=0.4))
    ends = model.line_nodes()
    lc = Line3DCollection(
        _segments(model, xyz + k * u),
        array=mag[ends].mean(axis=1) / mag.max(),
        cmap=BUCKLING_CMAP,
        linewidths=1.2,
    )
    ax.add_collection3d(lc)
    fig.colorbar(lc, ax=ax, label="relative mode amplitude [-]", shrink=0.6, pad=0.08)
    _save(fig, path)


def groups(model: Model, path: str, name: str) -> None:
    """Lines coloured by their section (member groups)."""
    plt = _plt()
    from matplotlib.lines import Line2D
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    sec = model.lines["section"].astype(str)
    colour = group_colours(sec)
    uniq = list(colour)
    xyz = model.xyz
    fig, ax = _axes3d(plt, xyz, f"{name}: member groups ({len(uniq)} sections)")
    ax.add_collection3d(
        Line3DCollection(_segments(model, xyz), colors=[colour[s] for s in sec], linewidths=1.2)
    )
    counts = {s: int((sec == s).sum()) for s in uniq}
    ax.legend(
        handles=[
            Line2D([0], [0], color=colour[s], lw=3, label=f"{s} ({counts[s]} lines)") for s in uniq
        ],
        loc="upper left",
        fontsize=8,
    )
    _save(fig, path)


def _thickness_key(name: str) -> float:
    from cellwall.formats.sections import parse_rhs_name

    spec = parse_rhs_name(name)
    return spec.t if spec else 0.0


def segments(model: Model, path: str, name: str) -> None:
    """Fabrication segments: the pieces' corner polygons in 3-D, numbered."""
    plt = _plt()
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    t = model.tables["segments"]
    corners = [
        np.array([[t[f"{c}x"][k], t[f"{c}y"][k], t[f"{c}z"][k]] for c in ("p1", "p2", "p3", "p4")])
        for k in range(len(t))
    ]
    allp = np.vstack(corners)
    fig, ax = _axes3d(plt, allp, f"{name}: fabrication segments ({len(t)} pieces)")
    cmap = plt.get_cmap("tab20")
    ax.add_collection3d(
        Poly3DCollection(
            corners,
            facecolors=[cmap(k % 20) for k in range(len(t))],
            edgecolors="k",
            linewidths=0.6,
            alpha=0.8,
        )
    )
    for k, c in enumerate(corners):
        ax.text(*c.mean(axis=0), str(t["id"][k] if "id" in t else k + 1), fontsize=6)
    _save(fig, path)
