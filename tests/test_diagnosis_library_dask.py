"""The diagnosis library built on Dask (sweep.cluster.mapper, an embedded 2-worker LocalCluster)
holds the very feature vectors of the serial build: every record's seed is fixed by its place in
the library, not by where it ran. A tiny library (healthy and one pinion crack node, 3 records
each, 8 kHz) keeps it cheap; --workers out of range is refused in one line before any work."""
import numpy as np
import pytest

from gearfault.analysis import diagnosis_library as library
from gearfault.api import diagnose, library_mapper
from gearfault.engine.keys import StudyError
from gearfault.sweep import cluster

TINY = dict(draws=3, healthy_draws=3, selected=["healthy", "crack (pinion)"], crack_nodes=(0.3,))


def test_dask_build_is_the_serial_build(thesis):
    study = thesis.with_values(library.HEALTHY)
    calls = []
    serial = library.build(study, 8000.0, 0.1, 20.0, **TINY, mapper=lambda fn, tasks, progress: (
        calls.append(len(tasks)) or library.serial(fn, tasks, progress)))
    on_dask = library.build(study, 8000.0, 0.1, 20.0, **TINY, mapper=cluster.mapper(2))
    assert calls == [6] and [f.shape for f in on_dask["features"]] == [(1, 3, 12), (1, 3, 12)]
    assert all(np.array_equal(a, b) for a, b in zip(serial["features"], on_dask["features"]))
    assert on_dask["draws"] == serial["draws"] == 6 and on_dask["cpu_s"] > 0
    # and the records differ from one another (a mapper that repeated one task would not pass)
    assert len({tuple(row) for f in on_dask["features"] for row in f.reshape(-1, f.shape[-1])}) == 6


def test_workers_out_of_range_is_refused_before_any_work(thesis):
    with pytest.raises(StudyError, match=r"--workers = 0: must be an integer"):
        diagnose(thesis, "no-such-file.csv", 1000.0, 20.0, workers=0)
    assert library_mapper() is None
