"""How the scheduler cuts a batch into tasks (:class:`scheduler.Chunker`)."""

import numpy as np
import pytest

from scheduler.chunking import CHECKPOINT_CHUNKS, FIRST_SHARE, OVERHEAD_RATIO, Chunker


def _drain(chunker, seconds_per_item=1e-3, shared=False):
    chunks = []
    while (chunk := chunker.next(shared)) is not None:
        chunks.append(chunk)
        chunker.record(len(chunk), seconds_per_item * len(chunk))
    return chunks


@pytest.mark.parametrize("n, workers", [(1, 3), (7, 2), (924, 2), (924, 7), (5000, 64), (100_000, 512)])
def test_every_item_goes_out_once_in_the_order_given(n, workers):
    order = np.random.default_rng(n).permutation(n)
    chunks = _drain(Chunker(order, workers, 1e-3, min_items=32))
    assert np.array_equal(np.concatenate(chunks), order)


def test_first_chunks_are_small_then_chunks_shrink_as_the_batch_drains():
    sizes = [len(c) for c in _drain(Chunker(np.arange(10_000), 4, 0.0, min_items=8))]
    assert sizes[:4] == [-(-10_000 // (FIRST_SHARE * 4))] * 4
    assert max(sizes) > 2 * sizes[0]                      # the middle of the batch goes in larger chunks
    later = sizes[4:-1]
    assert all(a >= b for a, b in zip(later, later[1:]))  # then they shrink
    assert len(sizes) > 3 * 4                             # many more tasks than workers


def test_no_chunk_is_shorter_than_twenty_times_the_cost_of_a_task():
    per_item, task = 1e-4, 3e-3        # dask's cost of a task, items of 0.1 ms
    chunks = _drain(Chunker(np.arange(20_000), 2, task), per_item)
    floor = OVERHEAD_RATIO * task / per_item
    assert all(len(c) >= floor for c in chunks[2:-1])     # once the first chunks have measured the items


def test_the_kinds_bounds_are_kept():
    chunks = _drain(Chunker(np.arange(3000), 4, 0.0, min_items=50, max_items=120))
    assert all(50 <= len(c) <= 120 for c in chunks[:-1]) and len(chunks[-1]) <= 120


def test_a_batch_of_fewer_than_the_kinds_minimum_per_worker_goes_to_every_worker():
    assert [len(c) for c in _drain(Chunker(np.arange(21), 2, 0.2e-3, min_items=64))] == [10, 11]
    assert [len(c) for c in _drain(Chunker(np.arange(100), 2, 0.2e-3, min_items=64))] == [50, 50]
    assert [len(c) for c in _drain(Chunker(np.arange(300), 2, 0.2e-3, min_items=64))][0] == 64
    assert [len(c) for c in _drain(Chunker(np.arange(21), 1, 0.2e-3, min_items=64))] == [21]


def test_one_worker_takes_the_batch_in_one_task_or_in_checkpointed_pieces():
    assert [len(c) for c in _drain(Chunker(np.arange(924), 1, 1e-3))] == [924]
    assert len(_drain(Chunker(np.arange(924), 1, 1e-3, checkpointed=True))) == CHECKPOINT_CHUNKS


def test_a_batch_sharing_the_workers_goes_out_in_one_even_chunk_per_worker():
    def sizes(chunker):
        return [len(c) for c in _drain(chunker, shared=True)]

    assert sizes(Chunker(np.arange(1824), 2, 0.2e-3, min_items=64)) == [912, 912]
    assert sizes(Chunker(np.arange(1000), 3, 0.2e-3, min_items=64)) == [334, 334, 332]
    chunks = _drain(Chunker(np.arange(1000), 2, 0.2e-3, checkpointed=True), shared=True)
    assert len(chunks) == CHECKPOINT_CHUNKS and np.array_equal(np.concatenate(chunks), np.arange(1000))
    alone = _drain(Chunker(np.arange(1824), 2, 0.2e-3, min_items=64))
    assert len(alone) > 2 and len(alone[0]) == -(-1824 // (FIRST_SHARE * 2))
