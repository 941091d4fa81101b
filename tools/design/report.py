"""The design reports: text tables for stderr, the members workbook, and the DXFs of
lines coloured by von Mises stress or by thickness group. Units: m, t, MPa."""

from __future__ import annotations

import numpy as np

from cellwall.formats.model import Model, Table


def summary_text(t: Table) -> str:
    head = (
        f"  {'case':<6} {'applied Fz':>11} {'reaction Fz':>11} {'eq.err':>8} {'max|U|':>9} "
        f"{'max|Uz|':>9} {'max vM':>8} {'line':>6} {'buckling':>9} {'steel':>8}"
    )
    units = (
        f"  {'':<6} {'kN':>11} {'kN':>11} {'':>8} {'m':>9} {'m':>9} {'MPa':>8} {'':>6} "
        f"{'':>9} {'t':>8}"
    )
    rows = [head, units]
    for k in range(len(t)):
        b = t["buckling_factor"][k]
        rows.append(
            f"  {t['case'][k]:<6} {t['applied_fz'][k]:11.1f} {t['reaction_fz'][k]:11.1f} "
            f"{t['equilibrium_error'][k]:8.1e} {t['max_u'][k]:9.4f} {t['max_uz'][k]:9.4f} "
            f"{t['max_von_mises'][k]:8.1f} {t['max_vm_line'][k]:6d} "
            f"{'' if not np.isfinite(b) else f'{b:.3f}':>9} {t['steel_t'][k]:8.1f}"
        )
    return "\n".join(rows)


def criteria_text(t: Table) -> str:
    rows = [f"  {'criterion':<44} {'case':<5} {'value':>10} {'limit':>10} {'util':>6}  pass"]
    for k in range(len(t)):
        lim = t["limit"][k]
        u = t["utilisation"][k]
        rows.append(
            f"  {t['criterion'][k]:<44} {t['case'][k]:<5} {t['value'][k]:10.4g} "
            f"{'' if not np.isfinite(lim) else f'{lim:.4g}':>10} "
            f"{'' if not np.isfinite(u) else f'{u:.2f}':>6}  {t['pass'][k]}"
        )
    return "\n".join(rows)


STRESS_BANDS = 8


def stress_colour(v: np.ndarray, vmax: float) -> np.ndarray:
    """RGB (k, 3) ints: blue (0) -> green -> red (vmax and above)."""
    s = np.clip(np.nan_to_num(v) / vmax, 0, 1)
    r = np.clip(2 * s - 0.0, 0, 1) * 255
    g = (1 - np.abs(2 * s - 1)) * 255
    b = np.clip(1 - 2 * s, 0, 1) * 255
    return np.column_stack([r, g, b]).astype(int)


def write_stress_dxf(model: Model, path: str, case: str = "ULS", allowable: float = 400.0) -> str:
    """A DXF of the lines coloured by their maximum von Mises stress under ``case`` (the
    first case of the stresses table when it has none of ``case``); returns the case drawn.

    Lines go on layers by stress band (``VM_000-050`` ... in MPa, band width
    ``allowable / 8``, the last band everything above the allowable) with a true colour
    from blue (0) to red (allowable); a legend is written beside the wall in plan and an
    A3 sheet is added (:mod:`cellwall.formats.dxf_sheet`).
    """
    import ezdxf

    from cellwall.formats import dxf_sheet
    from cellwall.formats.dxf import write_line_drawing

    st = model.tables["stresses"]
    if case not in set(st["case"].tolist()):
        case = str(st["case"][0])
    sel = st["case"] == case
    # each line's largest stress under the case (the table may hold several stations)
    lids = model.lines["id"]
    order = np.argsort(lids)
    pos = np.searchsorted(lids[order], st["line"][sel])
    pos = np.minimum(pos, len(lids) - 1)
    hit = lids[order][pos] == st["line"][sel]
    v = np.full(len(lids), -np.inf)
    np.maximum.at(v, order[pos[hit]], st["von_mises"][sel][hit])
    v[np.isneginf(v)] = np.nan
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6  # metres
    width = allowable / STRESS_BANDS
    band = np.minimum((np.nan_to_num(v) // width).astype(int), STRESS_BANDS)
    names = []
    for b in range(STRESS_BANDS + 1):
        lo = b * width
        name = f"VM_{lo:03.0f}-{lo + width:03.0f}" if b < STRESS_BANDS else f"VM_{lo:03.0f}+"
        names.append(name)
        layer = doc.layers.add(name)
        layer.rgb = tuple(int(c) for c in stress_colour(np.array([lo + width / 2]), allowable)[0])
    rows = [f"{model.meta.get('name') or 'wall'}: von Mises [MPa], {case}"]
    for b in range(STRESS_BANDS + 1):
        rgb = stress_colour(np.array([(b + 0.5) * width]), allowable)[0]
        rows.append((f"{names[b]}  {names[b][3:]} MPa", tuple(int(c) for c in rgb)))
    xyz = model.xyz
    title = dxf_sheet.model_rows(model, model.meta.get("name") or None)
    dxf_sheet.finish(doc, xyz, rows, sheet_rows=[*title, f"lines coloured by von Mises, {case}"])
    layers = np.asarray(names)[band]
    write_line_drawing(doc, path, xyz, model.line_nodes(), layers, stress_colour(v, allowable))
    return str(case)


def groups_text(t: Table) -> str:
    """The member groups table as text (t [mm], lines, length [m], steel [t])."""
    head = f"  {'t [mm]':>7} {'lines':>6} {'length [m]':>11} {'steel [t]':>10}"
    cols = zip(t["t_mm"], t["lines"], t["length_m"], t["steel_t"], strict=True)
    rows = [f"  {a:7.1f} {n:6d} {m:11.1f} {w:10.2f}" for a, n, m, w in cols]
    n, m, w = int(t["lines"].sum()), t["length_m"].sum(), t["steel_t"].sum()
    return "\n".join([head, *rows, f"  {'total':>7} {n:6d} {m:11.1f} {w:10.2f}"])


def lower_bound_text(t: Table) -> str:
    """The lower-bound table as text: design, steel [t], % above the lower bound."""
    head = f"  {'design':<44} {'steel [t]':>10} {'above':>8}"
    cols = zip(t["design"], t["steel_t"], t["above_lower_bound_pct"], strict=True)
    return "\n".join([head, *(f"  {d:<44} {w:10.2f} {p:+7.1f}%" for d, w, p in cols)])


def members_tables(
    groups: Table, iterations, an, case: str, allowable: float, lower: Table | None = None
):
    """The member-design report as sheets: groups (with a total row), iterations, the
    utilisation histogram and, given ``lower``, the lower bound (``formats.workbook.Sheet``)."""
    from cellwall.formats.workbook import Column, Sheet

    extra = []
    if lower is not None:
        extra.append(
            Sheet(
                "lower_bound",
                [
                    Column("design", lower["design"].tolist()),
                    Column("steel", lower["steel_t"], "t"),
                    Column("above_lower_bound", lower["above_lower_bound_pct"], "%"),
                ],
            )
        )

    def total(c, v):
        return [*np.asarray(groups[c]).tolist(), v]

    u = an.stresses[case].max / allowable
    edges = np.append(np.arange(0, 1.01, 0.1), np.inf)
    hist, _ = np.histogram(np.nan_to_num(u), bins=edges)
    return [
        Sheet(
            "groups",
            [
                Column("t", total("t_mm", "total"), "mm"),
                Column("lines", total("lines", int(groups["lines"].sum()))),
                Column("length", total("length_m", float(groups["length_m"].sum())), "m"),
                Column("steel", total("steel_t", float(groups["steel_t"].sum())), "t"),
                Column("max_von_mises", total("max_von_mises", None), "MPa"),
            ],
        ),
        Sheet(
            "iterations",
            [
                Column("iteration", np.array([it.number for it in iterations], np.int64)),
                Column("steel", np.array([it.weight for it in iterations], float), "t"),
                Column("max_von_mises", np.array([it.max_von_mises for it in iterations]), "MPa"),
                Column("buckling_factor", np.array([it.buckling for it in iterations], float)),
                Column("changed", np.array([it.changed for it in iterations], np.int64)),
            ],
        ),
        Sheet(
            "utilisation",
            [
                Column("from", edges[:-1], format="0.0"),
                Column("to", [float(h) if np.isfinite(h) else "above" for h in edges[1:]]),
                Column("lines", hist.astype(np.int64)),
            ],
        ),
        *extra,
    ]


def write_group_dxf(model: Model, thickness: np.ndarray, path: str) -> None:
    """A DXF of the lines with a layer (``T<t>MM``) and colour per wall thickness."""
    import ezdxf

    from cellwall.formats import dxf_sheet
    from cellwall.formats.dxf import write_line_drawing

    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6
    xyz = model.xyz
    uniq = np.unique(thickness)[::-1]
    for k, t in enumerate(uniq):
        layer = doc.layers.add(f"T{t * 1000:g}MM")
        layer.color = [1, 2, 3, 4, 5, 6, 30, 140, 200][k % 9]
    names = np.array([f"T{t * 1000:g}MM" for t in uniq.tolist()])
    layers = names[np.searchsorted(-uniq, -np.asarray(thickness))]
    rows = [f"T{t * 1000:g}MM  RHS wall thickness {t * 1000:g} mm" for t in uniq]
    title = dxf_sheet.model_rows(model, model.meta.get("name") or None)
    rows = [f"{title[0]}: member groups", *rows]
    dxf_sheet.finish(doc, xyz, rows, sheet_rows=[*title, "lines on layers by wall thickness"])
    write_line_drawing(doc, path, xyz, model.line_nodes(), layers)
