"""The wall in 3-D as one self-contained HTML page (plotly, its JavaScript embedded).

Traces: the members coloured by their largest von Mises stress under a case (ULS when the
model has it) or, without stresses, by section (the colours of ``cw-plot --kind
groups``); the deformed shape of the displacement cases with a slider for the
magnification; each buckling mode (toggled in the legend, drawn with its largest
displacement 5 % of the wall); supports (markers, fixed DOFs in the hover) and nodal
loads of each load case (cones). Hovering a member shows its line id, section and
stresses. Units: m, kN, MPa.
"""

from __future__ import annotations

import numpy as np

from cellwall.formats.model import Model

from . import pictures as P

DEFORM_SCALES = (0, 10, 20, 50, 100, 200, 500, 1000)
DEFAULT_SCALE = 100  # the thesis figures' magnification

#: the page's own magnification of the deformed shapes: the slider's steps carry no
#: coordinates; this script redraws the deformed traces from the undeformed polyline and
#: each case's displacements (typed arrays in base64, see :func:`_encoded`),
#: ``cellwallMagnify(s)`` from the slider
_MAGNIFY_JS = """
(function () {
  var gd = document.getElementById('{plot_id}');
  var D = %s;
  function decode(e) {
    var s = atob(e.bdata), a = new Uint8Array(s.length);
    for (var i = 0; i < s.length; i++) a[i] = s.charCodeAt(i);
    return e.dtype === 'f8' ? new Float64Array(a.buffer) : new Float32Array(a.buffer);
  }
  var base = D.base.map(decode);
  var disp = D.disp.map(function (c) { return c.map(decode); });
  window.cellwallMagnify = function (s) {
    var xyz = [[], [], []];
    disp.forEach(function (u) {
      for (var k = 0; k < 3; k++) {
        var b = base[k], d = u[k], o = new b.constructor(b.length);
        for (var i = 0; i < b.length; i++) o[i] = b[i] + s * d[i];
        xyz[k].push(o);
      }
    });
    return Plotly.restyle(gd, {x: xyz[0], y: xyz[1], z: xyz[2]}, D.traces);
  };
  gd.on('plotly_sliderchange', function (e) {
    window.cellwallMagnify(parseFloat(e.step.label));
  });
})();
"""


def _colourscale(name: str, n: int = 11) -> list[list]:
    """A plotly colour scale sampled from the colour map ``name`` (matplotlib's maps)."""
    from .colours import colour_scale

    return colour_scale(name, n)


def _drawn_dtype(xyz: np.ndarray) -> type:
    """float32 for points whose float32 rounding is below 1e-5 of their extent (a
    hundredth of a millimetre on a wall of 200 m near the origin; half the page's bytes
    of float64), else float64 (coordinates far from the origin, e.g. a site grid)."""
    a = np.asarray(xyz, dtype=float)
    if not a.size or not np.isfinite(a).all():
        return np.float64
    extent = float(np.ptp(a, axis=0).max())
    return np.float32 if float(np.abs(a).max()) * 2.0**-24 <= 1e-5 * extent else np.float64


def _polyline(xyz: np.ndarray, ends: np.ndarray) -> tuple[np.ndarray, ...]:
    """x, y, z of all segments in one trace, NaN between segments (see
    :func:`_drawn_dtype`)."""
    pts = np.full((len(ends), 3, 3), np.nan, dtype=_drawn_dtype(xyz))
    pts[:, 0], pts[:, 1] = xyz[ends[:, 0]], xyz[ends[:, 1]]
    flat = pts.reshape(-1, 3)
    return flat[:, 0].copy(), flat[:, 1].copy(), flat[:, 2].copy()


def _encoded(a: np.ndarray) -> dict:
    """A float array as a typed array for the page's script: {dtype, bdata}."""
    import base64

    dt = "<f4" if a.dtype == np.float32 else "<f8"
    raw = np.ascontiguousarray(a, dtype=dt).tobytes()
    return {"dtype": dt[1:], "bdata": base64.b64encode(raw).decode("ascii")}


def _lines(xyz: np.ndarray, ends: np.ndarray, name: str, line: dict, **kw):
    """One plotly trace drawing the segments ``ends`` of the points ``xyz``."""
    import plotly.graph_objects as go

    x, y, z = _polyline(xyz, ends)
    return go.Scatter3d(x=x, y=y, z=z, mode="lines", name=name, line=line, **kw)


def _per_vertex(values, fill) -> np.ndarray:
    """One value per segment end (and ``fill`` at the gaps) for :func:`_polyline`: an
    array, which plotly takes whole (a list it checks and copies item by item); numbers
    as float32."""
    a = np.asarray(values, dtype=object if isinstance(fill, str) else np.float32)
    out = np.empty(3 * len(a), dtype=a.dtype)
    out[0::3] = out[1::3] = a
    out[2::3] = fill
    return out


def _hover_data(columns: list) -> np.ndarray:
    """Per-vertex ``customdata`` (3m, k) of k per-segment columns (NaN at the gaps), for a
    ``hovertemplate``: float32, or float64 if an id would not be exact in float32."""
    a = np.column_stack([np.asarray(c, dtype=float) for c in columns])
    big = np.nanmax(np.abs(a), initial=0.0) >= 2**24
    out = np.full((3 * len(a), a.shape[1]), np.nan, dtype=np.float64 if big else np.float32)
    out[0::3] = out[1::3] = a
    return out


def line_stress(model: Model, case: str) -> np.ndarray:
    """The largest von Mises stress (MPa) of each line under ``case`` (NaN if none)."""
    st = model.tables["stresses"]
    sel = st["case"] == case
    v = np.full(len(model.lines), -np.inf)
    ids = model.lines["id"]
    order = np.argsort(ids)
    pos = np.searchsorted(ids, st["line"][sel], sorter=order)
    pos = order[np.clip(pos, 0, len(ids) - 1)]
    ok = ids[pos] == st["line"][sel]
    np.maximum.at(v, pos[ok], np.asarray(st["von_mises"][sel], float)[ok])
    return np.where(np.isfinite(v), v, np.nan)


def stress_case(model: Model, case: str | None = None) -> str | None:
    """The case the members are coloured by: ``case``, else ULS, else the first one."""
    if "stresses" not in model.tables or not len(model.tables["stresses"]):
        return None
    cases = list(dict.fromkeys(model.tables["stresses"]["case"].astype(str).tolist()))
    if case is not None:
        return case if case in cases else None
    return "ULS" if "ULS" in cases else cases[0]


def figure(model: Model, title: str, case: str | None = None, allowable: float = 400.0):
    """The plotly figure of ``model`` (see the module's description) and the data of its
    magnification script (None without displacements)."""
    import plotly.graph_objects as go

    xyz = model.xyz
    ends = model.line_nodes() if len(model.lines) else np.zeros((0, 2), np.int64)
    lid = model.lines["id"].tolist()
    sec = np.asarray(model.lines["section"], str).tolist()
    fig = go.Figure()
    vcase = stress_case(model, case)
    if vcase is not None:
        vm = line_stress(model, vcase)
        cases = list(dict.fromkeys(model.tables["stresses"]["case"].astype(str).tolist()))
        others = [c for c in cases if c != vcase]
        # hover: line id, section, the stress of each case, from numbers on the page
        template = (
            "line %{customdata[0]:.0f}<br>section %{text}"
            f"<br>von Mises {vcase}: %{{customdata[1]:.1f}} MPa"
            + "".join(f"<br>{c}: %{{customdata[{j}]:.1f}} MPa" for j, c in enumerate(others, 2))
            + "<extra></extra>"
        )
        fig.add_trace(
            _lines(
                xyz,
                ends,
                f"members: von Mises {vcase}",
                {
                    "color": _per_vertex(np.nan_to_num(vm), 0.0),
                    "colorscale": _colourscale(P.STRESS_CMAP),
                    "cmin": 0.0,
                    "cmax": float(max(allowable, np.nanmax(vm) if len(vm) else 0.0)),
                    "width": 5,
                    "colorbar": {"title": {"text": "von Mises [MPa]"}, "x": 1.0},
                },
                text=_per_vertex(sec, ""),
                customdata=_hover_data([lid, vm] + [line_stress(model, c) for c in others]),
                hovertemplate=template,
            )
        )
    else:
        colour = P.group_colours(sec)
        from matplotlib.colors import to_hex

        for s, rgba in colour.items():
            rows = np.flatnonzero(np.asarray(sec) == s)
            fig.add_trace(
                _lines(
                    xyz,
                    ends[rows],
                    f"{s} ({len(rows)} lines)",
                    {"color": to_hex(rgba), "width": 5},
                    customdata=_hover_data([np.asarray(lid)[rows]]),
                    hovertemplate=f"line %{{customdata[0]:.0f}}<br>section {s}<extra></extra>",
                )
            )
    magnify = _add_deformed(fig, model, xyz, ends)
    _add_modes(fig, model, xyz, ends)
    _add_supports(fig, model, xyz)
    _add_loads(fig, model, xyz)
    lo, hi = xyz.min(axis=0), xyz.max(axis=0)
    span = np.maximum(hi - lo, 1e-9 * max(float(np.max(hi - lo)), 1.0))
    aspect = span / span.max()
    fig.update_layout(
        title={"text": title},
        scene={
            "xaxis": {"title": {"text": "x [m]"}},
            "yaxis": {"title": {"text": "y [m]"}},
            "zaxis": {"title": {"text": "z [m]"}},
            "aspectmode": "manual",
            "aspectratio": {"x": aspect[0], "y": aspect[1], "z": aspect[2]},
        },
        legend={"x": 0.0, "y": 1.0, "bgcolor": "rgba(255,255,255,0.7)"},
        margin={"l": 0, "r": 0, "t": 40, "b": 0},
        paper_bgcolor="white",
    )
    if magnify:
        # the steps only say the magnification; the page's script redraws the shapes
        steps = [{"label": f"{s}", "method": "skip", "args": [None]} for s in DEFORM_SCALES]
        fig.update_layout(
            sliders=[
                {
                    "active": DEFORM_SCALES.index(DEFAULT_SCALE),
                    "currentvalue": {"prefix": "deformed shape magnified x"},
                    "pad": {"t": 10},
                    "steps": steps,
                }
            ]
        )
    return fig, magnify


def _add_deformed(fig, model: Model, xyz: np.ndarray, ends: np.ndarray) -> dict | None:
    """A deformed-shape trace per displacement case (SLS shown); the data of the page's
    magnification script (:data:`_MAGNIFY_JS`), None without displacements."""

    if "displacements" not in model.tables or not len(ends):
        return None
    d = model.tables["displacements"]
    cases = list(dict.fromkeys(d["case"].astype(str).tolist()))
    combos = (
        set(model.tables["combinations"]["name"].astype(str).tolist())
        if ("combinations" in model.tables)
        else set()
    )
    cases = [c for c in cases if c in combos] or cases  # the combinations, when there are
    shown = "SLS" if "SLS" in cases else cases[0]
    first = len(fig.data)
    disp = []
    for c in cases:
        u = P.node_vectors(model, "displacements", d["case"] == c)
        mag = 1000.0 * np.linalg.norm(u, axis=1)  # mm
        i = ends[:, 0]  # a segment hovers with its first node
        fig.add_trace(
            _lines(
                xyz + DEFAULT_SCALE * u,
                ends,
                f"deformed {c}",
                {"color": "rgba(120,120,120,0.9)", "width": 3},
                customdata=_hover_data([model.nodes["id"][i], mag[i]]),
                hovertemplate=(
                    f"node %{{customdata[0]:.0f}}<br>{c}: |U| %{{customdata[1]:.1f}} mm"
                    "<extra></extra>"
                ),
                visible=True if c == shown else "legendonly",
            )
        )
        disp.append([_encoded(np.nan_to_num(a)) for a in _polyline(u, ends)])
    return {
        "base": [_encoded(a) for a in _polyline(xyz, ends)],
        "disp": disp,
        "traces": list(range(first, first + len(cases))),
    }


def _add_modes(fig, model: Model, xyz: np.ndarray, ends: np.ndarray) -> None:

    if "modes" not in model.tables or not len(ends):
        return
    t = model.tables["modes"]
    b = model.tables.get("buckling")
    keys = list(dict.fromkeys(zip(t["case"].astype(str).tolist(), t["mode"].tolist(), strict=True)))
    for c, mode in keys:
        u = P.node_vectors(model, "modes", (t["case"] == c) & (t["mode"] == mode))
        k = P.mode_scale(xyz, u)
        factor = ""
        if b is not None:
            f = b["factor"][(b["case"] == c) & (b["mode"] == mode)]
            factor = f", factor {float(f[0]):.2f}" if len(f) else ""
        fig.add_trace(
            _lines(
                xyz + k * u,
                ends,
                f"buckling mode {mode}, {c}{factor}",
                {"color": "rgba(200,0,160,0.85)", "width": 3},
                hoverinfo="name",
                visible="legendonly",
            )
        )


def _add_supports(fig, model: Model, xyz: np.ndarray) -> None:
    import plotly.graph_objects as go

    if "supports" not in model.tables or not len(model.tables["supports"]):
        return
    s = model.tables["supports"]
    p = xyz[model.node_index(s["node"])]
    text = [
        f"support at node {n}<br>fixed DOFs (ux uy uz rx ry rz): {dofs}"
        for n, dofs in zip(s["node"].tolist(), s["dofs"].astype(str).tolist(), strict=True)
    ]
    fig.add_trace(
        go.Scatter3d(
            x=p[:, 0],
            y=p[:, 1],
            z=p[:, 2],
            mode="markers",
            name=f"supports ({len(s)})",
            marker={"symbol": "diamond", "size": 2.5, "color": "rgb(60,60,60)"},
            text=text,
            hoverinfo="text",
        )
    )


def _add_loads(fig, model: Model, xyz: np.ndarray) -> None:
    """Nodal forces of each load case as cones (kN), the first case shown."""
    import plotly.graph_objects as go

    if "loads" not in model.tables or not len(model.tables["loads"]):
        return
    t = model.tables["loads"]
    cases = list(dict.fromkeys(t["case"].astype(str).tolist()))
    titles = {}
    if "cases" in model.tables:
        c = model.tables["cases"]
        titles = dict(
            zip(c["name"].astype(str).tolist(), c["title"].astype(str).tolist(), strict=True)
        )
    size = float(np.ptp(xyz, axis=0).max()) or 1.0
    for k, c in enumerate(cases):
        sel = t["case"] == c
        f = np.column_stack([t["fx"][sel], t["fy"][sel], t["fz"][sel]]).astype(float)
        keep = np.linalg.norm(f, axis=1) > 0
        if not keep.any():
            continue
        p = xyz[model.node_index(t["node"][sel][keep])]
        f = f[keep]
        text = [
            f"{c} ({titles.get(c, '')}) at node {n}<br>F = ({a:.2f}, {b:.2f}, {d:.2f}) kN"
            for n, (a, b, d) in zip(t["node"][sel][keep].tolist(), f.tolist(), strict=True)
        ]
        fig.add_trace(
            go.Cone(
                x=p[:, 0],
                y=p[:, 1],
                z=p[:, 2],
                u=f[:, 0],
                v=f[:, 1],
                w=f[:, 2],
                anchor="tip",
                sizemode="raw",  # in data units: the largest force 4 % of the wall's size
                sizeref=0.04 * size / float(np.linalg.norm(f, axis=1).max()),
                showscale=False,
                colorscale=[[0, "#d62728"], [1, "#d62728"]],
                name=f"loads {c} [kN]",
                text=text,
                hoverinfo="text",
                showlegend=True,
                visible=True if k == 0 else "legendonly",
            )
        )


def write_html(
    model: Model, path: str, title: str, case: str | None = None, allowable: float = 400.0
) -> int:
    """Write the page at ``path`` (atomically); its size in bytes. The plotly.js bundle
    (some 4.6 MB) is embedded, so the page opens without a network; the slider's
    magnification is worked out on the page (:data:`_MAGNIFY_JS`), not stored for
    every step."""
    import json
    from pathlib import Path

    from cellwall.formats.io import atomic_path

    fig, magnify = figure(model, title, case, allowable)
    script = _MAGNIFY_JS % json.dumps(magnify) if magnify else None
    html = fig.to_html(
        include_plotlyjs=True, full_html=True, config={"displaylogo": False}, post_script=script
    )
    with atomic_path(path, suffix=".html") as tmp:
        Path(tmp).write_text(html, encoding="utf-8")
    return len(html.encode("utf-8"))
