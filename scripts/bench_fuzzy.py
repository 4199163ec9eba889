"""Benchmark the fuzzy core against scikit-fuzzy and simpful: ``python scripts/bench_fuzzy.py``.

One 2-input, 25-rule, singleton-consequent system (5 triangular sets with shouldered ends per
input on [-1, 1], product t-norm, centre-average — the shape of the seed-004 adaptive fuzzy
systems) is evaluated on the same random inputs by

* ours, one input per call (``SugenoSystem(x)``, ``x.shape == (2,)``);
* scikit-fuzzy ``ControlSystemSimulation`` (cache off): output sets are rectangles of
  half-width 0.02 on a universe that places their edges 1e-9 apart, so clipping + max +
  centroid reproduces the singleton weighted average to ~1e-8;
* simpful (``AND_PRODUCT``, crisp Sugeno outputs);
* ours on a batch of 10 000 inputs in one call;

and the outputs are checked equal before any timing is printed. It also times
``LyapunovFuzzyPD.predict`` (seed 002) for one observation, closed and rule form.
Goals: ours ≥ 1000× faster than scikit-fuzzy single (≤ 10 µs), ≤ 0.3 µs per batched input.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.fuzzy import GridRuleBase, SugenoSystem, uniform_triangular
from agents.lyapunov_pd import LyapunovFuzzyPD
from fuzzy_envs.io import write_text_atomic

CENTRES = (-1.0, -0.5, 0.0, 0.5, 1.0)
HALF_WIDTH = 0.02  # half-width of the rectangles standing in for singletons in scikit-fuzzy


@dataclass(frozen=True)
class BenchOptions:
    """Command-line options."""

    n_single: int = 100
    """distinct random inputs evaluated one by one (scikit-fuzzy caches repeated inputs)"""
    batch: int = 10_000
    """inputs in the batched call"""
    repeats: int = 5
    """timing repeats; the best (least disturbed) is reported"""
    seed: int = 0
    """seed of the consequent table and of the inputs"""
    tol: float = 1e-6
    """largest allowed |ours − reference| over all checked outputs"""
    json: Path | None = None
    """optional path to write the numbers as JSON"""


def _best_per_call(fn: Callable[[], Any], n_calls: int, repeats: int) -> float:
    """Best-of-``repeats`` wall time of ``fn()`` divided by ``n_calls`` [s]."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best / n_calls


def build_ours(table: np.ndarray) -> SugenoSystem:
    x1, x2 = uniform_triangular("x1", CENTRES), uniform_triangular("x2", CENTRES)
    return SugenoSystem(GridRuleBase([x1, x2], tnorm="product"), table)


def build_skfuzzy(ours: SugenoSystem, table: np.ndarray) -> Any:
    from skfuzzy import control as ctrl

    names = ours.rule_base.inputs[0].names
    ants = []
    for var in ours.rule_base.inputs:
        ant = ctrl.Antecedent(np.linspace(-1.0, 1.0, 201), var.name)
        for name, mf in var.sets.items():
            ant[name] = mf(ant.universe)
        ants.append(ant)
    c = table.ravel()
    eps = 1e-9
    edges = np.concatenate([c - HALF_WIDTH - eps, c - HALF_WIDTH, c + HALF_WIDTH, c + HALF_WIDTH + eps])
    universe = np.unique(np.concatenate([edges, [c.min() - 0.1, c.max() + 0.1]]))
    out = ctrl.Consequent(universe, "y")
    for r, cr in enumerate(c):
        out[f"c{r}"] = (np.abs(universe - cr) <= HALF_WIDTH + eps / 2).astype(float)
    rules = [
        ctrl.Rule(ants[0][a] & ants[1][b], out[f"c{i * 5 + j}"], and_func=np.multiply)
        for i, a in enumerate(names)
        for j, b in enumerate(names)
    ]
    return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), cache=False)


def build_simpful(ours: SugenoSystem, table: np.ndarray) -> Any:
    import simpful as sf

    with contextlib.redirect_stdout(io.StringIO()):  # simpful prints its model type
        fs = sf.FuzzySystem(operators=["AND_PRODUCT"], show_banner=False, verbose=False)
    names = ours.rule_base.inputs[0].names
    ext = [CENTRES[0] - 0.5, *CENTRES, CENTRES[-1] + 0.5]  # shoulders = wider triangles inside [-1, 1]
    for var in ours.rule_base.inputs:
        terms = [sf.FuzzySet(function=sf.Triangular_MF(*ext[k : k + 3]), term=n) for k, n in enumerate(names)]
        fs.add_linguistic_variable(var.name, sf.LinguisticVariable(terms, universe_of_discourse=[-1, 1]))
    rules = []
    for i, a in enumerate(names):
        for j, b in enumerate(names):
            with contextlib.redirect_stdout(io.StringIO()):
                fs.set_crisp_output_value(f"c{i * 5 + j}", float(table[i, j]))
            rules.append(f"IF (x1 IS {a}) AND (x2 IS {b}) THEN (y IS c{i * 5 + j})")
    with contextlib.redirect_stdout(io.StringIO()):
        fs.add_rules(rules, verbose=False)
    return fs


def run(opts: BenchOptions) -> dict[str, Any]:
    rng = np.random.default_rng(opts.seed)
    table = rng.permutation(np.linspace(-1.2, 1.2, 25)).reshape(5, 5)  # distinct, 0.1 apart
    ours = build_ours(table)
    sk, spf = build_skfuzzy(ours, table), build_simpful(ours, table)
    xs = rng.uniform(-1.0, 1.0, size=(opts.n_single, 2))
    rows = list(xs)
    big = rng.uniform(-1.0, 1.0, size=(opts.batch, 2))

    def ours_single() -> list[float]:
        return [ours(x) for x in rows]  # type: ignore[misc]

    def sk_single() -> list[float]:
        out = []
        for x in rows:
            sk.input["x1"], sk.input["x2"] = x[0], x[1]
            sk.compute()
            out.append(sk.output["y"])
        return out

    def simpful_single() -> list[float]:
        out = []
        for x in rows:
            spf.set_variable("x1", float(x[0]), verbose=False)
            spf.set_variable("x2", float(x[1]), verbose=False)
            out.append(spf.Sugeno_inference(["y"], verbose=False)["y"])
        return out

    y_ours = np.array(ours_single())
    n, r = opts.n_single, opts.repeats
    t0 = time.perf_counter()
    y_sk = np.array(sk_single())  # one pass is both the check and the timing (~50 ms per input)
    t_sk = (time.perf_counter() - t0) / n
    t0 = time.perf_counter()
    y_spf = np.array(simpful_single())
    t_spf = (time.perf_counter() - t0) / n
    err = {
        "scikit-fuzzy": float(np.abs(y_sk - y_ours).max()),
        "simpful": float(np.abs(y_spf - y_ours).max()),
        "ours batch": float(np.abs(np.asarray(ours(xs)) - y_ours).max()),
    }
    loop_big = np.array([ours(x) for x in big[:1000]])
    err["ours batch"] = max(err["ours batch"], float(np.abs(np.asarray(ours(big))[:1000] - loop_big).max()))
    bad = {k: v for k, v in err.items() if not v <= opts.tol}
    if bad:
        raise SystemExit(f"outputs disagree beyond tol={opts.tol}: {bad}")

    t = {
        "ours single": _best_per_call(ours_single, n, r),
        "scikit-fuzzy": t_sk,
        "simpful": min(t_spf, _best_per_call(simpful_single, n, 1)),
        "ours batch": _best_per_call(lambda: ours(big), opts.batch, r),
    }
    layout = {"q": slice(0, 2), "qd": slice(2, 4), "q_ref": slice(4, 6), "qd_ref": slice(6, 8)}
    obs = rng.normal(size=(2000, 8)).astype(np.float32)
    obs_rows = list(obs)
    pd_t = {}
    for form in ("closed", "rules"):
        pd = LyapunovFuzzyPD(layout, form=form)  # type: ignore[arg-type]
        k = 2000 if form == "closed" else 200
        pd_t[f"LyapunovFuzzyPD.predict ({form}, single)"] = _best_per_call(
            lambda pd=pd, k=k: [pd.predict(o) for o in obs_rows[:k]], k, r
        )
        pd_t[f"LyapunovFuzzyPD.predict ({form}, batch of 2000, per obs)"] = _best_per_call(
            lambda pd=pd: pd.predict(obs), 2000, r
        )
    return {"seconds_per_eval": t, "max_abs_diff_vs_ours_single": err, "lyapunov_pd_seconds": pd_t}


def print_table(res: dict[str, Any]) -> None:
    t, err = res["seconds_per_eval"], res["max_abs_diff_vs_ours_single"]
    base = t["ours single"]
    print("2-input 25-rule singleton-consequent system (product, centre-average)")
    print(f"{'method':<26}{'µs / eval':>12}{'× ours single':>16}{'max |Δy| vs ours':>20}")
    for name, sec in t.items():
        diff = "—" if name == "ours single" else f"{err[name]:.2e}"
        print(f"{name:<26}{sec * 1e6:>12.3f}{sec / base:>16.4g}{diff:>20}")
    sk = t["scikit-fuzzy"]
    print(f"\nscikit-fuzzy / ours single = {sk / base:.0f}×  (goal ≥ 1000×; ours single goal ≤ 10 µs)")
    print(f"scikit-fuzzy / ours batch  = {sk / t['ours batch']:.0f}×  (ours batch goal ≤ 0.3 µs/eval)")
    print("\nseed-002 LyapunovFuzzyPD (2 joints)")
    for name, sec in res["lyapunov_pd_seconds"].items():
        print(f"  {name:<54}{sec * 1e6:>9.3f} µs")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    d = BenchOptions()
    p.add_argument("--n-single", type=int, default=d.n_single, help="distinct inputs timed one by one")
    p.add_argument("--batch", type=int, default=d.batch, help="batch size for ours")
    p.add_argument("--repeats", type=int, default=d.repeats, help="timing repeats (best reported)")
    p.add_argument("--seed", type=int, default=d.seed, help="random seed")
    p.add_argument("--json", type=Path, default=None, help="write numbers to this JSON file")
    a = p.parse_args(argv)
    opts = BenchOptions(a.n_single, a.batch, a.repeats, a.seed, d.tol, a.json)
    res = run(opts)
    print_table(res)
    if opts.json is not None:
        write_text_atomic(opts.json, json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
