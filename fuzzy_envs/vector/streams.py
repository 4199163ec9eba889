"""Per-env random streams for the batched envs: every draw comes from env i's own generator, in the order
the single env draws, so env i of a vector env replays the single env's episodes bit for bit.

The single env draws its per-step noise (torque disturbance, sensor noise) as standard normals from its
``np_random`` inside ``step``; numpy's ``Generator.normal(0, σ, n)`` is ``σ·z`` of the same standard normals
that ``standard_normal`` gives, and consecutive calls consume the bit stream in order. :class:`NormalStreams`
therefore draws each env's normals in blocks (one generator call per env per block, not per step) and
hands them out in the single env's order. Before a reset redraws uniforms from that generator,
:meth:`NormalStreams.rewind` puts the generator exactly where the single env's would be — at the last normal
actually used — by restoring the state saved at the block's start and redrawing the used count.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


class NormalStreams:
    """Blocks of standard normals, one row per env, consumed in order.

    Args:
        rngs: the envs' generators (the list is shared with the env: a reseeded env's entry is replaced there).
        block: normals drawn per env per refill.
    """

    def __init__(self, rngs: list[np.random.Generator], block: int = 1024) -> None:
        self.rngs = rngs
        self.block = int(block)
        n = len(rngs)
        self._buf = np.zeros((n, self.block))
        self._pos = np.full(n, self.block, dtype=np.intp)  # exhausted: the first take draws a block
        self._start_state: list[Any] = [None] * n  # bit-generator states
        self._rows = np.arange(n)

    def restart(self, i: int) -> None:
        """Begin a fresh block for env ``i`` at its generator's current position."""
        rng = self.rngs[i]
        self._start_state[i] = rng.bit_generator.state
        self._buf[i] = rng.standard_normal(self.block)
        self._pos[i] = 0

    def rewind(self, i: int) -> None:
        """Put env ``i``'s generator just after the last normal used and drop the block's unused rest (the
        next :meth:`take` draws a new block from there). Call it before anything else draws from that
        generator (a reset), and before replacing the generator (a reseed)."""
        state = self._start_state[i]
        if state is not None:
            rng = self.rngs[i]
            rng.bit_generator.state = state
            used = int(self._pos[i])
            if used:
                rng.standard_normal(used)
        self._start_state[i] = None
        self._pos[i] = self.block

    def take(self, count: int, mask: NDArray[np.bool_] | None = None) -> Array:
        """The next ``count`` normals of every env (N, count); rows outside ``mask`` are zeros and their
        streams do not advance."""
        if count > self.block:
            raise ValueError(f"cannot take {count} normals at once from blocks of {self.block}")
        n = len(self.rngs)
        rows = self._rows if mask is None else self._rows[mask]
        if count == 0 or rows.size == 0:
            return np.zeros((n, count))
        short = rows[self._pos[rows] + count > self.block]
        for i in short.tolist():
            self.rewind(i)
            self.restart(i)
        pos = self._pos[rows]
        out = np.zeros((n, count))
        out[rows] = self._buf[rows[:, None], pos[:, None] + np.arange(count)]
        self._pos[rows] = pos + count
        return out
