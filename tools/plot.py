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

The title names the model (--name, default the input file name) and the load case.

--batch FILE draws several pictures in one run (one start of matplotlib): each line of
FILE (- for standard input) holds the arguments of one picture, as on this command line
('5_solved.txt --kind stress --case ULS -o stress.png'); blank and # lines are skipped."""


Output = opt.option("-o --output", "PATH", "PNG file to write.", str)
Kind = opt.option("--kind", "KIND", "pattern, stress, deformed, buckling, groups, segments.", str)
Case = opt.option("--case", "CASE", "Load case or combination.", str)
Scale = opt.option("--scale", "F", "Displacement magnification (deformed).", float, opt.finite)
Mode = opt.count("--mode", "Buckling mode number.")


@cli.command(app, HELP)
def plot(
    input: opt.Input = "-",
    output: Output = "",
    kind: Kind = "pattern",
    case: Case = "ULS",
    scale: Scale = 100.0,
    mode: Mode = 1,
    allowable: opt.StressScaleTop = 400.0,
    name: opt.Title = None,
    from_: opt.From = None,
    batch: opt.option(
        "--batch", "FILE", "Pictures to draw, one argument line each (- : stdin).", str | None
    ) = None,
) -> None:
    if batch is not None:
        if output:
            from cellwall.formats.errors import InputError

            raise InputError("give the pictures' files in the --batch lines, not with -o")
        _batch(batch)
        return
    draw(input, output, kind, case, scale, mode, allowable, name, from_)


def _batch(path: str) -> None:
    """Every picture of the argument lines in ``path``, each model read once."""
    import shlex
    import sys
    from pathlib import Path

    import typer

    from cellwall.formats.errors import InputError

    click = cli.click

    src = "<stdin>" if path == "-" else path
    try:
        text = sys.stdin.read() if path == "-" else Path(path).read_text(encoding="utf-8")
    except OSError as e:
        raise InputError(f"cannot read: {e.strerror or e}", src) from None
    command = typer.main.get_command(app)
    models: dict[tuple[str, str | None], object] = {}
    for k, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        try:
            args = shlex.split(line)
            with command.make_context("cw-plot", args) as ctx:
                p = ctx.params
            if p["batch"] is not None or p["input"] == "-":
                raise InputError("a --batch line names its model file and no --batch")
            key = (p["input"], p["from_"])
            if key not in models:
                models[key] = cli.read_input(p["input"], p["from_"])
            draw(
                p["input"],
                p["output"],
                p["kind"],
                p["case"],
                p["scale"],
                p["mode"],
                p["allowable"],
                p["name"],
                p["from_"],
                model=models[key],
            )
        except (ValueError, click.ClickException) as e:
            msg = e.format_message() if isinstance(e, click.ClickException) else str(e)
            raise InputError(msg, src, k) from None
        except InputError as e:  # a model's own errors name the model
            raise (e if e.source else e.located(src, k)) from None


def draw(input, output, kind, case, scale, mode, allowable, name, from_, model=None) -> None:
    """One picture ``kind`` of the model in ``input`` (or ``model``, read from it)."""
    from pathlib import Path

    from cellwall.formats.errors import InputError

    from .design import pictures as P

    if kind not in P.KINDS:
        raise InputError(f"--kind must be one of {', '.join(P.KINDS)}, got {kind!r}")
    if not output or not output.lower().endswith(".png"):
        raise InputError("give the picture file with -o NAME.png")
    if model is None:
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
