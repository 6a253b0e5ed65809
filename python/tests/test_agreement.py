"""The bindings give the numbers of the runner: the same pairs through `tisim.run` and the
`tisim` command, read back with `read_results`, and the method functions one pair at a time."""

from __future__ import annotations

import itertools
import json
import subprocess

import numpy as np
import pytest

import tisim

from conftest import METHODS, tisim_binary


@pytest.fixture(scope="session")
def api_results(family_config, tmp_path_factory):
    out = tmp_path_factory.mktemp("api")
    return tisim.read_results(tisim.run(str(family_config), results=str(out)))


@pytest.fixture(scope="session")
def shapes(api_results, family_dir):
    return [tisim.Shape.read(family_dir / f"{name}.off", scale="unit-area") for name in api_results.names]


def test_run_from_python_matches_the_command(api_results, cli_results):
    cli = tisim.read_results(cli_results)
    assert cli.names == api_results.names
    assert cli.classes == api_results.classes == ["ellipsoid", "ellipsoid", "peanut", "peanut"]
    assert set(cli.distances) == set(METHODS) | {"shape-dna"}
    for name, matrix in cli.distances.items():
        np.testing.assert_array_equal(matrix, api_results.distances[name], err_msg=name)
    for name, matrix in cli.directed.items():
        np.testing.assert_array_equal(matrix, api_results.directed[name], err_msg=name)


def test_the_version_names_the_build_and_the_manifests_revision(api_results, cli_results):
    # 0.1.0+git.REVISION[.modified]: the revision of the code built, as the runner records it.
    version, _, local = tisim.__version__.partition("+git.")
    manifest = json.loads((api_results.folder / "manifest.json").read_text())
    assert version == manifest["tisim_version"]
    if manifest["git_revision"] == "unknown":
        assert local == ""
        return
    revision, _, modified = local.partition(".")
    assert revision == manifest["git_revision"]
    assert (modified == "modified") == manifest["git_modified"]
    # The command built from the same tree says the same.
    cli = json.loads((cli_results / "manifest.json").read_text())
    assert cli["git_revision"] == revision, "the tisim command compared against is a build of another revision: rebuild it"


def pairs(n):
    return [(i, j) for i, j in itertools.permutations(range(n), 2)]


def test_gmds_pairs_match_the_run(api_results, shapes):
    matrix = api_results.distances["gmds"]
    session = tisim.Session()
    for i, j in pairs(len(shapes)):
        r = tisim.gmds(shapes[i], shapes[j], session=session, **METHODS["gmds"])
        assert r["distance"] == matrix[i, j], (i, j)
        for side in ("forward", "backward"):
            e = r[side]
            assert e["points"].shape == (30, 3)
            assert e["triangles"].shape == (30,)
            np.testing.assert_allclose(e["barycentric"].sum(axis=1), 1.0, atol=1e-12)
        # The record read the other way round is turned round.
        back = tisim.gmds(shapes[j], shapes[i], session=session, **METHODS["gmds"])
        np.testing.assert_array_equal(back["forward"]["triangles"], r["backward"]["triangles"])


def test_icp_and_joint_pairs_match_the_run(api_results, shapes):
    icp = api_results.directed["icp"]
    joint = api_results.directed["joint"]
    session = tisim.Session()
    for i, j in pairs(len(shapes)):
        r = tisim.icp(shapes[i], shapes[j], session=session, **METHODS["icp"])
        assert r["value"] == icp[i, j], (i, j)
        rotation = r["rotation"]
        np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-9)
        assert np.linalg.det(rotation) == pytest.approx(1.0)
        f, back = (
            tisim.joint_frontier(a, b, session=session, icp=METHODS["icp"], **METHODS["joint"])
            for a, b in ((shapes[i], shapes[j]), (shapes[j], shapes[i]))
        )
        assert f["value"] == joint[i, j], (i, j)
        np.testing.assert_array_equal(f["lambda"], [0.1, 1.0, 10.0])
        assert f["z"].shape == (3, 30, 3)
        # The λ-norm at λ = 1 is the least d_int + d_ext over the frontier's points, in the
        # probe's units; the distance (normalize = "pair") divides by both diameters instead:
        # the probe's diameter over the model's (the other direction's scale) times it.
        lambda_norm = f["scalarizations"]["lambda-norm"]
        assert lambda_norm == pytest.approx(np.min(f["d_int"] + f["d_ext"]), rel=1e-12)
        assert f["value"] == pytest.approx(
            lambda_norm * np.sqrt(f["scale"] / back["scale"]), rel=1e-12
        )


def test_descriptor_distances_match_the_run(api_results, shapes):
    for i, j in itertools.combinations(range(len(shapes)), 2):
        assert tisim.shape_dna_distance(shapes[i], shapes[j], **METHODS["shape-dna"]) == api_results.distances["shape-dna"][i, j]
        assert tisim.d2(shapes[i], shapes[j], **METHODS["d2"]) == api_results.distances["d2"][i, j]
    dna = tisim.shape_dna(shapes[0], **METHODS["shape-dna"])
    assert dna.shape == (10,) and np.all(np.diff(dna) >= 0)


def test_roc_of_the_read_results_gives_the_summary(api_results):
    for name, matrix in api_results.distances.items():
        curve = tisim.roc(matrix, api_results.classes)
        assert round(100 * curve["eer"], 2) == api_results.summary[name]["eer_percent"], name
        assert round(curve["auc"], 4) == api_results.summary[name]["auc"], name


def test_a_session_on_the_runs_cache_reads_its_records(api_results, shapes):
    session = tisim.Session(cache=str(api_results.folder.parent / "cache"))
    r = tisim.gmds(shapes[0], shapes[1], session=session, **METHODS["gmds"])
    assert r["distance"] == api_results.distances["gmds"][0, 1]


def test_prepared_shapes_give_the_same_pairs(api_results, shapes):
    session = tisim.Session()
    for shape in shapes:
        session.prepare(shape, "gmds", **METHODS["gmds"])
    r = tisim.gmds(shapes[2], shapes[3], session=session, **METHODS["gmds"])
    assert r["distance"] == api_results.distances["gmds"][2, 3]


GENERATED = """
name = "generated"
seed = 1
[dataset]
kind = "generated"
n_poses = 2
grid_step = 0.09
[preprocess]
scale = "unit-area"
components = "keep-largest"  # this coarse grid leaves a speck beside one starfish
[[methods]]
kind = "shape-dna"
n_eigenvalues = 10
[[methods]]
kind = "icp"
n_samples = 200
[[methods]]
kind = "gmds"
n_samples = 150
n_probe = 30
[output]
formats = ["svg"]
"""


def test_a_generated_run_reads_back_as_the_command_wrote_it(tmp_path):
    """The runner's generated world (no files), run by the tisim command: `read_results` gives
    the matrices of its CSV files, and `tisim.run` the same matrices in this process."""
    binary = tisim_binary()
    if binary is None:
        pytest.skip("no tisim binary: build it with cargo build --release -p tisim, or set TISIM_BIN")
    config = tmp_path / "generated.toml"
    config.write_text(GENERATED)
    subprocess.run([str(binary), "run", str(config), "--results", str(tmp_path / "cli"), "--quiet"], check=True)
    cli = tisim.read_results(tmp_path / "cli/generated")
    assert len(cli.names) == 10 and len(set(cli.classes)) == 5
    assert cli.methods == ["shape-dna", "icp", "gmds"]
    for name, matrix in cli.distances.items():
        csv = np.genfromtxt(tmp_path / f"cli/generated/distances/{name}.csv", delimiter=",", skip_header=1)[:, 1:]
        np.testing.assert_array_equal(matrix, csv, err_msg=name)
    here = tisim.read_results(tisim.run(str(config), results=str(tmp_path / "api")))
    for name, matrix in cli.distances.items():
        np.testing.assert_array_equal(matrix, here.distances[name], err_msg=name)
