"""cw-plot: PNG pictures of a model (pattern, stresses, deformed shape, buckling, groups)."""

from __future__ import annotations

from . import cli
from . import options as opt

app = cli.make_app("cw-plot")

HELP = """Draw one picture of a model as PNG (matplotlib).

\b
pattern   the unfolded pattern (lines, boundary tags, cell size field)
stress    the 3-D wall, lines coloured by von Mises stress under --case
deformed  undeformed and deformed shape magnified --scale times (thesis figures: x100)
buckling  buckling mode --mode of --case
groups    lines coloured by section (member groups)
segments  the fabrication segments of a surface file (cw-loft --segments)

The title names the model (--name, default the input file name) and the load case."""


Output = opt.option("-o --output", "PATH", "PNG file to write.", str)
Kind = opt.option("--kind", "KIND", "pattern, stress, deformed, buckling, groups, segments.", str)
Case = opt.option("--case", "CASE", "Load case or combination.", str)
Scale = opt.option("--scale", "F", "Displacement magnification (deformed).", float)
Mode = opt.option("--mode", "N", "Buckling mode number.", int)
Allowable = opt.option("--allowable", "MPA", "Top of the stress colour scale (MPa).", float)
Name = opt.option("--name", "NAME", "Model name for the title.", str | None)


@cli.command(app, HELP)
def plot(
    input: opt.Input = "-",
    output: Output = "",
    kind: Kind = "pattern",
    case: Case = "ULS",
    scale: Scale = 100.0,
    mode: Mode = 1,
    allowable: Allowable = 400.0,
    name: Name = None,
    from_: opt.From = None,
) -> None:
    from pathlib import Path

    from cellwall.formats.errors import InputError

    from .design import pictures as P

    if kind not in P.KINDS:
        raise InputError(f"--kind must be one of {', '.join(P.KINDS)}, got {kind!r}")
    if not output or not output.lower().endswith(".png"):
        raise InputError("give the picture file with -o NAME.png")
    model = cli.read_input(input, from_)
    title = name or (Path(input).stem if input != "-" else "model")
    need = {
        "stress": "stresses",
        "deformed": "displacements",
        "buckling": "modes",
        "segments": "segments",
    }
    table = need.get(kind)
    if table and table not in model.tables:
        raise InputError(
            f"--kind {kind} needs the {table} table, which the model lacks",
            input if input != "-" else "<stdin>",
        )
    if kind in ("stress", "deformed", "buckling"):
        cases = set(model.tables[table]["case"].astype(str).tolist())
        if case not in cases:
            raise InputError(f"no results for case {case!r} (have: {', '.join(sorted(cases))})")
    if kind == "pattern":
        P.pattern(model, output, title)
    elif kind == "stress":
        P.stress(model, output, title, case, allowable)
    elif kind == "deformed":
        P.deformed(model, output, title, case, scale)
    elif kind == "buckling":
        P.buckling(model, output, title, case, mode)
    elif kind == "groups":
        P.groups(model, output, title)
    else:
        P.segments(model, output, title)
    cli.info(f"wrote {output}")


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
