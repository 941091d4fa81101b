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

Writes the results into the model (-o), and optionally a workbook (--report), a
ParaView file (--vtu) and a DXF with lines coloured by von Mises (--dxf).
Units: m, kN, kNm; stresses MPa. Exit status 1 with --strict when a criterion fails."""


@cli.command(app, HELP)
def solve(
    input: opt.Input = "-",
    output: opt.Output = None,
    from_: opt.From = None,
    to: opt.To = None,
    support: Annotated[
        list[str] | None,
        typer.Option(
            "--support", "-s", metavar="TAG=DOFS", help="Support rule, e.g. top=ux,uy (repeatable)."
        ),
    ] = None,
    D: opt.SectionD = 0.6,
    B: opt.SectionB = None,
    t: opt.SectionT = 0.02,
    timoshenko: Annotated[
        bool, typer.Option(help="Include shear deformation (Timoshenko beams).")
    ] = False,
    case: Annotated[
        list[str] | None,
        typer.Option(
            "--case",
            metavar="CASE",
            help="Case or combination for linear buckling (repeatable; 'none'; default ULS).",
        ),
    ] = None,
    modes: Annotated[
        int, typer.Option(metavar="N", callback=opt.at_least_one, help="Number of buckling modes.")
    ] = 6,
    subdivide: Annotated[
        int,
        typer.Option(
            metavar="K",
            callback=opt.at_least_one,
            help="Split every line into K elements for member buckling.",
        ),
    ] = 1,
    stations: Annotated[
        int,
        typer.Option(
            metavar="N", callback=opt.at_least_one, help="Stress stations along each line."
        ),
    ] = 5,
    stress: opt.Stress = "thin-walled",
    allowable: opt.Allowable = 400.0,
    deflection_ratio: opt.DeflectionRatio = 200.0,
    span: opt.Span = None,
    buckling_min: opt.BucklingMin = 6.0,
    strict: Annotated[bool, typer.Option(help="Exit with status 1 if a criterion fails.")] = False,
    report: opt.Report = None,
    vtu: opt.Vtu = None,
    dxf: opt.Dxf = None,
    backend: opt.Backend = "auto",
    xlsx: Annotated[str | None, typer.Option("--xlsx", hidden=True)] = None,
    buckling: Annotated[list[str] | None, typer.Option("--buckling", hidden=True)] = None,
) -> None:
    import time

    from cellwall.formats.sections import rhs

    from .design import analysis as A
    from .design import criteria as C
    from .design.report import criteria_text, summary_text
    from .design.validity import check_model

    report = report or xlsx  # --xlsx: the old spelling
    case = (case or []) + (buckling or [])
    cli.check_outputs(cli.resolve_output(output), report, vtu, dxf)
    t0 = time.perf_counter()
    model = cli.read_input(input, from_)
    A.prepare_supports(model, support)
    for w in check_model(model):
        cli.warn(w)
    default = rhs(D, t, B)
    model.meta["default_section"] = default.name
    an = A.build_frame(model, default, timoshenko=timoshenko)
    names = set(an.frame.load_cases) | set(an.frame.combinations)
    if not case:
        case = ["ULS"] if "ULS" in names else []
    case = [b for b in case if b.lower() != "none"]
    A.solve(
        an,
        case,
        n_modes=modes,
        subdivide=subdivide,
        stations=stations,
        convention="gsa" if stress == "gsa" else "thin_walled",
        backend=backend,
    )
    criteria = C.thesis_criteria(allowable, deflection_ratio, span, buckling_min)
    crit = C.check(an, criteria)
    A.write_results(an, crit)
    cli.detail(
        f"{an.frame.n_nodes} nodes, {an.frame.n_elements} elements, {an.results.n_free} free "
        f"DOF, factorisation {an.results.backend}, {time.perf_counter() - t0:.2f} s"
    )
    cli.info("summary:\n" + summary_text(model.tables["summary"]))
    cli.info("criteria (thesis 7.5):\n" + criteria_text(crit))
    write_extras(model, report, vtu, dxf, allowable)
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
        write_stress_dxf(model, dxf, allowable=allowable)
        cli.info(f"wrote {dxf}")


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
