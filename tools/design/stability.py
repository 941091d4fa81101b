"""Model data for stability analysis: materials, end releases, imperfections, second order.

Materials: the ``materials`` table (``name E G`` kN/m2, ``density`` kg/m3, ``fy`` MPa);
each section names its material. Without a materials table, sections naming ``steel``
take steel (E = 210 GPa, G = E / 2.6, 7850 kg/m3), which the command says on stderr.
End releases: the ``releases`` table, one row per line end (``line``, ``end`` = i or j,
``dofs`` six 0/1 characters for the local ux uy uz rx ry rz, ``1`` released).
Forces kN, lengths m.
"""

from __future__ import annotations

import re

import numpy as np

from cellwall.formats.errors import InputError
from cellwall.formats.model import Model

DOFS = "ux uy uz rx ry rz".split()
STEEL_NOTE = (
    "no materials table: sections naming 'steel' take E = 210 GPa, G = 80.8 GPa, "
    "7850 kg/m3 (EN 1993-1-1 3.2.6)"
)


def material_table(model: Model) -> dict:
    """Materials of the model's ``materials`` table by name (cellwall.fe.Material)."""
    from cellwall.fe import Material

    t = model.tables.get("materials")
    out = {}
    if t is None:
        return out
    for k in range(len(t)):
        name = str(t["name"][k])
        E, G, rho = (float(t[c][k]) for c in ("E", "G", "density"))
        fy = float(t["fy"][k]) if "fy" in t else float("nan")
        where = f"materials row {k + 1} ({name})"
        if not (np.isfinite(E) and E > 0 and np.isfinite(G) and G > 0):
            raise InputError(f"{where}: E and G must be > 0 kN/m2, got E={E} G={G}")
        if not (np.isfinite(rho) and rho >= 0):
            raise InputError(f"{where}: density must be >= 0 kg/m3, got {rho}")
        if not (np.isnan(fy) or fy > 0):
            raise InputError(f"{where}: fy must be > 0 MPa, got {fy}")
        if not 1e6 <= E <= 1e9:
            raise InputError(
                f"{where}: E = {E:g} kN/m2 is implausible (E is in kN/m2: steel 2.1e8)"
            )
        if name in out:
            raise InputError(f"{where}: material {name!r} is defined twice")
        out[name] = Material(E=E, G=G, density=rho, fy=None if np.isnan(fy) else fy, name=name)
    return out


def section_materials(model: Model, specs) -> tuple[list, list[str]]:
    """The Material of each section spec, and notes on assumed values (for stderr).

    A section naming a material the materials table lacks is an error; without a
    materials table only ``steel`` is known (the assumption is noted)."""
    from cellwall.fe import STEEL

    mats = material_table(model)
    notes: list[str] = []
    out = []
    for s in specs:
        name = s.material or "steel"
        if name in mats:
            out.append(mats[name])
        elif not mats and name.lower() == "steel":
            out.append(STEEL)
            if not notes:
                notes.append(STEEL_NOTE)
        else:
            have = ", ".join(sorted(mats)) or "none: the model has no materials table"
            raise InputError(
                f"section {s.name} names material {name!r}, which the materials table "
                f"lacks (have: {have})"
            )
    return out, notes


def release_array(model: Model) -> np.ndarray | None:
    """End releases (m, 12) bool in local axes from the ``releases`` table, or None."""
    from cellwall.formats.model import lookup

    t = model.tables.get("releases")
    if t is None or len(t) == 0:
        return None
    rows, ok = lookup(model.lines["id"], t["line"])
    if not ok.all():
        k = int(np.flatnonzero(~ok)[0])
        raise InputError(f"releases row {k + 1}: no line {t['line'][k]}")
    out = np.zeros((len(model.lines), 12), bool)
    for k, (row, end, code) in enumerate(
        zip(
            rows.tolist(),
            t["end"].astype(str).tolist(),
            t["dofs"].astype(str).tolist(),
            strict=True,
        )
    ):
        if end not in ("i", "j"):
            raise InputError(f"releases row {k + 1}: end must be i or j, got {end!r}")
        if len(code) != 6 or set(code) - {"0", "1"}:
            raise InputError(
                f"releases row {k + 1}: dofs must be six 0/1 digits (ux uy uz rx ry rz, "
                f"1 = released), got {code!r}"
            )
        off = 0 if end == "i" else 6
        out[row, off : off + 6] |= np.array([c == "1" for c in code])
    return out


_IMP = re.compile(r"^\s*(\d+)\s*:\s*(?:L\s*/\s*([0-9.eE+-]+)|([0-9.eE+-]+)\s*(?:m)?)\s*$")


def parse_imperfection(text: str, length: float) -> tuple[int, float]:
    """``MODE:AMPLITUDE`` -> (mode, amplitude [m]); AMPLITUDE is metres (``0.02``) or
    ``L/N`` with L = ``length`` [m] (the span, by default the wall height)."""
    m = _IMP.match(text)
    if not m:
        raise InputError(
            f"--imperfection {text!r} must look like MODE:AMPLITUDE, e.g. 1:L/300 or 1:0.02 (m)"
        )
    mode = int(m.group(1))
    if mode < 1:
        raise InputError(f"--imperfection {text!r}: the mode number starts at 1")
    try:
        amp = length / float(m.group(2)) if m.group(2) else float(m.group(3))
    except (ValueError, ZeroDivisionError):
        raise InputError(f"--imperfection {text!r}: bad amplitude") from None
    if not (np.isfinite(amp) and amp > 0):
        raise InputError(f"--imperfection {text!r}: the amplitude must be > 0 m, got {amp}")
    return mode, amp


def unstable_message(e) -> str:
    """One line from an UnstableModelError (whose message already names node ids)."""
    msg = str(e).split("\n")[0]
    return msg if msg.startswith("unstable model") else f"unstable model: {msg}"


def caught_messages(caught) -> list[str]:
    """The texts of recorded fe warnings worth a line on stderr."""
    from cellwall.fe.errors import LargeDisplacementWarning, NearMechanismWarning

    kinds = (NearMechanismWarning, LargeDisplacementWarning)
    return [str(w.message) for w in caught if issubclass(w.category, kinds)]


def second_order_case(an, name: str, imperfection: str | None, geometric: str, span: float):
    """Second-order analysis of case/combination ``name`` of a solved Analysis.

    The result goes into ``an.results.combinations`` and ``an.stresses`` as
    ``NAME_2nd``; returns (result name, SecondOrderResult, note for stderr). With an
    imperfection ``MODE:AMPLITUDE`` the mode comes from ``an.buckling[name]``.
    """
    from cellwall.fe import SecondOrderError, mode_imperfection, second_order, von_mises

    if name not in an.results.names():
        raise InputError(
            f"--second-order asked for {name!r}, which is neither a case nor a combination "
            f"(have: {', '.join(an.results.names())})"
        )
    imp = None
    crit = None
    b = an.buckling.get(name)
    if b is not None and len(b.factors):
        crit = float(b.factors[0])
    what = "no imperfection"
    if imperfection:
        mode, amp = parse_imperfection(imperfection, span)
        if b is None:
            raise InputError(f"--imperfection needs the buckling modes of {name}")
        if mode > len(b.factors):
            raise InputError(
                f"--imperfection mode {mode}: only {len(b.factors)} buckling modes of {name}"
            )
        imp = mode_imperfection(b, mode, amp)
        what = f"imperfection: buckling mode {mode} scaled to {amp:.4g} m"
    try:
        so = second_order(
            an.frame,
            name,
            imperfection=imp,
            geometric=geometric,
            backend=an.static.backend,
            critical_factor=crit,
        )
    except SecondOrderError as e:
        raise InputError(str(e)) from None
    out = f"{name}_2nd"
    so.result.name = out
    an.results.combinations[out] = so.result
    an.stresses[out] = von_mises(so.frame, so.result, an.stations, an.convention)
    lin = an.results[name].displacements[:, :3]
    u2 = so.result.displacements[:, :3]
    lmax = float(np.linalg.norm(lin, axis=1).max())
    umax = float(np.linalg.norm(u2, axis=1).max())
    s1 = float(np.nanmax(an.stresses[name].max)) if an.frame.n_elements else np.nan
    s2 = float(np.nanmax(an.stresses[out].max)) if an.frame.n_elements else np.nan
    note = (
        f"second order {out} ({what}; {geometric} geometric stiffness; alpha_cr "
        f"{so.critical_factor:.3g}; {so.iterations} iterations, last change "
        f"{so.changes[-1]:.1e}): max |u| {lmax:.4g} -> {umax:.4g} m (x{umax / lmax:.3f}), "
        f"max von Mises {s1:.4g} -> {s2:.4g} MPa (x{s2 / s1:.3f})"
        if lmax > 0 and s1 > 0
        else f"second order {out}: {so.iterations} iterations"
    )
    an.amplification[out] = umax / lmax if lmax > 0 else np.nan
    return out, so, note
