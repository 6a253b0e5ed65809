"""Arrays of any order, stride and real type; wrong arrays, keys and shapes refused with the
documented exceptions; analytic answers for geodesics, sampling and the evaluation."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import tisim

from conftest import family, icosphere


def test_geodesics_on_the_sphere_are_great_circles(sphere):
    v, f = sphere
    d = tisim.geodesic_distances(v, f, [0, 5])
    assert d.shape == (2, len(v))
    exact = np.arccos(np.clip(v @ v[[0, 5]].T, -1, 1)).T
    # The icosphere's chords cut the sphere short: within 1.5% of the great circle's length.
    np.testing.assert_allclose(d, exact, atol=0.015 * np.pi)
    assert d[0, 0] == 0.0
    dijkstra = tisim.geodesic_distances(v, f, [0], geodesic="dijkstra")
    # Edge paths are never shorter (to the single-precision stencils' rounding), and far
    # longer on average than the surface's paths.
    assert np.all(dijkstra[0] >= d[0] - 1e-6)
    assert np.abs(dijkstra[0] - exact[0]).mean() > 10 * np.abs(d[0] - exact[0]).mean()


def test_orders_strides_and_real_types_give_the_same_numbers(sphere):
    v, f = sphere
    reference = tisim.geodesic_distances(v, f, [3])
    wide = np.zeros((len(v), 6))
    wide[:, ::2] = v  # every other column: a non-contiguous view
    for vertices, faces in [
        (np.asfortranarray(v), np.asfortranarray(f)),
        (wide[:, ::2], f.astype(np.int32)),
        (v.tolist(), f.astype(np.uint16)),
    ]:
        np.testing.assert_array_equal(tisim.geodesic_distances(vertices, faces, [3]), reference)
    single = v.astype(np.float32)
    np.testing.assert_array_equal(
        tisim.geodesic_distances(single, f, [3]),
        tisim.geodesic_distances(single.astype(np.float64), f, [3]),
    )


def test_sampling_is_the_methods_sampling(sphere):
    v, f = sphere
    samples = tisim.farthest_point_samples(v, f, 50)
    assert samples[0] == 0 and len(set(samples.tolist())) == 50
    mesh_samples, triangles, d = tisim.sample_mesh(v, f, 50)
    np.testing.assert_array_equal(mesh_samples, samples)
    assert triangles.max() < 50 and d.shape == (50, 50)
    np.testing.assert_array_equal(d, d.T)
    assert np.all(np.diag(d) == 0)
    # One field per sample, symmetrised by the mean.
    fields = tisim.geodesic_distances(v, f, samples)[:, samples]
    np.testing.assert_allclose(d, (fields + fields.T) / 2, rtol=1e-12, atol=1e-15)
    # The paper's variant: the same samples and triangles, distances along the sample mesh,
    # an inscribed polyhedron whose paths are shorter than the surface's on the whole.
    same, same_triangles, on_mesh = tisim.sample_mesh(v, f, 50, distances_on="sample-mesh")
    np.testing.assert_array_equal(same, samples)
    np.testing.assert_array_equal(same_triangles, triangles)
    np.testing.assert_array_equal(on_mesh, on_mesh.T)
    assert on_mesh.sum() < d.sum()
    with pytest.raises(ValueError, match="distances_on"):
        tisim.sample_mesh(v, f, 50, distances_on="graph")


@pytest.mark.parametrize(
    "vertices, faces, error, words",
    [
        (np.zeros((4, 2)), [[0, 1, 2]], ValueError, "(n, 3)"),
        (np.zeros(12), [[0, 1, 2]], ValueError, "(n, 3)"),
        (np.eye(3), [[0.0, 1.0, 2.0]], TypeError, "integer"),
        (np.eye(3), [[0, 1, -1]], ValueError, "-1"),
        (np.eye(3), [[0, 1, 7]], tisim.MeshError, "7"),
        (np.array([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]]), [[0, 1, 2]], tisim.MeshError, "finite"),
        ("not an array", [[0, 1, 2]], TypeError, "vertices"),
    ],
)
def test_bad_arrays_are_refused(vertices, faces, error, words):
    with pytest.raises(error, match=None) as raised:
        tisim.geodesic_distances(vertices, faces, [0])
    assert words in str(raised.value)


def test_bad_arguments_name_what_is_wrong(sphere):
    v, f = sphere
    shape = tisim.Shape(v, f, name="sphere")
    other = tisim.Shape(v * [1.5, 1, 1], f, name="ellipsoid")
    with pytest.raises(ValueError, match="n_sample"):
        tisim.gmds(shape, other, n_sample=100)
    with pytest.raises(ValueError, match="n_probe"):
        tisim.gmds(shape, other, n_samples=100, n_probe=200)
    with pytest.raises(ValueError, match="norm"):
        tisim.gmds(shape, other, norm="two")
    with pytest.raises(ValueError, match="unknown method kind 'gmd'"):
        tisim.method_keys("gmd")
    with pytest.raises(ValueError, match="init"):
        tisim.joint_frontier(shape, other, init=["wks"])
    with pytest.raises(ValueError, match="scalar_lambda"):
        tisim.joint_frontier(shape, other, lambdas=[0.5, 2.0])
    with pytest.raises(ValueError, match="geodesic"):
        tisim.geodesic_distances(v, f, [0], geodesic="heat")
    with pytest.raises(ValueError, match="sources"):
        tisim.geodesic_distances(v, f, [len(v)])
    with pytest.raises(ValueError, match="n_samples"):
        tisim.farthest_point_samples(v, f, 0)
    with pytest.raises(ValueError, match="scale"):
        tisim.Shape(v, f, scale="unit-volume")
    with pytest.raises(TypeError, match="probe"):
        tisim.icp("sphere", other)
    with pytest.raises(tisim.MethodError, match="same mesh"):
        tisim.gmds(shape, shape)


def test_a_shape_of_two_components_is_refused_by_intrinsic_methods_and_seen_whole_by_icp(sphere):
    v, f = sphere
    two = tisim.Shape(np.r_[v, v + [3, 0, 0]], np.r_[f, f + len(v)], name="two spheres")
    one = tisim.Shape(v, f, name="sphere")
    assert two.n_components == 2
    with pytest.raises(tisim.MethodError, match="2 components") as raised:
        tisim.gmds(two, one, n_samples=100, n_probe=20)
    assert "two spheres" in str(raised.value) and "keep-largest" in str(raised.value)
    assert isinstance(raised.value, tisim.Error)
    largest = tisim.Shape(np.r_[v, v * 0.5 + [3, 0, 0]], np.r_[f, f + len(v)], components="keep-largest")
    assert largest.n_components == 1 and len(largest.vertices) == len(v)
    # The far sphere is seen: a probe of the near one alone fits the model to the spacing of
    # its 200 samples.
    assert tisim.icp(two, one, n_samples=200)["hausdorff"] > 1.0
    assert tisim.icp(one, tisim.Shape(v * 1.001, f), n_samples=200)["hausdorff"] < 0.3


def test_the_shape_keeps_the_runners_preprocessing(sphere):
    v, f = sphere
    s = tisim.Shape(v * 3.0, f, scale="unit-area")
    area = 0.5 * np.linalg.norm(
        np.cross(s.vertices[s.faces[:, 1]] - s.vertices[s.faces[:, 0]], s.vertices[s.faces[:, 2]] - s.vertices[s.faces[:, 0]]),
        axis=1,
    ).sum()
    assert area == pytest.approx(1.0, rel=1e-12)
    # A duplicate vertex is merged, as in a file.
    doubled = tisim.Shape(np.r_[v, v[:1]], np.r_[f, [[len(v), f[0, 1], f[0, 2]]]])
    assert len(doubled.vertices) == len(v)
    assert "merged" in doubled.repairs or "duplicate" in doubled.repairs


def test_evaluation_against_hand_counted_answers():
    d = np.array([[0, 1, 4, 5], [1, 0, 4, 3], [4, 4, 0, 2], [5, 3, 2, 0]], float)
    labels = ["a", "a", "b", "b"]
    curve = tisim.roc(d, labels)
    assert curve["eer"] == 0.0 and curve["auc"] == 1.0
    assert (curve["n_same"], curve["n_different"]) == (2, 4)
    swapped = tisim.roc(d, ["a", "b", "a", "b"])
    # Same-class distances {4, 3}, different {1, 5, 4, 2}: at 3, one of two same pairs is
    # rejected and two of four different ones accepted.
    assert swapped["eer"] == 0.5
    scores = tisim.retrieval_scores(d, labels)
    assert scores["nearest_neighbor"] == 1.0 and scores["n_queries"] == 4
    points = np.array([[0, 0], [3, 0], [0, 4], [3, 4.0]])
    euclidean = np.linalg.norm(points[:, None] - points[None], axis=2)
    x, eigenvalues, explained = tisim.classical_mds(euclidean, 2)
    np.testing.assert_allclose(np.linalg.norm(x[:, None] - x[None], axis=2), euclidean, atol=1e-9)
    assert explained == pytest.approx(1.0)
    with pytest.raises(ValueError, match="square"):
        tisim.roc(np.zeros((2, 3)), ["a", "b"])


def test_method_keys_are_the_configs_defaults():
    keys = tisim.method_keys("gmds")
    assert keys["n_samples"] == 1000 and keys["n_probe"] == 100
    assert tisim.method_keys("gmds", n_probe=50)["n_probe"] == 50
    joint = tisim.method_keys("joint", init=["icp"])
    assert joint["init"] == ["icp"] and 1.0 in joint["lambdas"]


def test_calls_release_the_gil(sphere):
    """While a call computes in another thread, this thread runs: it could not if the call
    held the GIL."""
    shapes = [tisim.Shape(v, f, name=n, scale="unit-area") for n, (v, f) in family(4).items()]
    ticks = 0
    done = threading.Event()

    def work():
        tisim.gmds(shapes[0], shapes[1], n_samples=300, n_probe=30)
        done.set()

    worker = threading.Thread(target=work)
    worker.start()
    while not done.is_set():
        ticks += 1
        done.wait(0.001)
    worker.join()
    assert ticks > 20


def test_shape_dna_takes_a_shape_or_its_arrays(sphere):
    v, f = sphere
    # The unit sphere's first nonzero Laplace-Beltrami eigenvalue is 2, three times; times the
    # area (4 pi) by default (normalize_area), 8 pi.
    dna = tisim.shape_dna(v, f, n_eigenvalues=3)
    np.testing.assert_allclose(dna, [8 * np.pi] * 3, rtol=0.01)
    unscaled = tisim.shape_dna(v, f, n_eigenvalues=3, normalize_area=False)
    np.testing.assert_allclose(unscaled, [2, 2, 2], rtol=0.01)
    np.testing.assert_array_equal(tisim.shape_dna((v, f), n_eigenvalues=3), dna)
    np.testing.assert_array_equal(tisim.shape_dna(tisim.Shape(v, f), n_eigenvalues=3), dna)


def test_every_native_function_has_a_stub_and_a_docstring():
    import ast
    from pathlib import Path

    stubs = ast.parse((Path(tisim.__file__).parent / "_tisim.pyi").read_text())
    stubbed = {n.name for n in stubs.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    native = {n for n in dir(tisim._tisim) if not n.startswith("_")}
    assert native == stubbed
    for name in native:
        assert getattr(tisim._tisim, name).__doc__, name
    assert set(tisim.__all__) >= native - {"native_seconds"}


def test_a_shape_of_bad_arrays_is_refused_not_a_panic():
    with pytest.raises(tisim.MeshError, match="references vertex 7"):
        tisim.Shape(np.eye(3), [[0, 1, 7]])
    with pytest.raises(tisim.MeshError, match="No such file"):
        tisim.Shape.read("/nonexistent/shape.off")


def test_a_shape_is_decimated_as_a_config_says_and_a_bad_target_names_the_key():
    v, f = icosphere(4)
    small = tisim.Shape(v, f, name="ball", decimate=500)
    assert len(small.vertices) == 500 and small.n_components == 1
    assert f"decimated from {len(v)} vertices" in small.repairs
    # Decimation keeps the sphere's shape: every vertex near the unit sphere.
    radii = np.linalg.norm(small.vertices, axis=1)
    assert np.all(np.abs(radii - 1) < 0.05), (radii.min(), radii.max())
    # Scaled after decimating: unit area is the decimated mesh's.
    scaled = tisim.Shape(v, f, decimate=500, scale="unit-area")
    assert scaled.scale_factor != 1.0
    for target in (3, len(v) + 1):
        with pytest.raises(tisim.Error, match=f"decimate = {target}") as raised:
            tisim.Shape(v, f, name="ball", decimate=target)
        assert "ball" in str(raised.value)
