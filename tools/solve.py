"""cw-solve: 3D frame analysis of a wall model (statics, buckling, von Mises, criteria)."""

from __future__ import annotations

from typing import Annotated

import typer

from . import cli
from . import options as opt

app = cli.make_app("cw-solve")

HELP = """Analyse a loaded wall model: linear statics of every load case and combination,
linear buckling of chosen combinations, the simplified von Mises stress of thesis 7.6.1
at the RHS check points, and the criteria of thesis 7.5.

\b
Supports by tag (thesis 7.3, override with --support TAG=DOFS, DOFS = ux uy uz rx ry rz):
  bottom=111111 (foundation, fixed)   left/right=110000   top=110000 (roof: Fx Fy)
A model that already has a supports table keeps it unless --support is given.
Sections: each line's section (sections table, or a name like RHS600x20); lines with
section '-' take the default RHS --D x --B x --t. Members are oriented by the lines' vx vy
vz vectors (local y normal to the surface, written by cw-uvmap), else by the GSA rules.

Materials from the materials table (each section names one; without a table, steel
E = 210 GPa is assumed and said); end releases from the releases table.
Buckling uses the full geometric stiffness (axial force, moments, torsion: flexural,
lateral-torsional and torsional modes); --geometric axial uses the axial force only.
--second-order ULS runs a P-Delta analysis of that combination, written as ULS_2nd
beside the linear results; --imperfection 1:L/300 adds buckling mode 1 scaled to
span/300 (or 1:0.02 in m) as the equivalent imperfection of EN 1993-1-1 5.3.2(11).

Writes the results into the model (-o), and optionally a workbook (--report), a
ParaView file (--vtu) and a DXF with lines coloured by von Mises (--dxf).
Units: m, kN, kNm; stresses MPa. Exit status 1 with --strict when a criterion fails;
with --strict a near-mechanism or an implausibly large displacement is an error."""


Support = opt.option(
    "--support -s", "TAG=DOFS", "Support rule, e.g. top=ux,uy (repeatable).", list[str] | None
)
Timoshenko = opt.flag("--timoshenko", "Include shear deformation (Timoshenko beams).")
Case = opt.option(
    "--case",
    "CASE",
    "Case or combination for linear buckling (repeatable; 'none'; default ULS).",
    list[str] | None,
)
Modes = opt.count("--modes", "Number of buckling modes.")
Geometric = opt.choose(
    "--geometric",
    "full|axial",
    "Geometric stiffness for buckling and second order: 'full' (axial force, moments, "
    "torsion) or 'axial' (axial force only, as GSA).",
)
SecondOrder = opt.option(
    "--second-order",
    "CASE",
    "Case or combination for a second-order (P-Delta) analysis, written as CASE_2nd (repeatable).",
    list[str] | None,
)
Imperfection = opt.option(
    "--imperfection",
    "MODE:AMPLITUDE",
    "Equivalent imperfection for --second-order: the buckling mode scaled to AMPLITUDE m "
    "or L/N of the span, e.g. 1:L/300.",
    str | None,
)
Subdivide = opt.option(
    "--subdivide",
    "K",
    "Split every line into K elements for member buckling.",
    int,
    opt.at_least_one,
)
Stations = opt.count("--stations", "Stress stations along each line.")
Strict = opt.flag(
    "--strict",
    "Exit with status 1 if a criterion fails; near-mechanism and large-displacement "
    "warnings become errors.",
)


@cli.command(app, HELP)
def solve(
    input: opt.Input = "-",
    io: dict = opt.IO,
    support: Support = None,
    section: dict = opt.SECTION,
    timoshenko: Timoshenko = False,
    case: Case = None,
    modes: Modes = 6,
    geometric: Geometric = "full",
    second_order: SecondOrder = None,
    imperfection: Imperfection = None,
    subdivide: Subdivide = 1,
    stations: Stations = 5,
    convention: opt.Stress = "thin-walled",
    limits: dict = opt.CRITERIA,
    strict: Strict = False,
    report: opt.Report = None,
    vtu: opt.Vtu = None,
    dxf: opt.Dxf = None,
    backend: opt.Backend = "auto",
    xlsx: Annotated[str | None, typer.Option("--xlsx", hidden=True)] = None,
    buckling: Annotated[list[str] | None, typer.Option("--buckling", hidden=True)] = None,
) -> None:
    output, from_, to = io["output"], io["from_"], io["to"]
    import time

    import numpy as np

    from cellwall.formats.errors import InputError
    from cellwall.formats.sections import rhs

    from .design import analysis as A
    from .design import criteria as C
    from .design.report import criteria_text, summary_text
    from .design.validity import check_model

    report = report or xlsx  # --xlsx: the old spelling
    if report:
        from cellwall.formats.workbook import require_extension

        require_extension(report, 2, "the results workbook (--report)")
    case = (case or []) + (buckling or [])
    cli.check_outputs(cli.resolve_output(output), report, vtu, dxf)
    t0 = time.perf_counter()
    bar = cli.progress("analysis", 5)
    bar.phase(0, "reading the model")
    model = cli.read_input(input, from_)
    A.prepare_supports(model, support)
    for w in check_model(model, source=cli.source_name(input)):
        cli.warn(w)
    default = rhs(section["D"], section["t"], section["B"])
    model.meta["default_section"] = default.name
    bar.phase(1, "building the frame")
    an = A.build_frame(model, default, timoshenko=timoshenko)
    names = set(an.frame.load_cases) | set(an.frame.combinations)
    if not case:
        case = ["ULS"] if "ULS" in names else []
    case = [b for b in case if b.lower() != "none"]
    second = second_order or []
    if imperfection and not second:
        raise InputError("--imperfection needs --second-order CASE")
    if imperfection:
        case += [c for c in second if c not in case]  # the modes to scale
    bar.phase(2, "statics, stresses and buckling")
    A.solve(
        an,
        case,
        n_modes=modes,
        subdivide=subdivide,
        stations=stations,
        convention=convention,
        backend=backend,
        geometric=geometric,
        strict=strict,
    )
    from .design.stability import second_order_case

    span = limits["span"] or float(np.ptp(an.frame.nodes[:, 2]))
    bar.phase(3, "second order" if second else "criteria")
    for name in second:
        cli.info(second_order_case(an, name, imperfection, geometric, span)[2])
    for note in an.notes:
        cli.warn(note)
    criteria = C.thesis_criteria(**limits)
    criteria[1:1] = [C.VonMises(f"{n}_2nd", limits["allowable"]) for n in second]
    bar.phase(4, "criteria and results")
    crit = C.check(an, criteria)
    A.write_results(an, crit)
    cli.detail(
        f"{an.frame.n_nodes} nodes, {an.frame.n_elements} elements, {an.results.n_free} free "
        f"DOF, factorisation {an.results.backend}, {time.perf_counter() - t0:.2f} s"
    )
    bar.done()
    cli.info("summary:\n" + summary_text(model.tables["summary"]))
    cli.info("criteria (thesis 7.5):\n" + criteria_text(crit))
    write_extras(model, report, vtu, dxf, limits["allowable"])
    cli.write_output(model, output, to)
    if strict and (crit["pass"] == "no").any():
        raise typer.Exit(1)


def write_extras(model, report: str | None, vtu: str | None, dxf: str | None, allowable: float):
    """The results workbook, the ParaView file and the stress DXF, each if asked for."""
    from cellwall.formats.io import write_model

    from .design.report import write_stress_dxf

    for path, fmt in ((report, "xlsx"), (vtu, None)):
        if path:
            write_model(model, path, fmt)
            cli.info(f"wrote {path}")
    if dxf:
        drawn = write_stress_dxf(model, dxf, allowable=allowable)
        if drawn != "ULS":
            cli.warn(f"{dxf}: the model has no ULS stresses; drawn for {drawn}, its first case")
        cli.info(f"wrote {dxf}")


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
