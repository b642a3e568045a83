"""The design box: its training grid (first-kind Chebyshev points, log-spaced on scale axes) and its test points.

The Chebyshev points of the first kind on [0, 1] are ½(1 − cos((2j − 1)π/2m)), j = 1 … m (Trefethen, Approximation
Theory and Approximation Practice, 2013, ch. 2); they avoid the faces, so the box's corners are never training points
and can serve as test points.
"""

from __future__ import annotations

import numpy as np
import pytest

from components.ring.design_box import DesignBox
from components.ring.parametric_basis import compress, cyclic_order, harmonic_class
from components.rigid_body import rotation_about_z
from components.ring import FlexibleRing
from gearsym import ModelError


def test_design_box_chebyshev_grid_is_the_tensor_grid_of_first_kind_nodes():
    box = DesignBox({"a": (0.0, 2.0), "b": (10.0, 20.0)})
    grid = box.chebyshev_grid({"a": 3, "b": 2})
    assert len(grid) == 6
    a = sorted({p["a"] for p in grid})
    np.testing.assert_allclose(a, [1 - np.cos(np.pi / 6), 1.0, 1 + np.cos(np.pi / 6)], rtol=1e-14)
    assert all(0.0 < p["a"] < 2.0 and 10.0 < p["b"] < 20.0 for p in grid)


def test_design_box_log_axis_is_evenly_spaced_in_log_of_value_minus_origin():
    box = DesignBox({"gamma": (1.06, 1.30)}, logarithmic={"gamma": 1.0})
    values = np.array([p["gamma"] for p in box.chebyshev_grid(5)]) - 1.0
    middle = values[2]
    assert middle == pytest.approx(np.sqrt(0.06 * 0.30), rel=1e-12)  # the centre node is the geometric mean of h
    np.testing.assert_allclose(np.log(values) - np.log(0.06), (np.log(5.0)) * 0.5 * (1 - np.cos((2 * np.arange(1, 6) - 1) * np.pi / 10)), rtol=1e-12)


def test_design_box_test_points_are_the_corners_then_interior_points_never_on_the_grid():
    box = DesignBox({"a": (0.0, 1.0), "b": (0.0, 1.0), "c": (0.0, 1.0)})
    points = box.test_points(4)
    assert len(points) == 12
    assert {tuple(p.values()) for p in points[:8]} == {(x, y, z) for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)}
    grid = np.array([list(p.values()) for p in box.chebyshev_grid(4)])
    for p in points[8:]:
        assert box.contains(p)
        assert np.min(np.abs(grid - np.array(list(p.values()))).max(axis=1)) > 1e-6
    assert points == box.test_points(4)  # fixed seed: the same points every run


def test_design_box_refuses_empty_or_reversed_ranges_and_bad_log_origins():
    with pytest.raises(ModelError, match="at least one parameter range"):
        DesignBox({})
    with pytest.raises(ModelError, match=r"x = \[2, 1\] must be finite with lower < upper"):
        DesignBox({"x": (2.0, 1.0)})
    with pytest.raises(ModelError, match="must be a pair"):
        DesignBox({"x": 3.0})
    with pytest.raises(ModelError, match="log origin 1 of x must lie below its range"):
        DesignBox({"x": (0.5, 2.0)}, logarithmic={"x": 1.0})
    with pytest.raises(ModelError, match="an integer ≥ 1 for each of"):
        DesignBox({"x": (0.5, 2.0)}).chebyshev_grid({"y": 2})


def test_pod_truncation_bounds_the_residual_of_every_snapshot():
    """compress keeps the fewest POD vectors with every snapshot's residual ≤ tolerance, in the weighted norm."""
    rng = np.random.default_rng(3)
    weight = np.diag(rng.uniform(1.0, 4.0, 30))
    snapshots = rng.standard_normal((30, 4)) @ rng.standard_normal((4, 12)) + 1e-3 * rng.standard_normal((30, 12))
    snapshots /= np.sqrt(np.einsum("ij,ij->j", snapshots, weight @ snapshots))
    for tolerance in (0.3, 0.05, 1e-2, 1e-4):
        vectors = snapshots @ compress(snapshots.T @ weight @ snapshots, tolerance)
        np.testing.assert_allclose(vectors.T @ weight @ vectors, np.eye(vectors.shape[1]), atol=1e-7)
        residual = snapshots - vectors @ (vectors.T @ weight @ snapshots)
        norms = np.sqrt(np.einsum("ij,ij->j", residual, weight @ residual))
        assert norms.max() <= tolerance
        if vectors.shape[1] > 1:  # and one vector fewer would not do
            fewer = vectors[:, :-1]
            residual = snapshots - fewer @ (fewer.T @ weight @ snapshots)
            assert np.sqrt(np.einsum("ij,ij->j", residual, weight @ residual)).max() > tolerance
    assert compress(snapshots.T @ weight @ snapshots, 1e-4).shape[1] == 12  # the noise is above 1e-4
    small = 1e-3 * snapshots  # residuals already within the tolerance: nothing to add
    assert compress(small.T @ weight @ small, 1e-2).shape[1] == 0


def test_load_symmetry_and_harmonic_classes():
    """Five contact lines rotated by 2π/5 are cyclic of order 5; waves fall in classes k = min(n mod 5, 5 − n mod 5)."""
    ring = FlexibleRing("ring", inner_radius=1.0, face_width=0.3, axial_order=1, radial_order=1, max_wave=2)
    lines = [ring.contact_line(0.3 + 2 * np.pi * i / 5, radius=1.02, helix_angle=0.1) for i in (3, 0, 4, 1, 2)]
    assert cyclic_order(lines) == 5
    assert cyclic_order(lines[:4]) is None
    assert cyclic_order([lines[0], ring.contact_line(0.3 + np.pi, radius=1.03)]) is None
    assert [harmonic_class(n, 5) for n in range(11)] == [0, 1, 2, 2, 1, 0, 1, 2, 2, 1, 0]
    order = (3, 0, 4, 1, 2)
    normals = [rotation_about_z(2 * np.pi * i / 5) @ np.array([0.3, 0.9, 0.3162]) for i in order]
    assert cyclic_order(lines, normals) == 5
    assert cyclic_order(lines, normals[:4] + [np.array([0.3, 0.9, 0.3162])]) is None
