"""Training callbacks: tracking metrics to TensorBoard, and checkpoints that are never half-written."""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnvWrapper

#: TensorBoard names of the per-episode tracking metrics (units in the names).
TRACKING_SCALARS = (
    "tracking/rms_error_rad",
    "tracking/max_error_rad",
    "tracking/saturated_fraction",
    "tracking/episode_time_s",
)


class TrackingMetricsCallback(BaseCallback):
    """Log the tracking metrics of every finished training episode as TensorBoard scalars.

    From the ``info`` of each step (``error`` [rad], ``saturated``, ``t`` [s], as every tracking
    env publishes) it accumulates, per parallel env, Σe², max|e| and the saturated steps; when an
    episode ends it records (means over the episodes of a logging interval):
    ``tracking/rms_error_rad`` (RMS over joints and steps), ``tracking/max_error_rad``,
    ``tracking/saturated_fraction`` (steps with any input at its limit) and
    ``tracking/episode_time_s``. A custom-scalars layout grouping them is written once at start.
    Steps whose info lacks ``error`` (a terminated physics failure) are skipped.
    """

    def __init__(self, verbose: int = 0) -> None:
        super().__init__(verbose)
        self._sq: np.ndarray | None = None

    def _on_training_start(self) -> None:
        n = self.training_env.num_envs
        self._sq, self._max = np.zeros(n), np.zeros(n)
        self._sat, self._count, self._joints = np.zeros(n), np.zeros(n), np.ones(n)
        self._write_layout()

    def _write_layout(self) -> None:
        from stable_baselines3.common.logger import TensorBoardOutputFormat

        for fmt in self.logger.output_formats:
            if isinstance(fmt, TensorBoardOutputFormat):
                from torch.utils.tensorboard.summary import custom_scalars

                layout = {
                    "tracking": {name.split("/")[1]: ["Multiline", [name]] for name in TRACKING_SCALARS}
                }
                fmt.writer._get_file_writer().add_summary(custom_scalars(layout))
                fmt.writer.flush()

    def _on_step(self) -> bool:
        assert self._sq is not None
        infos: list[dict[str, Any]] = self.locals.get("infos", [])
        dones = np.asarray(self.locals.get("dones", np.zeros(len(infos), bool)), bool)
        for i, info in enumerate(infos):
            err = info.get("error")
            if err is not None:
                e = np.abs(np.asarray(err, float).ravel())
                self._sq[i] += float(e @ e)
                self._max[i] = max(self._max[i], float(e.max(initial=0.0)))
                self._sat[i] += float(np.any(info.get("saturated", False)))
                self._count[i] += 1
                self._joints[i] = max(1, e.size)
            if dones[i] and self._count[i] > 0:
                n = self._count[i]
                self.logger.record_mean(
                    "tracking/rms_error_rad", float(np.sqrt(self._sq[i] / (n * self._joints[i])))
                )
                self.logger.record_mean("tracking/max_error_rad", float(self._max[i]))
                self.logger.record_mean("tracking/saturated_fraction", float(self._sat[i] / n))
                self.logger.record_mean("tracking/episode_time_s", float(info.get("t", np.nan)))
            if dones[i]:
                self._sq[i] = self._max[i] = self._sat[i] = self._count[i] = 0.0
        return True

    def _on_training_end(self) -> None:
        self.logger.dump(self.num_timesteps)  # short runs end before the algorithm's log interval


def atomic_dir(final: Path, fill: Callable[[Path], None]) -> Path:
    """Create directory ``final`` atomically: ``fill`` writes into a temporary sibling, which is
    then renamed (a rename of a directory onto a name that does not exist is atomic on POSIX).
    An interruption leaves at most a ``.tmp-*`` sibling, never a partial ``final``."""
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=final.parent, prefix=f".tmp-{final.name}-"))
    try:
        fill(tmp)
        os.replace(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return final


def checkpoint_name(steps: int) -> str:
    """The folder name of the checkpoint after ``steps`` env steps (``step_`` + 9 digits, so names sort)."""
    return f"step_{int(steps):09d}"


class AtomicCheckpointCallback(BaseCallback):
    """Every ``save_freq`` calls (×n_envs steps) write a complete model folder
    ``<save_dir>/step_<N>`` via :func:`atomic_dir` (``save_fn(folder, steps)`` fills it), then
    delete older ones: an interrupt at any moment leaves the last complete checkpoint intact."""

    def __init__(
        self, save_freq: int, save_dir: Path, save_fn: Callable[[Path, int], None], verbose: int = 0
    ):
        super().__init__(verbose)
        if save_freq < 1:
            raise ValueError(f"save_freq must be >= 1 (calls), got {save_freq}")
        self.save_freq, self.save_dir, self.save_fn = save_freq, Path(save_dir), save_fn
        self.last: Path | None = None

    def _on_step(self) -> bool:
        if self.n_calls % self.save_freq == 0:
            self.save_now()
        return True

    def save_now(self) -> Path:
        steps = int(self.num_timesteps)
        final = self.save_dir / checkpoint_name(steps)
        if final.exists():
            return final
        atomic_dir(final, lambda tmp: self.save_fn(tmp, steps))
        for old in self.save_dir.glob("step_*"):
            if old != final:
                shutil.rmtree(old, ignore_errors=True)
        self.last = final
        if self.verbose:
            print(f"checkpoint: {final}")
        return final


class TimedVecEnv(VecEnvWrapper):
    """Accumulate the wall time [s] spent in the wrapped VecEnv's step and reset (``env_seconds``)
    and the env steps taken (``steps``): what the training profiles divide by ``model.learn``'s wall time."""

    def __init__(self, venv: Any) -> None:
        super().__init__(venv)
        self.env_seconds = 0.0
        self.steps = 0

    def reset(self) -> Any:
        t0 = time.perf_counter()
        obs = self.venv.reset()
        self.env_seconds += time.perf_counter() - t0
        return obs

    def step_async(self, actions: Any) -> None:
        t0 = time.perf_counter()
        self.venv.step_async(actions)
        self.env_seconds += time.perf_counter() - t0

    def step_wait(self) -> Any:
        t0 = time.perf_counter()
        out = self.venv.step_wait()
        self.env_seconds += time.perf_counter() - t0
        self.steps += self.num_envs
        return out


class HeldOutCurveCallback(BaseCallback):
    """A learning curve on held-out episodes: at the first rollout start (the model trained on every step so far)
    reaching each multiple of ``eval_freq`` env steps (all envs), and once at the start and at the end (the saved
    model), score the current deterministic policy with
    ``score(model) -> {name: value}`` (e.g. the mean RMS tracking error [rad] over fixed held-out seeds of
    one or more eval settings) and append ``steps, wall_s, <name>...`` to ``path`` (CSV, one row per
    evaluation, flushed each time).

    ``wall_s`` is the training wall time [s] so far, excluding the evaluations themselves, plus
    ``wall_offset_s`` (for a resumed training: the ``wall_s`` the continued run had reached, which its
    checkpoint records as :meth:`training_seconds`). A resumed run keeps the CSV's rows up to its step and scores
    that step only if no row has it. The seeds of ``score``
    are not the training env's (s + i for i < n_envs), so the curve measures generalisation within the
    training distribution and, for a setting outside it, to unseen references.
    """

    def __init__(
        self,
        score: Callable[[Any], dict[str, float]],
        eval_freq: int,
        path: Path,
        wall_offset_s: float = 0.0,
        verbose: int = 0,
    ) -> None:
        super().__init__(verbose)
        if eval_freq < 1:
            raise ValueError(f"eval_freq must be >= 1 env steps, got {eval_freq}")
        self.score, self.eval_freq, self.path = score, int(eval_freq), Path(path)
        self.wall_offset_s = float(wall_offset_s)
        self._next = 0
        self._eval_s = 0.0
        self._start = 0.0
        self.rows: list[dict[str, float]] = []

    def _on_training_start(self) -> None:
        self._start = time.perf_counter()
        self._next = int(self.num_timesteps)  # evaluate at the start (or at the resumed step)
        scored = False
        if self.path.is_file() and self.path.stat().st_size > 0:  # a resumed run: keep its rows up to now
            import pandas as pd

            old = pd.read_csv(self.path)
            # the row at the resumed step itself is kept: it scored the checkpointed model before its VecNormalize
            # statistics took in the resumed envs' reset observations (SB3 resets the envs when learn() starts)
            scored = bool((old["steps"] == self.num_timesteps).any())
            old = old[old["steps"] <= self.num_timesteps]
            self.rows = old.to_dict("records")
        if scored:
            self._advance()
        else:
            self._maybe_evaluate(force=True)

    def _advance(self) -> None:
        """The next evaluation at the next multiple of eval_freq: a run resumed off that grid stays on it."""
        self._next = (int(self.num_timesteps) // self.eval_freq + 1) * self.eval_freq

    def training_seconds(self) -> float:
        """The training wall time so far [s] as ``wall_s`` counts it: evaluations excluded, offset included."""
        return time.perf_counter() - self._start - self._eval_s + self.wall_offset_s

    def _maybe_evaluate(self, force: bool = False) -> None:
        if not force and self.num_timesteps < self._next:
            return
        t0 = time.perf_counter()
        wall = self.training_seconds()
        values = self.score(self.model)
        self._eval_s += time.perf_counter() - t0
        row = {"steps": float(self.num_timesteps), "wall_s": wall, **{k: float(v) for k, v in values.items()}}
        self.rows = [r for r in self.rows if r["steps"] != row["steps"]] + [row]
        self._write()
        if self.verbose:
            print("held-out:", ", ".join(f"{k}={v:.4g}" for k, v in row.items()), flush=True)
        self._advance()

    def _write(self) -> None:
        import pandas as pd

        from fuzzy_envs.io import atomic_path

        self.path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(self.path) as tmp:
            pd.DataFrame(self.rows).to_csv(tmp, index=False)

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        # between rollouts the model has been trained on every step counted so far (PPO updates after its
        # rollout, SAC/TD3 after each train_freq collection): a row at step N scores that model, and the last row
        # the saved one; scoring inside a rollout (_on_step) would score the policy before its latest update
        self._maybe_evaluate()

    def _on_training_end(self) -> None:
        if not self.rows or self.rows[-1]["steps"] != self.num_timesteps:
            self._maybe_evaluate(force=True)
