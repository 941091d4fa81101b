"""cw-convert: convert a model between carriers (native text, node/connectivity pair,
DXF, xlsx, VTU/VTK), optionally merging coincident nodes."""

from __future__ import annotations

from . import cli
from . import options as opt

app = cli.make_app("cw-convert")

HELP = (
    "Convert a cellwall model between carriers, by extension or --from/--to.\n\n"
    "Carriers: native text (.txt/.cw, streams through pipes), the thesis's node + "
    "connectivity pair (.nodes with .conn beside it), DXF (.dxf), Excel (.xlsx), "
    "VTK/ParaView (.vtu, .vtk). Units: m, kN, kNm, kN/m2; stresses MPa."
)


Merge = opt.option(
    "--merge",
    "TOL",
    "Merge nodes closer than TOL metres and drop duplicate lines/cells (thesis 7.1). Reading a "
    "DXF without ids always merges (default 1e-6 m).",
    float | None,
    opt.non_negative,
)


@cli.command(app, HELP)
def convert(
    input: opt.Input = "-",
    io: dict = opt.IO,
    merge: Merge = None,
) -> None:
    output, from_, to = io["output"], io["from_"], io["to"]
    options = {"tol": merge} if merge is not None and cli_format(input, from_) == "dxf" else {}
    bar = cli.progress("conversion", 3)
    bar.phase(0, "reading")
    model = cli.read_input(input, from_, **options)
    if merge is not None:
        from cellwall.formats.clean import merge_nodes

        bar.phase(1, "merging nodes")
        model, report = merge_nodes(model, merge)
        cli.info(str(report))
    bar.phase(2, "writing")
    target = cli.resolve_output(output)
    from cellwall.formats._convert import dropped

    lost = dropped(model, cli_format(target, to))
    if lost:
        cli.warn(f"{target} does not carry {'; '.join(lost)} (not written)")
    cli.write_output(model, target, to)
    bar.done()


def cli_format(path: str, explicit: str | None) -> str:
    from cellwall.formats.io import format_of

    return format_of(path, explicit)


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
