"""Train an SB3 comparison agent (PPO, SAC, TD3; optionally residual) on a fuzzy_envs env id.

    python scripts/train.py --algo sac --env Planar2Track-v0 --env-kwargs control_dt:0.01 \
        --out models/sac_planar2 --seed 0
    python scripts/train.py --algo sac --env Planar2Track-v0 --residual-base LyapunovFuzzyPD \
        --env-kwargs control_dt:0.01 payload_kg:0.205 --out models/residual_sac_fuzzypd_planar2

Hyperparameters come from ``hyperparams/<algo>.yml`` (rl-baselines3-zoo format; ``--conf-file``
overrides), the same file the zoo reads with
``python -m rl_zoo3.train --algo sac --env Planar2Track-v0 --gym-packages fuzzy_envs
--conf-file hyperparams/sac.yml --env-kwargs control_dt:0.01``. ``--env-kwargs`` and
``--hyperparams`` take the zoo's ``key:value`` items (values read as Python literals).
The output folder gets the model folder (model.zip, vecnormalize.pkl, metadata.json,
command.txt), ``checkpoints/step_*`` (the last complete checkpoint), ``tb/`` (TensorBoard,
tracking metrics under ``tracking/``) and ``monitor/``. Bad input (unknown algo, env id,
base policy, a file without an entry for the env, unknown hyperparameters, an existing non-empty
output folder) exits with status 2 and a message, before anything is written.

The same as ``fuzzy-envs train``: the flags are parsed and the work is called in :mod:`fuzzybench.cli`.
"""

from __future__ import annotations

from fuzzybench.cli import run_command


def main(argv: list[str] | None = None) -> int:
    return run_command("train", argv)


if __name__ == "__main__":
    raise SystemExit(main())
