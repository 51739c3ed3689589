"""Batches that share the workers: the scheduler hands each out in one chunk per worker."""

import numpy as np

from aspect_dist.continuation.execution import Batch, concatenate
from aspect_dist.continuation.solve import TRACK, make_plan
from scheduler import open_executor


def test_a_batch_started_while_another_streams_goes_out_in_one_chunk_per_worker():
    _, plan = make_plan("cyclic5", start_system="total_degree")
    paths = np.tile(np.arange(120), 3)            # 120 paths, each three times: items enough to cut
    alone = Batch(TRACK, plan, {"paths": paths}, {"preset": "default"})
    first = Batch(TRACK, plan, {"paths": paths}, {"preset": "default"})
    second = Batch(TRACK, plan, {"paths": paths}, {"preset": "default"})
    with open_executor("processes", 2) as ex:
        reference = list(ex.run(alone))
        running = ex.run(first)
        next(running)                            # the first batch's tasks are being handed out
        shared = list(ex.run(second))
        list(running)
    assert alone.stats["tasks"] > 2 and second.stats["tasks"] == 2 and len(shared) == 2
    assert sorted(len(chunk) for chunk, _ in shared) == [180, 180]
    got, want = concatenate(shared, len(paths)), concatenate(reference, len(paths))
    for key, column in want.items():
        if isinstance(column, np.ndarray):
            assert np.array_equal(got[key], column, equal_nan=True), key
