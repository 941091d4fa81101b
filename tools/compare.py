"""cw-compare: one comparison row per solved model (CSV and markdown)."""

from __future__ import annotations

from typing import Annotated

import typer

from . import cli
from . import options as opt

app = cli.make_app("cw-compare")

HELP = """Collect solved models into one comparison table: one row per model with its
pattern and parameters (the effective values the commands recorded in the model's meta;
for older files, the command lines of its provenance), node and line counts, mean line
length, glass thickness, load totals L1..L5, max |U|, |Uz| and horizontal |Uh| =
sqrt(Ux^2 + Uy^2) under ULS (each the largest over the nodes, not necessarily at one
node), max von Mises, buckling factor and steel weight. Writes the table (-o: .csv,
.tsv, .md or .xlsx by the extension; CSV to stdout when piped) and optionally a markdown
table (--md).
Units: m, kN, MPa, t."""

TABLE_FORMATS = (".xlsx", ".csv", ".tsv", ".md")


Output = opt.path(
    "-o --output",
    "The table: .csv, .tsv, .md or .xlsx by the extension; - for CSV on stdout (the default "
    "when stdout is a pipe).",
)
Md = opt.path("--md", "Also write a markdown table here.")
Name = opt.option(
    "--name", "NAME", "Row names, one per model (default: file stems).", list[str] | None
)
Case = opt.option("--case", "CASE", "Combination the results columns report.", str)
Params = opt.path("--params", "A sweep's parameter CSV: its columns join the rows by variant name.")
Png = opt.path("--png", "Plot steel weight and max von Mises against --x (PNG).")
X = opt.option("--x", "COLUMN", "Column for the plot's horizontal axis.", str)
Series = opt.option("--series", "COLUMN", "Column that splits the plot into series.", str)


@cli.command(app, HELP)
def compare(
    models: Annotated[list[str], typer.Argument(metavar="MODEL...", help="Solved model files.")],
    output: Output = None,
    md: Md = None,
    name: Name = None,
    case: Case = "ULS",
    params: Params = None,
    png: Png = None,
    x: X = "grid.size",
    series: Series = "grid.rsc",
) -> None:
    from pathlib import Path

    from cellwall.formats.errors import InputError

    from .design.comparison import COLUMNS, join_params, plot_sweep, row, write_table

    if name and len(name) != len(models):
        raise InputError(f"--name given {len(name)} times for {len(models)} models")
    target = cli.resolve_output(output)
    for path, allowed in ((target, TABLE_FORMATS), (md, (".md",)), (png, (".png",))):
        if path and path != "-" and Path(path).suffix.lower() not in allowed:
            suffix = Path(path).suffix.lower() or "(no extension)"
            raise InputError(
                f"cannot write the comparison table as {suffix!r}: it can be written as "
                f"{', '.join(allowed)}",
                path,
            )
    cli.check_outputs(target, md, png)
    rows = []
    for k, path in enumerate(models):
        m = cli.read_input(path)
        rows.append(row(m, name[k] if name else Path(path).stem, case))
    fields = [c for c, _ in COLUMNS]
    if params:
        extra = join_params(rows, params)
        fields = fields[:1] + extra + fields[1:]
    write_table(rows, fields, target)
    if target != "-":
        cli.info(f"wrote {target} ({len(rows)} models)")
    if md:
        write_table(rows, fields, md)
        cli.info(f"wrote {md}")
    if png:
        plot_sweep(rows, png, x, series)
        cli.info(f"wrote {png}")


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
