"""The benchmark lattice built in OpenSeesPy and in PyNite (same model)."""

from __future__ import annotations

import time

import numpy as np

from cellwall.fe import Frame, local_axes


def _local_member_loads(fr: Frame, R: np.ndarray, name: str) -> np.ndarray:
    """Total uniform member load (m, 3) in local axes for load case ``name``."""
    c = fr.load_cases[name]
    m = fr.n_elements
    w = np.zeros((m, 3))
    if c.member_uniform is not None:
        mu = np.asarray(c.member_uniform, float)
        w += mu if c.member_local else np.einsum("eij,ej->ei", R, mu)
    if c.gravity is not None:
        p = fr.section_properties()
        wg = np.outer(p["A"] * fr.material.unit_weight, np.asarray(c.gravity, float))
        w += np.einsum("eij,ej->ei", R, wg)
    return w


#: OpenSees linear-equation systems tried by the benchmark (Mumps exists only in
#: builds with it; a system the build lacks is reported as unavailable; SuperLU
#: is left out: in openseespy 3.7.1.2 it ends the process with "free(): invalid size")
OPENSEES_SYSTEMS = ("SparseSYM", "UmfPack", "Mumps", "ProfileSPD")


def run_opensees(fr: Frame, system: str = "SparseSYM") -> dict:
    """Linear static analysis in OpenSeesPy with the linear-equation ``system``,
    all cases + combinations.

    Returns timings [s] and the displacements (n, 6) of every case/combination.
    """
    import openseespy.opensees as ops

    t0 = time.perf_counter()
    R = local_axes(fr.nodes, fr.elements, fr.orientation, fr.angle_deg, fr.vertical_tol_deg)
    p = fr.section_properties()
    E, G = fr.material.E, fr.material.shear_modulus
    ops.wipe()
    ops.model("basic", "-ndm", 3, "-ndf", 6)
    for a, x in enumerate(fr.nodes):
        ops.node(a + 1, *map(float, x))
    for a in np.flatnonzero(fr.fixed.any(axis=1)):
        ops.fix(int(a) + 1, *map(int, fr.fixed[a]))
    for e, (i, j) in enumerate(fr.elements):
        ops.geomTransf("Linear", e + 1, *map(float, R[e, 2]))
        ops.element(
            "elasticBeamColumn",
            e + 1,
            int(i) + 1,
            int(j) + 1,
            float(p["A"][e]),
            E,
            G,
            float(p["J"][e]),
            float(p["Iy"][e]),
            float(p["Iz"][e]),
            e + 1,
        )
    ops.timeSeries("Constant", 1)
    ops.system(system)
    ops.numberer("RCM")
    ops.constraints("Plain")
    ops.integrator("LoadControl", 1.0)
    ops.algorithm("Linear")
    ops.analysis("Static")
    t_build = time.perf_counter() - t0
    disp = {}
    t_analyze = t_extract = 0.0
    tags = np.arange(fr.n_nodes) + 1
    for k, name in enumerate(fr.load_cases, start=1):
        t1 = time.perf_counter()
        c = fr.load_cases[name]
        w = _local_member_loads(fr, R, name)
        ops.pattern("Plain", k, 1)
        if c.nodal is not None:
            for a in np.flatnonzero(np.any(c.nodal != 0, axis=1)):
                ops.load(int(a) + 1, *map(float, c.nodal[a]))
        for e in np.flatnonzero(np.any(w != 0, axis=1)):
            ops.eleLoad(
                "-ele",
                int(e) + 1,
                "-type",
                "-beamUniform",
                float(w[e, 1]),
                float(w[e, 2]),
                float(w[e, 0]),
            )
        ok = ops.analyze(1)
        if ok != 0:
            raise RuntimeError("OpenSees analysis failed")
        t2 = time.perf_counter()
        disp[name] = np.array([ops.nodeDisp(int(t)) for t in tags])
        ops.reactions()
        _ = [ops.nodeReaction(int(t)) for t in tags]
        _ = [ops.eleResponse(e + 1, "localForce") for e in range(fr.n_elements)]
        t3 = time.perf_counter()
        ops.remove("loadPattern", k)
        t_analyze += t2 - t1
        t_extract += t3 - t2
    for cname, fac in fr.combinations.items():
        disp[cname] = sum(f * disp[c] for c, f in fac.items())
    ops.wipe()
    return dict(
        build=t_build,
        analyze=t_analyze,
        extract=t_extract,
        total=t_build + t_analyze + t_extract,
        disp=disp,
    )


def run_pynite(fr: Frame) -> dict:
    """Linear static analysis in PyNite (sparse), all cases + combinations."""
    from Pynite import FEModel3D

    t0 = time.perf_counter()
    R = local_axes(fr.nodes, fr.elements, fr.orientation, fr.angle_deg, fr.vertical_tol_deg)
    p = fr.section_properties()
    mdl = FEModel3D()
    mdl.add_material("S", fr.material.E, fr.material.shear_modulus, 0.3, 1.0)
    s = fr.sections[0]
    mdl.add_section("S0", s.A, s.Iy, s.Iz, s.J)
    for a, x in enumerate(fr.nodes):
        mdl.add_node(f"N{a}", *map(float, x))
    for a in np.flatnonzero(fr.fixed.any(axis=1)):
        mdl.def_support(f"N{a}", *map(bool, fr.fixed[a]))
    for e, (i, j) in enumerate(fr.elements):
        mdl.add_member(f"M{e}", f"N{i}", f"N{j}", "S", "S0")
    del p
    for name, c in fr.load_cases.items():
        w = _local_member_loads(fr, R, name)
        wg = np.einsum("eji,ej->ei", R, w)  # back to global, per unit length
        if c.nodal is not None:
            for a in np.flatnonzero(np.any(c.nodal != 0, axis=1)):
                for d, lab in enumerate(("FX", "FY", "FZ", "MX", "MY", "MZ")):
                    if c.nodal[a, d]:
                        mdl.add_node_load(f"N{a}", lab, float(c.nodal[a, d]), case=name)
        for e in np.flatnonzero(np.any(wg != 0, axis=1)):
            for d, lab in enumerate(("FX", "FY", "FZ")):
                if wg[e, d]:
                    mdl.add_member_dist_load(
                        f"M{e}", lab, float(wg[e, d]), float(wg[e, d]), case=name
                    )
        mdl.add_load_combo(name, {name: 1.0})
    for cname, fac in fr.combinations.items():
        mdl.add_load_combo(cname, dict(fac))
    t1 = time.perf_counter()
    mdl.analyze_linear(check_stability=False)
    t2 = time.perf_counter()
    disp = {}
    for name in list(fr.load_cases) + list(fr.combinations):
        disp[name] = np.array(
            [
                [nd.DX[name], nd.DY[name], nd.DZ[name], nd.RX[name], nd.RY[name], nd.RZ[name]]
                for nd in (mdl.nodes[f"N{a}"] for a in range(fr.n_nodes))
            ]
        )
    t3 = time.perf_counter()
    return dict(build=t1 - t0, analyze=t2 - t1, extract=t3 - t2, total=t3 - t0, disp=disp)
