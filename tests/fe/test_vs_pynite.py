"""Random curved-surface lattices (nodal loads, global and local member
loads, self-weight, springs, end releases) solved by cellwall and by PyNite
(an independent open-source program, PyNiteFEA). Displacements and support
reactions must agree to 1e-8 relative (to the largest value).

PyNite's default local axes differ from GSA's, so each PyNite member gets
the rotation angle that makes its axes equal cellwall's (checked), which
allows unequal sections, local member loads and orientation options.
"""

import numpy as np
import pytest

from cellwall.fe import Frame, LoadCase, local_axes, rhs, solve_static

Pynite = pytest.importorskip("Pynite")

TOL = 1e-8
E = 210e6
G = E / 2.6


def lattice(rng, nu=7, nv=5, radius=12.0, height=8.0):
    """Triangulated grid on a cylinder-like surface with random jitter."""
    th = np.linspace(0.0, 1.4, nu)
    v = np.linspace(0.0, 1.0, nv)
    T, V = np.meshgrid(th, v, indexing="ij")
    r = radius * (1 + 0.15 * np.sin(2.5 * V))  # double curvature
    X = r * np.cos(T)
    Y = r * np.sin(T)
    Z = height * V
    nodes = np.c_[X.ravel(), Y.ravel(), Z.ravel()]
    nodes += rng.normal(scale=0.15, size=nodes.shape) * np.array([1, 1, 1])
    idx = np.arange(nu * nv).reshape(nu, nv)
    el = [
        np.c_[idx[:-1, :].ravel(), idx[1:, :].ravel()],
        np.c_[idx[:, :-1].ravel(), idx[:, 1:].ravel()],
    ]
    a, b = idx[:-1, :-1].ravel(), idx[1:, 1:].ravel()
    c, d = idx[1:, :-1].ravel(), idx[:-1, 1:].ravel()
    flip = rng.random(a.size) < 0.5
    el.append(np.where(flip[:, None], np.c_[a, b], np.c_[c, d]))
    el = np.vstack(el)
    swap = rng.random(len(el)) < 0.3  # random i/j order
    el[swap] = el[swap, ::-1]
    return nodes, el, idx


def random_model(seed: int, square: bool) -> Frame:
    rng = np.random.default_rng(seed)
    nodes, el, idx = lattice(rng)
    # add a truly vertical post at one corner (exercises the vertical rule)
    top = nodes[idx[0, -1]].copy()
    nodes = np.vstack([nodes, top + [0.0, 0.0, 3.0]])
    el = np.vstack([el, [idx[0, -1], len(nodes) - 1]])
    n, m = len(nodes), len(el)
    fixed = np.zeros((n, 6), bool)
    fixed[idx[:, 0]] = True  # foundation: all fixed
    fixed[idx[0, 1:], 0] = fixed[idx[0, 1:], 1] = True  # side edge: Fx, Fy
    fixed[idx[-1, 1:], 0] = fixed[idx[-1, 1:], 1] = True
    springs = np.zeros((n, 6))
    springs[idx[1:-1, -1], 1] = rng.uniform(500, 5000, nu := idx.shape[0] - 2)  # roof springs
    springs[idx[1:-1, -1], 0] = rng.uniform(500, 5000, nu)
    if square:
        secs = [rhs(0.3, 0.010), rhs(0.25, 0.012)]
    else:
        secs = [rhs(0.4, 0.012, 0.2), rhs(0.3, 0.01, 0.15)]
    es = rng.integers(0, 2, m)
    angle = rng.uniform(-90, 90, m) if not square else None
    ori = None
    if not square:
        ori = np.full((m, 3), np.nan)
        pick = rng.random(m) < 0.2
        ori[pick] = rng.normal(size=(pick.sum(), 3))
    rel = np.zeros((m, 12), bool)
    rr = rng.choice(m - 1, 4, replace=False)  # not the cantilever post
    rel[rr[:2], 10:12] = True  # moment hinges at the j-end of a few members
    rel[rr[2:], 4:6] = True
    cases = {}
    for name in ("L1", "L2"):
        P = np.zeros((n, 6))
        pick = rng.choice(n, 12, replace=False)
        P[pick] = rng.normal(scale=[10, 10, 10, 2, 2, 2], size=(12, 6))
        w = np.zeros((m, 3))
        wp = rng.choice(m, m // 3, replace=False)
        w[wp] = rng.normal(scale=3.0, size=(wp.size, 3))
        cases[name] = LoadCase(
            nodal=P,
            member_uniform=w,
            member_local=(name == "L2"),
            gravity=(0.0, 0.0, -1.0) if name == "L1" else None,
        )
    return Frame(
        nodes,
        el,
        secs,
        element_section=es,
        orientation=ori,
        angle_deg=angle,
        releases=rel,
        fixed=fixed,
        springs=springs,
        load_cases=cases,
        combinations={"ULS": {"L1": 1.35, "L2": 1.5}},
    )


def pynite_model(fr: Frame):
    from Pynite import FEModel3D

    R = local_axes(fr.nodes, fr.elements, fr.orientation, fr.angle_deg, fr.vertical_tol_deg)
    mdl = FEModel3D()
    # PyNite's self-weight is rho * A per length: give it the unit weight [kN/m3]
    mdl.add_material("S", E, G, 0.3, fr.material.unit_weight)
    for k, s in enumerate(fr.sections):
        mdl.add_section(f"S{k}", s.A, s.Iy, s.Iz, s.J)
    for a, x in enumerate(fr.nodes):
        mdl.add_node(f"N{a}", *x)
    names = "DX DY DZ RX RY RZ".split()
    for a in range(fr.n_nodes):
        if fr.fixed[a].any():
            mdl.def_support(f"N{a}", *[bool(b) for b in fr.fixed[a]])
        for d in range(6):
            if fr.springs is not None and fr.springs[a, d] and not fr.fixed[a, d]:
                mdl.def_support_spring(f"N{a}", names[d], float(fr.springs[a, d]))
    for e, (i, j) in enumerate(fr.elements):
        name = f"M{e}"
        mdl.add_member(name, f"N{i}", f"N{j}", "S", f"S{fr.element_section[e]}")
        mem = mdl.members[name]
        Rp = mem.T()[:3, :3]
        # rotation about x taking PyNite's y onto cellwall's y (right-hand)
        ang = np.degrees(np.arctan2(np.cross(Rp[1], R[e, 1]) @ R[e, 0], Rp[1] @ R[e, 1]))
        mem.rotation = float(ang)
        assert np.allclose(mem.T()[:3, :3], R[e], atol=1e-12)
        if fr.releases[e].any():
            mdl.def_releases(name, *[bool(b) for b in fr.releases[e]])
    for cname, c in fr.load_cases.items():
        for a in range(fr.n_nodes):
            for d in range(6):
                if c.nodal[a, d]:
                    mdl.add_node_load(
                        f"N{a}",
                        ["FX", "FY", "FZ", "MX", "MY", "MZ"][d],
                        float(c.nodal[a, d]),
                        case=cname,
                    )
        dirs = ["Fx", "Fy", "Fz"] if c.member_local else ["FX", "FY", "FZ"]
        for e in np.flatnonzero(np.any(c.member_uniform != 0, axis=1)):
            for d in range(3):
                w = float(c.member_uniform[e, d])
                if w:
                    mdl.add_member_dist_load(f"M{e}", dirs[d], w, w, case=cname)
        if c.gravity is not None:
            mdl.add_member_self_weight("FZ", float(c.gravity[2]), case=cname)
        mdl.add_load_combo(cname, {cname: 1.0})
    for cname, f in fr.combinations.items():
        mdl.add_load_combo(cname, dict(f))
    mdl.analyze_linear(check_stability=False)
    return mdl


def pynite_results(mdl, fr: Frame, combo: str):
    n = fr.n_nodes
    u = np.zeros((n, 6))
    r = np.zeros((n, 6))
    for a in range(n):
        nd = mdl.nodes[f"N{a}"]
        u[a] = [nd.DX[combo], nd.DY[combo], nd.DZ[combo], nd.RX[combo], nd.RY[combo], nd.RZ[combo]]
        r[a] = [
            nd.RxnFX[combo],
            nd.RxnFY[combo],
            nd.RxnFZ[combo],
            nd.RxnMX[combo],
            nd.RxnMY[combo],
            nd.RxnMZ[combo],
        ]
    return u, r


def rel_err(a, b):
    return np.abs(a - b).max() / np.abs(b).max()


@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("square", [True, False], ids=["equal-I", "unequal-I"])
def test_random_lattice_matches_pynite(seed, square):
    fr = random_model(seed, square)
    ours = solve_static(fr)
    mdl = pynite_model(fr)
    for combo in ("L1", "L2", "ULS"):
        u, r = pynite_results(mdl, fr, combo)
        mine = ours[combo]
        assert rel_err(mine.displacements, u) < TOL
        # reactions at fixed DOFs (spring forces are checked through displacements)
        fx = fr.fixed
        assert rel_err(mine.reactions[fx], r[fx]) < TOL
        assert mine.equilibrium()["relative_error"] < 1e-9
