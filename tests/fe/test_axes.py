"""GSA element axis rules (thesis 7.5; GSA manual, 'Beam element axes')."""

import numpy as np
import pytest

from cellwall.fe import GeometryError, local_axes

X, Y, Z = np.eye(3)


def axes(i, j, **kw):
    nodes = np.array([i, j], float)
    return local_axes(nodes, np.array([[0, 1]]), **kw)[0]


def test_horizontal_along_x():
    R = axes((0, 0, 0), (3, 0, 0))
    assert np.allclose(R, [X, Y, Z])


def test_horizontal_along_y():
    # z = +Z (vertical plane through the element), y = z x x = Z x Y = -X
    R = axes((0, 0, 0), (0, 2, 0))
    assert np.allclose(R, [Y, -X, Z])


def test_inclined_element_z_in_vertical_plane_pointing_up():
    R = axes((1, 1, 0), (4, 5, 2))
    x, y, z = R
    d = np.array([3, 4, 2]) / np.sqrt(29)
    assert np.allclose(x, d)
    assert z[2] > 0
    assert abs(y[2]) < 1e-15  # y horizontal
    assert abs(np.dot(np.cross(d, Z), z)) < 1e-15  # z in the vertical plane through x
    assert np.allclose(np.cross(x, y), z)


@pytest.mark.parametrize("up", [True, False])
def test_vertical_element_y_parallel_to_global_y(up):
    R = axes((0, 0, 0), (0, 0, 3) if up else (0, 0, -3))
    x, y, z = R
    assert np.allclose(y, Y)
    assert np.allclose(z, np.cross(x, y))
    assert np.allclose(z, -X if up else X)


def test_vertical_tolerance():
    nodes = np.array([[0, 0, 0], [1e-4, 0, 1.0]])
    el = np.array([[0, 1]])
    near = local_axes(nodes, el, vertical_tol_deg=0.01)[0]
    assert np.allclose(near[1], Y, atol=1e-3)  # treated as vertical
    strict = local_axes(nodes, el, vertical_tol_deg=1e-6)[0]
    assert strict[2, 2] > 0 and abs(strict[1, 2]) < 1e-12  # non-vertical rule


def test_orientation_vector_defines_xy_plane():
    R = axes((0, 0, 0), (3, 0, 0), orientation=np.array([[0.5, 0.0, 2.0]]))
    assert np.allclose(R, [X, Z, -Y])
    # overrides the vertical rule too
    R = axes((0, 0, 0), (0, 0, 3), orientation=np.array([[1.0, 0.0, 0.0]]))
    assert np.allclose(R, [Z, X, Y])


def test_orientation_angle_right_hand_about_x():
    R = axes((0, 0, 0), (3, 0, 0), angle_deg=np.array([90.0]))
    assert np.allclose(R, [X, Z, -Y])
    R = axes((0, 0, 0), (3, 0, 0), angle_deg=np.array([30.0]))
    c, s = np.cos(np.pi / 6), np.sin(np.pi / 6)
    assert np.allclose(R[1], c * Y + s * Z)


def test_vectorised_with_mixed_orientation_rows():
    nodes = np.array([[0, 0, 0], [3, 0, 0], [0, 0, 3]], float)
    el = np.array([[0, 1], [0, 2], [0, 1]])
    ori = np.array([[np.nan] * 3, [np.nan] * 3, [0, 0, 1.0]])
    R = local_axes(nodes, el, orientation=ori)
    assert np.allclose(R[0], [X, Y, Z])
    assert np.allclose(R[1, 1], Y)
    assert np.allclose(R[2], [X, Z, -Y])
    assert np.allclose(np.einsum("eij,ekj->eik", R, R), np.eye(3))


def test_parallel_orientation_names_element():
    nodes = np.array([[0, 0, 0], [3, 0, 0], [0, 0, 3]], float)
    el = np.array([[0, 1], [0, 2]])
    with pytest.raises(GeometryError, match=r"\[1\]"):
        local_axes(nodes, el, orientation=np.array([[np.nan] * 3, [0, 0, -5.0]]))


def test_zero_length_element():
    with pytest.raises(GeometryError, match="zero-length"):
        local_axes(np.zeros((2, 3)), np.array([[0, 1]]))
