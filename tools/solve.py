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
    io: dict = opt.IO,
    support: opt.option(
        "--support -s", "TAG=DOFS", "Support rule, e.g. top=ux,uy (repeatable).", list[str] | None
    ) = None,
    section: dict = opt.SECTION,
    timoshenko: opt.option(
        "--timoshenko", None, "Include shear deformation (Timoshenko beams).", bool
    ) = False,
    case: opt.option(
        "--case",
        "CASE",
        "Case or combination for linear buckling (repeatable; 'none'; default ULS).",
        list[str] | None,
    ) = None,
    modes: opt.option("--modes", "N", "Number of buckling modes.", int, opt.at_least_one) = 6,
    subdivide: opt.option(
        "--subdivide",
        "K",
        "Split every line into K elements for member buckling.",
        int,
        opt.at_least_one,
    ) = 1,
    stations: opt.option(
        "--stations", "N", "Stress stations along each line.", int, opt.at_least_one
    ) = 5,
    stress: opt.Stress = "thin-walled",
    limits: dict = opt.CRITERIA,
    strict: opt.option("--strict", None, "Exit with status 1 if a criterion fails.", bool) = False,
    report: opt.Report = None,
    vtu: opt.Vtu = None,
    dxf: opt.Dxf = None,
    backend: opt.Backend = "auto",
    xlsx: Annotated[str | None, typer.Option("--xlsx", hidden=True)] = None,
    buckling: Annotated[list[str] | None, typer.Option("--buckling", hidden=True)] = None,
) -> None:
    output, from_, to = io["output"], io["from_"], io["to"]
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
    default = rhs(section["D"], section["t"], section["B"])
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
    criteria = C.thesis_criteria(**limits)
    crit = C.check(an, criteria)
    A.write_results(an, crit)
    cli.detail(
        f"{an.frame.n_nodes} nodes, {an.frame.n_elements} elements, {an.results.n_free} free "
        f"DOF, factorisation {an.results.backend}, {time.perf_counter() - t0:.2f} s"
    )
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
        write_stress_dxf(model, dxf, allowable=allowable)
        cli.info(f"wrote {dxf}")


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
