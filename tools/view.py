"""cw-view: the wall in 3-D in the browser (one self-contained HTML page)."""

from __future__ import annotations

from . import cli
from . import options as opt

app = cli.make_app("cw-view")

HELP = """Write one HTML page showing the model in 3-D (plotly; opens offline in any browser).

\b
members    coloured by von Mises stress under --case (default ULS when the model has
           stresses), else by section (member groups)
deformed   the displacement cases, with a slider for the magnification (x0 .. x1000)
buckling   every buckling mode (toggle in the legend)
supports   markers with the fixed DOFs; loads: nodal forces per load case, as cones
\b
Hover a member for its line id, section and stresses. Rotate with the mouse, zoom with
the wheel; click a legend entry to show or hide it."""


Output = opt.path("-o --output", "The page to write (.html).")
Case = opt.option("--case", "CASE", "Case the members are coloured by (default ULS).", str | None)


@cli.command(app, HELP)
def view(
    input: opt.Input = "-",
    output: Output = None,
    case: Case = None,
    allowable: opt.StressScaleTop = 400.0,
    name: opt.Title = None,
    from_: opt.From = None,
) -> None:
    from pathlib import Path

    from cellwall.formats.errors import InputError

    from .design.view_html import stress_case, write_html

    if not output or not output.lower().endswith((".html", ".htm")):
        raise InputError("give the page to write with -o NAME.html")
    model = cli.read_input(input, from_)
    if not len(model.lines):
        raise InputError("the model has no lines to show", input if input != "-" else "<stdin>")
    if case is not None and stress_case(model, case) is None:
        raise InputError(f"no stresses for case {case!r} in the model")
    title = name or model.meta.get("name") or (Path(input).stem if input != "-" else "model")
    size = write_html(model, output, title, case, allowable)
    cli.info(f"wrote {output} ({size / 1e6:.1f} MB)")


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
