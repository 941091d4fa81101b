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
    "VTK/ParaView (.vtu, .vtk), Oasys GSA text (.gwa), SAF (.saf.xlsx), IFC (.ifc) and "
    "the binary cellwall carrier (.cwz, for large walls). Units: m, kN, kNm, kN/m2; "
    "stresses MPa.\n\n"
    "A DXF drawn in a CAD program (no cellwall XDATA) is read as a drawing: coordinates "
    "scaled to metres by --units or its $INSUNITS, end points within the merge tolerance "
    "merged (default 1e-6 of the drawing's diagonal), lines split where another line ends "
    "on them, curves cut into chords (--chord), blocks exploded, POINTs on a layer "
    "TAG_<name> tagged <name>; what was read and ignored is listed (docs/formats.md)."
)


Merge = opt.option(
    "--merge",
    "TOL",
    "Merge nodes closer than TOL metres and drop duplicate lines/cells (thesis 7.1). Reading a "
    "DXF without ids always merges (default 1e-6 of the drawing's bounding-box diagonal).",
    float | None,
    opt.non_negative,
)


@cli.command(app, HELP)
def convert(
    input: opt.Input = "-",
    io: dict = opt.IO,
    merge: Merge = None,
    units: opt.Units = None,
    chord: opt.Chord = None,
) -> None:
    output, from_, to = io["output"], io["from_"], io["to"]
    options = dxf_options(input, from_, merge, units, chord)
    bar = cli.progress("conversion", 3)
    bar.phase(0, "reading")
    model = cli.read_input(input, from_, **options)
    for note in options.get("notes", []):
        cli.info(note)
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


def dxf_options(path: str, from_: str | None, merge, units, chord) -> dict:
    """The DXF reader's options; --units and --chord are refused for other inputs."""
    if cli_format(path, from_) != "dxf":
        if units is not None or chord is not None:
            from cellwall.formats.errors import InputError

            raise InputError("--units and --chord apply to DXF input only", path)
        return {}
    return {"tol": merge, "units": units, "chord": chord, "notes": []}


def cli_format(path: str, explicit: str | None) -> str:
    from cellwall.formats.io import format_of

    return format_of(path, explicit)


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
