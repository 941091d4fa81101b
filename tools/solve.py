"""cw-solve: 3D frame analysis of a wall model (statics, buckling, von Mises, criteria)."""

from __future__ import annotations

from typing import Annotated

import typer

from . import cli

app = cli.make_app("cw-solve")

HELP = """Analyse a loaded wall model: linear statics of every load case and combination,
linear buckling of chosen combinations, the simplified von Mises stress of thesis 7.6.1
at the RHS check points, and the criteria of thesis 7.5.

\b
Supports by tag (thesis 7.3, override with --support TAG=DOFS, DOFS = ux uy uz rx ry rz):
  bottom=111111 (foundation, fixed)   left/right=110000   top=110000 (roof: Fx Fy)
A model that already has a supports table keeps it unless --support is given.
Sections: each line's section (sections table, or a name like RHS600x20); lines with
section '-' take the default RHS --D x --t. Members are oriented by the lines' vx vy vz
vectors (local y normal to the surface, written by cw-uvmap), else by the GSA rules.

Writes the results into the model (-o), and optionally an xlsx workbook (--xlsx), a
ParaView file (--vtu) and a DXF with lines coloured by von Mises (--dxf).
Units: m, kN, kNm; stresses MPa. Exit status 1 with --strict when a criterion fails."""


@app.command(help=HELP)
@cli.guarded
def solve(
    input: cli.InputArg = "-",
    output: cli.OutputOpt = None,
    from_: cli.FromOpt = None,
    to: cli.ToOpt = None,
    support: Annotated[
        list[str] | None,
        typer.Option("--support", "-s", help="Support rule TAG=DOFS, e.g. top=ux,uy (repeatable)."),
    ] = None,
    D: Annotated[float, typer.Option("--D", help="Default RHS depth D (m).")] = 0.6,
    B: Annotated[
        float | None, typer.Option("--B", help="Default RHS width B (m); default D.")
    ] = None,
    t: Annotated[float, typer.Option("--t", help="Default RHS wall thickness t (m).")] = 0.02,
    timoshenko: Annotated[
        bool, typer.Option(help="Include shear deformation (Timoshenko beams).")
    ] = False,
    buckling: Annotated[
        list[str] | None,
        typer.Option(help="Case or combination for linear buckling (repeatable; 'none')."),
    ] = None,
    modes: Annotated[int, typer.Option(help="Number of buckling modes.")] = 6,
    subdivide: Annotated[
        int, typer.Option(help="Split every line into k elements for member buckling.")
    ] = 1,
    stations: Annotated[int, typer.Option(help="Stress stations along each line.")] = 5,
    stress: Annotated[
        str,
        typer.Option(
            help="Stress convention: 'thin-walled' (shear flow + Bredt torsion) or 'gsa' "
            "(V/As, torsion ignored, as GSA's simplified von Mises)."
        ),
    ] = "thin-walled",
    allowable: Annotated[
        float, typer.Option(help="Allowable von Mises stress under ULS (MPa).")
    ] = 400.0,
    deflection_ratio: Annotated[
        float, typer.Option(help="Deformation limit span / N under SLS.")
    ] = 200.0,
    span: Annotated[
        float | None, typer.Option(help="Span for the deformation limit (m); default wall height.")
    ] = None,
    buckling_min: Annotated[float, typer.Option(help="Minimum buckling factor.")] = 6.0,
    strict: Annotated[bool, typer.Option(help="Exit with status 1 if a criterion fails.")] = False,
    xlsx: Annotated[
        str | None, typer.Option(help="Also write the results workbook (.xlsx).")
    ] = None,
    vtu: Annotated[str | None, typer.Option(help="Also write a ParaView file (.vtu).")] = None,
    dxf: Annotated[
        str | None, typer.Option(help="Also write a DXF with lines coloured by von Mises.")
    ] = None,
    backend: Annotated[
        str, typer.Option(help="Factorisation: auto, superlu, cholmod, pardiso.")
    ] = "auto",
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    import time

    from cellwall.formats.errors import InputError

    from .design import analysis as A
    from .design.report import criteria_text, summary_text
    from cellwall.formats.sections import SectionSpec, rhs_name
    from .design.validity import check_model

    if stress not in ("thin-walled", "gsa"):
        raise InputError(f"--stress must be thin-walled or gsa, got {stress!r}")
    for name, v in (("--modes", modes), ("--subdivide", subdivide), ("--stations", stations)):
        if v < 1:
            raise InputError(f"{name} must be >= 1, got {v}")
    if xlsx:
        from cellwall.formats.workbook import require_extension

        require_extension(xlsx, 2, "the results workbook (--xlsx)")
    t0 = time.perf_counter()
    model = cli.read_input(input, from_)
    prepare_supports(model, support)
    for w in check_model(model):
        cli.warn(w)
    default = SectionSpec(name=rhs_name(D, t, B), D=D, B=B if B is not None else D, t=t)
    an = A.build_frame(model, default, timoshenko=timoshenko)
    names = set(an.frame.load_cases) | set(an.frame.combinations)
    if buckling is None:
        buckling = ["ULS"] if "ULS" in names else []
    buckling = [b for b in buckling if b.lower() != "none"]
    A.solve(
        an,
        buckling,
        n_modes=modes,
        subdivide=subdivide,
        stations=stations,
        convention="gsa" if stress == "gsa" else "thin_walled",
        backend=backend,
    )
    crit = A.check_criteria(
        an,
        A.Criteria(
            allowable=allowable,
            deflection_ratio=deflection_ratio,
            span=span,
            buckling_min=buckling_min,
        ),
    )
    A.write_results(an, crit)
    cli.detail(
        f"{an.frame.n_nodes} nodes, {an.frame.n_elements} elements, {an.results.n_free} free "
        f"DOF, factorisation {an.results.backend}, {time.perf_counter() - t0:.2f} s"
    )
    cli.info("summary:\n" + summary_text(model.tables["summary"]))
    cli.info("criteria (thesis 7.5):\n" + criteria_text(crit))
    write_extras(model, xlsx, vtu, dxf, allowable)
    cli.write_output(model, output, to)
    if strict and (crit["pass"] == "no").any():
        raise typer.Exit(1)


def prepare_supports(model, rules: list[str] | None) -> None:
    """Apply the tag rules (defaults of thesis 7.3) unless the model keeps its own."""
    from .design import analysis as A

    if not rules and "supports" in model.tables and len(model.tables["supports"]):
        return
    chosen = {k: v for k, v in A.DEFAULT_SUPPORTS.items() if k in set(model.tag_names())}
    for r in rules or []:
        tag, dofs = A.parse_support_rule(r)
        chosen[tag] = dofs
    table = A.supports_from_tags(model, chosen)
    if len(table) == 0:
        from cellwall.formats.errors import InputError

        raise InputError(
            "the model has no supports: no node carries the tags of the support rules "
            f"({', '.join(A.DEFAULT_SUPPORTS)}); tag the boundary or give --support TAG=DOFS"
        )
    model.tables["supports"] = table


def write_extras(model, xlsx: str | None, vtu: str | None, dxf: str | None, allowable: float):
    from cellwall.formats.io import write_model

    from .design.report import write_stress_dxf

    for path, fmt in ((xlsx, "xlsx"), (vtu, None)):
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
