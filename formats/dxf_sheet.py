"""What makes a DXF of a wall look right in a CAD program: extents, layers, a text block
beside the wall and a plot-ready paper-space sheet.

Every cellwall DXF writer calls :func:`finish` on its ezdxf document last:

- ``$EXTMIN/$EXTMAX`` from the data (ezdxf leaves +/-1e20, so "zoom extents" shows nothing);
- every layer an entity uses is in the layer table;
- a text block (title and legend) beside the wall in plan (the x-y plane at the wall's
  lowest z), its text height scaled to the wall, one row under the other so nothing
  overlaps in plan view;
- a paper-space layout ``A3`` (or ``A1``) with a frame, two viewports showing the wall in
  plan and in elevation at one standard scale (1:100, 1:200, 1:250, 1:500, ...) and a
  title block (wall name, pattern, criteria, date, scale).

Units: model space in metres (``$INSUNITS`` 6). Paper space is drawn in metres too and
plotted at 1 mm = 0.001 unit, so paper limits are the sheet in metres (0.420 x 0.297 for
A3). LibreCAD, which prints model space only, takes its page from those limits and its
print scale from ``$PSVPSCALE``/``$PINSBASE``, which are set to the same standard scale,
so ``librecad dxf2pdf`` makes an A3 page of the plan with the text block.
"""

from __future__ import annotations

import datetime
from collections.abc import Sequence

import numpy as np

PAPER_MM = {"A3": (420.0, 297.0), "A1": (841.0, 594.0)}
SCALES = (50, 100, 200, 250, 500, 1000, 1250, 2000, 2500, 5000, 10000, 20000, 50000)
TEXT_LAYER = "LEGEND"
SHEET_LAYER = "SHEET"
MARGIN_MM = 10.0
TITLE_H_MM = 45.0  # height of the title block strip
TEXT_ROWS_MM = 3.5  # paper text height


def bounds(xyz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(lo, hi)`` corners of the points (a unit box at the origin when there are none)."""
    xyz = np.asarray(xyz, float).reshape(-1, 3)
    xyz = xyz[np.isfinite(xyz).all(axis=1)]
    if not len(xyz):
        return np.zeros(3), np.ones(3)
    return xyz.min(axis=0), xyz.max(axis=0)


def text_height(lo: np.ndarray, hi: np.ndarray) -> float:
    """Text height (m) of the text block: 1.5 % of the wall's plan size, at least 1 mm."""
    size = float(np.hypot(*(hi - lo)[:2])) or float(np.max(hi - lo)) or 1.0
    return max(0.015 * size, 1e-3)


def text_block(
    msp,
    lo: np.ndarray,
    hi: np.ndarray,
    rows: Sequence[str | tuple[str, tuple[int, int, int] | None]],
    layer: str = TEXT_LAYER,
) -> tuple[np.ndarray, np.ndarray]:
    """Write ``rows`` (text, or ``(text, rgb)``) as TEXTs beside the wall; their bounds.

    The block starts two text heights right of the wall's plan box, level with its top
    edge, at the wall's lowest z; row ``k`` sits 1.6 heights under row ``k - 1``.
    """
    h = text_height(lo, hi)
    x0, ytop, z0 = float(hi[0]) + 2 * h, float(hi[1]) - h, float(lo[2])
    width = 0.0
    for k, row in enumerate(rows):
        text, rgb = (row, None) if isinstance(row, str) else row
        t = msp.add_text(text, height=h, dxfattribs={"layer": layer})
        t.set_placement((x0, ytop - 1.6 * h * k, z0))
        if rgb is not None:
            t.rgb = tuple(int(c) for c in rgb)
        width = max(width, 0.6 * h * len(text))  # average glyph width of the standard font
    n = max(len(rows), 1)
    return (
        np.array([x0, ytop - 1.6 * h * (n - 1), z0]),
        np.array([x0 + width, ytop + h, z0]),
    )


def model_rows(model, title: str | None = None) -> list[str]:
    """The title rows of a model: wall name, pattern, criteria, date."""
    from .model import Model

    assert isinstance(model, Model)
    rows = [title or model.meta.get("name", "") or "cellwall wall"]
    pat = pattern_of(model)
    if pat:
        rows.append(f"pattern: {pat}")
    rows.append(f"{len(model.nodes)} nodes, {len(model.lines)} lines, {len(model.cells)} cells")
    rows += criteria_rows(model)
    rows.append(f"date: {datetime.date.today().isoformat()}")
    return rows


def pattern_of(model) -> str:
    """The grid pattern and mesh steps from the model's provenance (``tri L=11 m + hex``)."""
    parts = []
    for cmd in model.provenance:
        w = cmd.split()
        if len(w) < 2 or w[0] not in ("cw-grid", "cw-mesh") or w[1].startswith("-"):
            continue
        if w[1] in ("check", "clean", "modify"):
            continue
        part = w[1]
        if "-L" in w[2:-1]:
            part += f" L={w[w.index('-L') + 1]} m"
        parts.append(part)
    return " + ".join(parts)


def criteria_rows(model) -> list[str]:
    """One row per design criterion of the model's ``criteria`` table (none when absent)."""
    crit = model.tables.get("criteria")
    if crit is None or not len(crit):
        return []
    rows = []
    for name, case, value, limit, ok in zip(
        crit["criterion"].tolist(),
        crit["case"].tolist(),
        np.asarray(crit["value"], float).tolist(),
        np.asarray(crit["limit"], float).tolist(),
        crit["pass"].tolist(),
        strict=True,
    ):
        lim = f" / limit {limit:.4g}" if np.isfinite(limit) else ""
        rows.append(f"{name}, {case}: {value:.4g}{lim} ({ok})")
    return rows


def declare_layers(doc) -> None:
    """Add to the layer table every layer an entity of any layout or block uses."""
    used = set()
    for layout in doc.layouts:
        used.update(e.dxf.layer for e in layout)
    for block in doc.blocks:
        used.update(e.dxf.layer for e in block)
    for name in sorted(used):
        if name not in doc.layers:
            doc.layers.add(name)


def set_extents(doc, lo: np.ndarray, hi: np.ndarray) -> None:
    """``$EXTMIN/$EXTMAX`` (and the model limits) of the drawing.

    ezdxf copies the model space layout's values into the header when it writes."""
    msp = doc.modelspace()
    msp.dxf.extmin = tuple(float(v) for v in lo)
    msp.dxf.extmax = tuple(float(v) for v in hi)
    msp.dxf.limmin = (float(lo[0]), float(lo[1]))
    msp.dxf.limmax = (float(hi[0]), float(hi[1]))
    doc.header["$EXTMIN"] = msp.dxf.extmin
    doc.header["$EXTMAX"] = msp.dxf.extmax


def elevation_direction(xyz: np.ndarray) -> np.ndarray:
    """The horizontal unit vector the wall is best seen along (its plan's thin direction)."""
    xy = np.asarray(xyz, float).reshape(-1, 3)[:, :2]
    if len(xy) < 2:
        return np.array([0.0, 1.0, 0.0])
    d = xy - xy.mean(axis=0)
    w, v = np.linalg.eigh(d.T @ d)
    n = v[:, 0]  # least spread in plan
    if abs(n[1]) >= abs(n[0]):
        n = n if n[1] < 0 else -n  # look from -y like a front view
    else:
        n = n if n[0] < 0 else -n
    return np.array([n[0], n[1], 0.0])


def _dcs_axes(view_dir: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x and y axes of the display coordinates looking along ``-view_dir`` (the
    arbitrary-axis rule of DXF)."""
    n = view_dir / np.linalg.norm(view_dir)
    if abs(n[0]) < 1 / 64 and abs(n[1]) < 1 / 64:
        ax = np.cross([0.0, 1.0, 0.0], n)
    else:
        ax = np.cross([0.0, 0.0, 1.0], n)
    ax /= np.linalg.norm(ax)
    return ax, np.cross(n, ax)


def standard_scale(model_size: np.ndarray, paper_size: np.ndarray) -> int:
    """The smallest standard denominator at which ``model_size`` (m) fits ``paper_size``
    (m)."""
    need = float(np.max(np.asarray(model_size) / np.asarray(paper_size)))
    for s in SCALES:
        if need <= s:
            return s
    return int(np.ceil(need))


def add_sheet(
    doc,
    xyz: np.ndarray,
    rows: Sequence[str],
    paper: str = "A3",
    plan_lo: np.ndarray | None = None,
    plan_hi: np.ndarray | None = None,
) -> int:
    """A paper-space layout named ``paper``: frame, two viewports (plan and elevation, at
    one standard scale) and a title block.

    Returns the scale denominator of the viewports. ``plan_lo/hi`` (the plan box of wall
    and text block) set LibreCAD's print scale and origin for the plan on the same page.
    """
    wmm, hmm = PAPER_MM[paper]
    W, H = wmm / 1000, hmm / 1000
    m, th = MARGIN_MM / 1000, TITLE_H_MM / 1000
    layout = doc.active_layout()  # the paper layout ezdxf takes $PLIMMIN/$PLIMMAX from
    if layout.name != paper:
        if paper in doc.layouts:
            doc.layouts.delete(paper)
        doc.layouts.rename(layout.name, paper)
    layout.page_setup(size=(wmm, hmm), margins=(0, 0, 0, 0), units="mm", scale=(1, 0.001))
    layout.dxf.limmin = (0.0, 0.0)
    layout.dxf.limmax = (W, H)
    layout.dxf.extmin = (0.0, 0.0, 0.0)
    layout.dxf.extmax = (W, H, 0.0)
    att = {"layer": SHEET_LAYER}
    layout.add_lwpolyline(
        [(m, m), (W - m, m), (W - m, H - m), (m, H - m)], close=True, dxfattribs=att
    )
    layout.add_lwpolyline([(m, m + th), (W - m, m + th)], dxfattribs=att)
    # two viewports side by side at one standard scale: plan (top view) and elevation
    xyz = np.asarray(xyz, float).reshape(-1, 3)
    if not len(xyz):
        xyz = np.zeros((1, 3))
    lo, hi = bounds(xyz)
    centre = (lo + hi) / 2
    views = {"plan": np.array([0.0, 0.0, 1.0]), "elevation": -elevation_direction(xyz)}
    gap = 0.005
    box = np.array([(W - 2 * m - 3 * gap) / 2, H - 2 * m - th - 2 * gap])
    frames = {}
    for name, view in views.items():
        ax, ay = _dcs_axes(view)
        d = xyz - centre
        px, py = d @ ax, d @ ay
        frames[name] = (
            np.array([np.ptp(px), np.ptp(py)]),
            np.array([px.max() + px.min(), py.max() + py.min()]) / 2,
        )
    need = np.max([np.maximum(span, 1e-9) * 1.05 for span, _ in frames.values()], axis=0)
    scale = standard_scale(need, box)
    for k, (name, view) in enumerate(views.items()):
        span, mid = frames[name]
        vp = layout.add_viewport(
            center=(m + gap + box[0] / 2 + k * (box[0] + gap), m + th + gap + box[1] / 2),
            size=(float(box[0]), float(box[1])),
            view_center_point=(float(mid[0]), float(mid[1])),
            view_height=float(box[1]) * scale,
            dxfattribs=att,
        )
        vp.dxf.view_direction_vector = tuple(float(v) for v in view)
        vp.dxf.view_target_point = tuple(float(v) for v in centre)
        label = layout.add_text(f"{name} 1:{scale}", height=TEXT_ROWS_MM / 1000, dxfattribs=att)
        label.set_placement((m + gap + k * (box[0] + gap) + 0.003, H - m - gap - 0.006))
    # title block: rows in two columns, 3.5 mm text
    th_txt = TEXT_ROWS_MM / 1000
    info = [*rows, f"plan and elevation 1:{scale} on {paper} ({wmm:.0f} x {hmm:.0f} mm)"]
    per_col = max(int((th - 0.006) // (1.6 * th_txt)), 1)
    for k, text in enumerate(info):
        col, row = divmod(k, per_col)
        t = layout.add_text(text[:110], height=th_txt, dxfattribs=att)
        t.set_placement((m + 0.005 + col * (W - 2 * m) / 2, m + th - 0.008 - row * 1.6 * th_txt))
    # LibreCAD prints model space: the plan at a standard scale, centred on the page
    if plan_lo is not None and plan_hi is not None:
        size = np.maximum((plan_hi - plan_lo)[:2], 1e-9)
        s2 = standard_scale(size * 1.05, np.array([W - 2 * m, H - 2 * m]))
        doc.header["$PSVPSCALE"] = 1.0 / s2
        base = (np.array([W, H]) - size / s2) / 2 - plan_lo[:2] / s2
        doc.header["$PINSBASE"] = (float(base[0]), float(base[1]), 0.0)
    return scale


def finish(
    doc,
    xyz: np.ndarray,
    rows: Sequence[str | tuple[str, tuple[int, int, int] | None]] = (),
    sheet_rows: Sequence[str] | None = None,
    paper: str = "A3",
) -> None:
    """Dress ``doc`` for CAD: text block ``rows`` beside the wall, a paper sheet whose
    title block shows ``sheet_rows`` (default: the text rows), extents and layers."""
    lo, hi = bounds(xyz)
    msp = doc.modelspace()
    tlo, thi = lo, hi
    if rows:
        tlo, thi = text_block(msp, lo, hi, rows)
    plo, phi = np.minimum(lo, tlo), np.maximum(hi, thi)
    texts = [r if isinstance(r, str) else r[0] for r in (sheet_rows or rows)]
    add_sheet(doc, xyz, texts, paper, plo, phi)
    set_extents(doc, plo, phi)
    declare_layers(doc)
