"""cw-uvmap: map a model from the unfolded domain onto the 3D wall surface (thesis 6.4.3),
or back with --inverse; node ids, order and connectivity are kept unchanged."""

from __future__ import annotations

from . import cli
from . import options as opt

app = cli.make_app("cw-uvmap")

HELP = (
    "Map a 2D pattern model (x = u, the scaled length along the wall, y = v, the height; "
    "z = 0) onto the wall surface, as thesis 6.4.3: the horizontal cut at height v, the "
    "length along it u * L_scaled(v) / L_inner. Writes x y z, node normals nx ny nz "
    "(outer face), line orientation vectors vx vy vz (local y normal to the surface) and "
    "keeps u v as node columns. Node ids, order and connectivity are unchanged. "
    "Prints the length distortion (3D / 2D line length) on stderr. Units: m."
)


Surface = opt.option(
    "--surface",
    "FILE",
    "Surface file from cw-loft (default: the built-in SNHM surface, said on stderr).",
    str | None,
)
Method = opt.option(
    "--method",
    "thesis|exact",
    "thesis: the cut-length increment of 6.4.3; exact: unroll the ruled strips isometrically "
    "(domain = the development; see docs/surface.md).",
    str,
)
Inverse = opt.flag("--inverse", "Unfold a 3D model back to the domain.")


@cli.command(app, HELP)
def uvmap(
    input: opt.Input = "-",
    io: dict = opt.IO,
    surface: Surface = None,
    method: Method = "thesis",
    inverse: Inverse = False,
) -> None:
    output, from_, to = io["output"], io["from_"], io["to"]
    from cellwall.formats.errors import InputError

    if method not in ("thesis", "exact"):
        raise InputError(f"--method {method!r}: choose thesis or exact")
    target = cli.resolve_output(output)
    model = cli.read_input(input, from_)
    source = "<stdin>" if input == "-" else input
    from cellwall.tools.surface import load_surface
    from cellwall.tools.surface.mapping import map_model, unmap_model

    surf = load_surface(surface)
    if inverse:
        out, report = unmap_model(model, surf, method, source=source)
    else:
        out, report = map_model(model, surf, method, source)
    if surface is None:
        cli.info("no --surface: mapped onto the built-in SNHM surface")
    for line in report:
        cli.info(line)
    cli.write_output(out, target, to)


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
