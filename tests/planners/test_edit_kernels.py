"""The edit kernels' move bits against the whole-grid rule of planners._graph.move_masks,
on random grids (inner and border cells, with and without corner cutting), and the
3 x 3 blocks of block_cells against a set of every block's cells."""

from __future__ import annotations

import numpy as np
import pytest

from planners._graph import move_masks
from planners._kernels.edits import block_cells, cell_mask


@pytest.mark.parametrize("corner_cutting", [False, True])
@pytest.mark.parametrize("seed", range(6))
def test_cell_mask_is_move_masks(seed: int, corner_cutting: bool) -> None:
    rng = np.random.default_rng(seed)
    h, w = int(rng.integers(1, 30)), int(rng.integers(1, 30))
    passable = rng.random((h, w)) < rng.uniform(0.3, 0.9)
    want = move_masks(passable, corner_cutting).ravel()
    flat = passable.ravel()
    got = [cell_mask(u, h, w, flat, corner_cutting) for u in range(h * w)]
    np.testing.assert_array_equal(np.array(got, np.uint8), want)


@pytest.mark.parametrize("seed", range(6))
def test_block_cells_are_every_blocks_cells_once(seed: int) -> None:
    rng = np.random.default_rng(50 + seed)
    h, w = int(rng.integers(1, 80)), int(rng.integers(1, 80))
    cells = rng.choice(h * w, size=min(h * w, int(rng.integers(1, 60))), replace=False)
    got = block_cells(cells.astype(np.int64), h, w).tolist()
    want = {rr * w + cc for u in cells.tolist() for rr in range(u // w - 1, u // w + 2)
            for cc in range(u % w - 1, u % w + 2) if 0 <= rr < h and 0 <= cc < w}
    assert len(got) == len(set(got))
    assert set(got) == want
