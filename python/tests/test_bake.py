"""Distributed bakes: the reef split by fiber families over a 2-worker Dask LocalCluster, merged
back, against the single-process `anemone simulate` bit for bit. The shipped reef's canopy joins
all its fibers in one family (each one's shape shapes the water the others feel), so the split
runs on the reef with its canopy's shelter off."""

import filecmp
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import anemone

SOURCE = Path(os.environ.get("ANEMONE_SOURCE_DIR", Path(__file__).resolve().parents[2]))
CLI = os.environ.get("ANEMONE_CLI", str(SOURCE / "build/release/apps/anemone/anemone"))
SHIPPED_REEF = SOURCE / "scenes" / "reef.toml"


@pytest.fixture
def REEF(tmp_path):
    """The reef with no canopy shelter: families that meet only through the analytic field."""
    path = tmp_path / "reef-open-canopy.toml"
    path.write_text(SHIPPED_REEF.read_text() + '\n[canopy]\nshelter = "none"\n')
    return path

# Debian's tornado (under distributed) warns about its own API; nothing of ours.
pytestmark = pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning")


def test_a_canopy_makes_the_whole_reef_one_family():
    scene = anemone.load_scene(SHIPPED_REEF)
    assert set(scene.fiber_families) == {0}
    assert anemone.partition(scene, 4) == [list(range(scene.fiber_count))]


def test_partitions_keep_families_whole_and_balance_the_nodes(REEF):
    scene = anemone.load_scene(REEF)
    families = scene.fiber_families
    assert len(set(families)) < scene.fiber_count  # the reef's tentacles ride on their feet
    parts = anemone.partition(scene, 2)
    assert len(parts) == 2
    assert sorted(f for p in parts for f in p) == list(range(scene.fiber_count))
    owner = {f: k for k, p in enumerate(parts) for f in p}
    for fiber, family in enumerate(families):
        assert owner[fiber] == owner[int(family)]
    nodes = np.asarray(scene.fiber_node_counts)
    loads = [int(nodes[p].sum()) for p in parts]
    assert max(loads) < 1.1 * min(loads), loads
    # A selection that splits a family is refused, with the reason.
    foot = int(families[np.nonzero(families != np.arange(len(families)))[0][0]])
    tentacle = int(np.nonzero(families == foot)[0][1])
    with pytest.raises(ValueError, match="whole families"):
        scene.select_fibers([tentacle])


def test_a_bake_on_two_workers_equals_the_single_process_run(tmp_path, REEF):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        manifest = anemone.bake(REEF, tmp_path / "bake", duration=1.0, fps=10, partitions=2,
                                client=client)
        assert len(client.scheduler_info()["workers"]) == 2
    assert len(manifest["shards"]) == 2 and manifest["every"] == 2
    anemone.merge_bake(tmp_path / "bake", tmp_path / "merged.bin")
    subprocess.run([CLI, "simulate", str(REEF), "-n", "20", "--every", "2", "-o",
                    str(tmp_path / "single.bin")], check=True, capture_output=True)
    assert filecmp.cmp(tmp_path / "merged.bin", tmp_path / "single.bin", shallow=False)
    steps, times, positions = anemone.read_bake(tmp_path / "bake")
    single = anemone.read_simulation(tmp_path / "single.bin")
    assert list(steps) == list(range(0, 21, 2))
    assert np.array_equal(positions, single["positions"])
    assert np.abs(positions[-1] - positions[0]).max() > 1e-3  # the reef moved


def test_a_failed_partition_raises_and_leaves_no_manifest(tmp_path, REEF):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        with pytest.raises(OSError):
            # A folder where the shard should go: it cannot be written.
            (tmp_path / "bake").mkdir()
            (tmp_path / "bake" / "shard-0000.bin").mkdir()
            anemone.bake(REEF, tmp_path / "bake", duration=0.1, partitions=1, client=client)
    assert not (tmp_path / "bake" / "manifest.json").exists()
