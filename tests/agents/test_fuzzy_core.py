"""Tests of agents.fuzzy: membership functions, partitions, rule bases, Sugeno and Mamdani inference."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
import skfuzzy as skf
from skfuzzy import control as ctrl

from agents.fuzzy import (
    ClusterRuleBase,
    FuzzyVariable,
    Gaussian,
    GridRuleBase,
    LeftShoulder,
    ListRuleBase,
    MamdaniSystem,
    Polyline,
    RightShoulder,
    Rule,
    SugenoSystem,
    Trapezoidal,
    TrapezoidBank,
    Triangular,
    centroid,
    partition_segment,
    partition_segments,
    uniform_triangular,
)
from agents.fuzzy.plotting import plot_control_surface, plot_memberships

RNG_SEED = 1234


# ----------------------------------------------------------------------------- membership functions
def test_membership_values_match_skfuzzy_and_keep_shape() -> None:
    x = np.linspace(-3, 3, 603).reshape(3, 201)
    np.testing.assert_allclose(Triangular(-1, 0.5, 2)(x), skf.trimf(x.ravel(), [-1, 0.5, 2]).reshape(3, 201))
    np.testing.assert_allclose(
        Trapezoidal(-2, -1, 0, 2)(x), skf.trapmf(x.ravel(), [-2, -1, 0, 2]).reshape(3, 201), atol=1e-12
    )
    np.testing.assert_allclose(Gaussian(0.3, 0.7)(x), skf.gaussmf(x, 0.3, 0.7), atol=1e-15)
    assert Triangular(0, 1, 2)(np.float64(0.5)).shape == ()


def test_shoulders_saturate_outside() -> None:
    left, right = LeftShoulder(-1.0, 0.0), RightShoulder(0.0, 1.0)
    np.testing.assert_array_equal(left([-100.0, -1.0, -0.5, 0.0, 3.0]), [1.0, 1.0, 0.5, 0.0, 0.0])
    np.testing.assert_array_equal(right([-3.0, 0.0, 0.25, 1.0, 100.0]), [0.0, 0.0, 0.25, 1.0, 1.0])


@pytest.mark.parametrize(
    ("factory", "match"),
    [
        (lambda: Triangular(1.0, 0.0, 2.0), "a <= b <= c"),
        (lambda: Triangular(1.0, 1.0, 1.0), "degenerate"),
        (lambda: Trapezoidal(0.0, 2.0, 1.0, 3.0), "a <= b <= c <= d"),
        (lambda: LeftShoulder(1.0, 0.0), "a <= b"),
        (lambda: RightShoulder(0.0, 0.0), "degenerate"),
        (lambda: Gaussian(0.0, 0.0), "sigma"),
        (lambda: Triangular(0.0, float("nan"), 1.0), "finite"),
    ],
)
def test_bad_membership_parameters_raise(factory, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        factory()


def test_non_numeric_parameter_is_type_error() -> None:
    with pytest.raises(TypeError, match="real number"):
        Triangular("0", 1, 2)  # type: ignore[arg-type]


# ----------------------------------------------------------------------------- variables
def _mixed_variable() -> FuzzyVariable:
    return FuzzyVariable(
        "x",
        (-2.0, 2.0),
        {
            "L": LeftShoulder(-1.5, -0.5),
            "T": Triangular(-1.0, 0.0, 1.0),
            "V": Triangular(0.0, 0.0, 1.5),  # vertical edge: direct-evaluation path
            "G": Gaussian(0.5, 0.4),
            "Z": Trapezoidal(0.2, 0.8, 1.2, 1.9),
            "R": RightShoulder(1.0, 1.8),
        },
    )


def test_variable_memberships_equal_each_set() -> None:
    var = _mixed_variable()
    x = np.concatenate([np.linspace(-3, 3, 301), [-1.5, -0.5, 0.0, 0.2, 0.8, 1.2, 1.8, 1.9]])
    mu = var.memberships(x)
    assert mu.shape == (x.size, 6)
    for j, mf in enumerate(var.sets.values()):
        np.testing.assert_allclose(mu[:, j], mf(x), atol=1e-15)
    for xi in x:
        np.testing.assert_allclose(var.memberships_scalar(float(xi)), var.memberships(xi), atol=1e-15)


def test_uniform_triangular_is_a_ruspini_partition() -> None:
    var = uniform_triangular("e", [-1.0, -0.3, 0.0, 0.4, 1.0])
    assert var.names == ("NB", "NS", "ZE", "PS", "PB")
    x = np.linspace(-2, 2, 1001)
    np.testing.assert_allclose(var.memberships(x).sum(axis=-1), 1.0, atol=1e-12)
    np.testing.assert_array_equal(var.memberships(-5.0), [1, 0, 0, 0, 0])
    np.testing.assert_array_equal(var.peaks, [-1.0, -0.3, 0.0, 0.4, 1.0])
    assert var.universe == (-1.0, 1.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"universe": (1.0, 1.0)}, "empty or degenerate"),
        ({"universe": (2.0, 1.0)}, "empty or degenerate"),
        ({"universe": (0.0, float("inf"))}, "empty or degenerate"),
        ({"sets": {}}, "non-empty mapping"),
    ],
)
def test_bad_variable_raises(kwargs: dict, match: str) -> None:
    args = {"name": "x", "universe": (0.0, 1.0), "sets": {"A": Triangular(0, 0.5, 1)}} | kwargs
    with pytest.raises(ValueError, match=match):
        FuzzyVariable(**args)


def test_bad_partition_centres_and_unknown_set_name() -> None:
    with pytest.raises(ValueError, match="strictly increasing"):
        uniform_triangular("e", [0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match=">= 2 centres"):
        uniform_triangular("e", [0.0])
    with pytest.raises(ValueError, match=r"no fuzzy set 'PX'.*allowed: \['N', 'Z', 'P'\]"):
        uniform_triangular("e", [-1, 0, 1]).index("PX")


# ----------------------------------------------------------------------------- rule bases
def _grid(tnorm: str = "product") -> GridRuleBase:
    a = uniform_triangular("x1", np.linspace(-1, 1, 5))
    b = FuzzyVariable(
        "x2", (-2.0, 2.0), {"N": Gaussian(-1.0, 0.8), "Z": Gaussian(0.0, 0.6), "P": Gaussian(1.0, 0.8)}
    )
    return GridRuleBase([a, b], tnorm=tnorm)  # type: ignore[arg-type]


@pytest.mark.parametrize("tnorm", ["product", "min"])
def test_grid_firing_is_tnorm_of_memberships(tnorm: str) -> None:
    rb = _grid(tnorm)
    x = np.array([0.3, -0.4])
    mu1, mu2 = rb.memberships(x)
    combine = np.multiply.outer if tnorm == "product" else np.minimum.outer
    np.testing.assert_allclose(rb.firing_strengths(x), combine(mu1, mu2).ravel())
    assert rb.labels()[rb.rule_index({"x1": "PS", "x2": "N"})] == ("PS", "N")
    np.testing.assert_allclose(rb.activations(x).sum(), 1.0)


def test_inputs_are_clipped_to_the_universe() -> None:
    rb = _grid()
    np.testing.assert_allclose(rb.firing_strengths([5.0, -9.0]), rb.firing_strengths([1.0, -2.0]))


@pytest.mark.parametrize("bad", [np.zeros(3), np.zeros((4, 3)), np.zeros((2, 2, 2)), np.zeros(0)])
def test_wrong_input_shape_raises(bad: np.ndarray) -> None:
    fis = SugenoSystem(_grid(), np.zeros((5, 3)))
    with pytest.raises(ValueError, match=r"input shape .* expected \(2,\) or \(N, 2\)"):
        fis(bad)


def test_non_finite_input_raises() -> None:
    with pytest.raises(ValueError, match="finite"):
        SugenoSystem(_grid(), np.zeros((5, 3)))([np.nan, 0.0])


def test_list_rule_base_names_and_dont_care() -> None:
    e = uniform_triangular("e", [-1, 0, 1])
    de = uniform_triangular("de", [-1, 0, 1])
    rb = ListRuleBase([e, de], [{"e": "P", "de": "N"}, {"e": "Z"}], weights=[1.0, 0.5])
    mu_e, mu_de = rb.memberships([0.5, -0.25])
    np.testing.assert_allclose(rb.firing_strengths([0.5, -0.25]), [mu_e[2] * mu_de[0], 0.5 * mu_e[1]])
    with pytest.raises(ValueError, match=r"no fuzzy set 'PB'.*allowed: \['N', 'Z', 'P'\]"):
        ListRuleBase([e, de], [{"e": "PB"}])
    with pytest.raises(ValueError, match=r"unknown input 'x'.*allowed: \['e', 'de'\]"):
        ListRuleBase([e, de], [{"x": "P"}])


# ----------------------------------------------------------------------------- Sugeno inference
def test_sugeno_hand_computed() -> None:
    # x1 = 0.25 on {N: LS(0, 1), P: RS(0, 1)} -> (0.75, 0.25); x2 = 0.6 -> (0.4, 0.6).
    x1 = FuzzyVariable("x1", (0, 1), {"N": LeftShoulder(0, 1), "P": RightShoulder(0, 1)})
    x2 = FuzzyVariable("x2", (0, 1), {"N": LeftShoulder(0, 1), "P": RightShoulder(0, 1)})
    table = np.array([[1.0, 2.0], [3.0, 4.0]])
    # product: w = (0.30, 0.45, 0.10, 0.15), y = 0.3 + 0.9 + 0.3 + 0.6 = 2.1
    assert SugenoSystem(GridRuleBase([x1, x2]), table)([0.25, 0.6]) == pytest.approx(2.1, abs=1e-12)
    # min: w = (0.4, 0.6, 0.25, 0.25) -> (0.4 + 1.2 + 0.75 + 1.0) / 1.5
    fis_min = SugenoSystem(GridRuleBase([x1, x2], tnorm="min"), table)
    assert fis_min([0.25, 0.6]) == pytest.approx(3.35 / 1.5, abs=1e-12)
    # first order, y_r = p0 + p1 x1 + p2 x2 with rule outputs (1.65, 2, 0.1, 1.2) -> 0.495+0.9+0.01+0.18
    coeffs = np.array([[0.0, 0.6, 2.5], [2.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.0, 2.0]])
    fis1 = SugenoSystem(GridRuleBase([x1, x2]), coeffs, order=1)
    assert fis1([0.25, 0.6]) == pytest.approx(1.585, abs=1e-12)


@pytest.mark.parametrize("tnorm", ["product", "min"])
@pytest.mark.parametrize("n_out", [None, 3])
@pytest.mark.parametrize("kind", ["grid", "list", "order1"])
def test_batch_equals_loop_of_singles(tnorm: str, n_out: int | None, kind: str) -> None:
    rng = np.random.default_rng(RNG_SEED)
    grid = _grid(tnorm)
    out = () if n_out is None else (n_out,)
    if kind == "grid":
        fis = SugenoSystem(grid, rng.normal(size=(5, 3, *out)))
    elif kind == "list":
        antecedents = [{"x1": a, "x2": b} for a, b in grid.labels()[::2]] + [{"x2": "Z"}]
        rb = ListRuleBase(grid.inputs, antecedents, tnorm=tnorm)  # type: ignore[arg-type]
        fis = SugenoSystem(rb, rng.normal(size=(rb.n_rules, *out)))
    else:
        fis = SugenoSystem(grid, rng.normal(size=(15, *out, 3)), order=1)
    x = rng.uniform(-2.5, 2.5, size=(200, 2))
    batch = np.asarray(fis(x))
    loop = np.array([fis(xi) for xi in x])
    assert batch.shape == (200, *out)
    np.testing.assert_allclose(batch, loop, rtol=0, atol=1e-12)
    w = grid.firing_strengths(x) if kind != "list" else fis.rule_base.firing_strengths(x)
    if kind != "order1":
        np.testing.assert_allclose(
            batch,
            np.einsum("nr,r...->n...", w, fis.consequents) / w.sum(1).reshape(-1, *(1,) * len(out)),
            atol=1e-12,
        )


def test_consequents_update_in_place_and_replace() -> None:
    fis = SugenoSystem(_grid(), np.zeros((5, 3)))
    x = np.array([0.1, 0.2])
    fis.consequents[:] = 2.0
    assert fis(x) == pytest.approx(2.0)
    fis.consequents[fis.rule_base.rule_index({"x1": "ZE", "x2": "Z"})] += 1.0
    phi = fis.rule_base.activations(x)
    assert fis(x) == pytest.approx(2.0 + phi[7])
    fis.consequents = np.ones(15)
    assert fis(x) == pytest.approx(1.0)
    with pytest.raises(ValueError, match=r"consequents shape \(14,\) not allowed"):
        fis.consequents = np.ones(14)


def test_no_rule_firing_gives_empty_value() -> None:
    a = FuzzyVariable("a", (0.0, 3.0), {"A": Triangular(0, 0.5, 1), "B": Triangular(2, 2.5, 3)})
    fis = SugenoSystem(GridRuleBase([a]), [1.0, 2.0], empty_value=-7.0)
    assert fis([1.5]) == -7.0
    np.testing.assert_array_equal(fis([[1.5], [0.5]]), [-7.0, 1.0])


def test_sugeno_matches_simpful() -> None:
    simpful = pytest.importorskip("simpful")
    fs = simpful.FuzzySystem(show_banner=False, verbose=False, operators=["AND_PRODUCT"])
    ours_sets = {}
    for name in ("x1", "x2"):
        var = uniform_triangular(name, [-1.0, 0.0, 1.0])
        ours_sets[name] = var
        terms = [
            simpful.FuzzySet(function=simpful.Triangular_MF(-2.0, -1.0, 0.0), term="N"),
            simpful.FuzzySet(function=simpful.Triangular_MF(-1.0, 0.0, 1.0), term="Z"),
            simpful.FuzzySet(function=simpful.Triangular_MF(0.0, 1.0, 2.0), term="P"),
        ]
        fs.add_linguistic_variable(name, simpful.LinguisticVariable(terms, universe_of_discourse=[-1, 1]))
    table = np.arange(9.0).reshape(3, 3) ** 1.5
    rules = []
    for i, a in enumerate("NZP"):
        for j, b in enumerate("NZP"):
            fs.set_crisp_output_value(f"c{i}{j}", float(table[i, j]))
            rules.append(f"IF (x1 IS {a}) AND (x2 IS {b}) THEN (y IS c{i}{j})")
    fs.add_rules(rules, verbose=False)
    fis = SugenoSystem(GridRuleBase([ours_sets["x1"], ours_sets["x2"]]), table)
    for x in np.random.default_rng(RNG_SEED).uniform(-1, 1, size=(10, 2)):
        fs.set_variable("x1", float(x[0]), verbose=False)
        fs.set_variable("x2", float(x[1]), verbose=False)
        assert fis(x) == pytest.approx(fs.Sugeno_inference(["y"], verbose=False)["y"], abs=1e-9)


# ----------------------------------------------------------------------------- Mamdani inference
def test_centroid_matches_skfuzzy_defuzz() -> None:
    rng = np.random.default_rng(RNG_SEED)
    x = np.linspace(-3, 5, 97)
    mu = rng.uniform(0, 1, size=(4, 97)) * (rng.uniform(size=(4, 97)) > 0.3)
    ours = centroid(x, mu)
    for row, value in zip(mu, ours, strict=True):
        assert value == pytest.approx(skf.defuzz(x, row, "centroid"), abs=1e-12)
    assert np.isnan(centroid(x, np.zeros(97)))


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
@pytest.mark.parametrize("implication", ["min", "product"])
def test_mamdani_matches_skfuzzy_control(implication: str) -> None:
    ue, uy = np.linspace(-1, 1, 201), np.linspace(-2, 2, 401)
    centres_e, centres_y = [-1.0, -0.5, 0.0, 0.5, 1.0], [-2.0, -1.0, 0.0, 1.0, 2.0]
    e, de = uniform_triangular("e", centres_e), uniform_triangular("de", centres_e)
    y = FuzzyVariable(
        "y",
        (-2.0, 2.0),
        {
            n: Triangular(c - 1.0, c, c + 1.0)
            for n, c in zip(("NB", "NS", "ZE", "PS", "PB"), centres_y, strict=True)
        },
    )
    table = np.clip(np.add.outer(np.arange(5), np.arange(5)) - 2, 0, 4)  # 25 rules over 5 output sets
    mam = MamdaniSystem(
        GridRuleBase([e, de], tnorm="min"), y, table.ravel(), implication=implication, resolution=uy.size
    )

    sk_e, sk_de = ctrl.Antecedent(ue, "e"), ctrl.Antecedent(ue, "de")
    sk_y = ctrl.Consequent(uy, "y")  # defaults: max accumulation, centroid
    for var, sk in ((e, sk_e), (de, sk_de), (y, sk_y)):
        for name, mf in var.sets.items():
            sk[name] = mf(sk.universe)
    rules = [
        ctrl.Rule(sk_e[a] & sk_de[b], sk_y[y.names[table[i, j]]])
        for i, a in enumerate(e.names)
        for j, b in enumerate(de.names)
    ]
    sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))
    x = np.random.default_rng(RNG_SEED).uniform(-1, 1, size=(12, 2))
    ours = mam(x)
    for xi, value in zip(x, ours, strict=True):
        if implication == "min":  # skfuzzy.control clips (min implication), max accumulation
            sim.input["e"], sim.input["de"] = float(xi[0]), float(xi[1])
            sim.compute()
            reference, tol = sim.output["y"], uy[1] - uy[0]  # skfuzzy adds the clip crossings
        else:  # brute force: max over rules of w_r * mu_{set(r)}(y), then skfuzzy's centroid
            w = mam.rule_base.firing_strengths(xi)
            agg = (w[:, None] * y.memberships(uy).T[table.ravel()]).max(axis=0)
            reference, tol = skf.defuzz(uy, agg, "centroid"), 1e-9  # same samples: same numbers
        assert value == pytest.approx(reference, abs=tol)
    np.testing.assert_allclose(ours, [mam(xi) for xi in x], atol=1e-12)


def test_mamdani_rule_names_and_errors() -> None:
    e = uniform_triangular("e", [-1, 0, 1])
    y = uniform_triangular("y", [-1, 0, 1])
    mam = MamdaniSystem.from_rules([e], y, [Rule({"e": "N"}, "P"), Rule({"e": "P"}, "N")], resolution=2001)
    assert mam(np.array([-1.0])) == pytest.approx(2 / 3, abs=1e-3)  # RS(0, 1) has centroid 2/3 on [0, 1]
    assert np.isnan(mam(np.array([0.0])))  # only "Z" fires and no rule uses it
    with pytest.raises(ValueError, match=r"no fuzzy set 'PB'.*allowed"):
        MamdaniSystem.from_rules([e], y, [Rule({"e": "N"}, "PB")])
    with pytest.raises(ValueError, match="resolution"):
        MamdaniSystem(GridRuleBase([e]), y, ["N", "Z", "P"], resolution=1)


# ----------------------------------------------------------------------------- plotting
def test_plots_draw_headless() -> None:
    var = uniform_triangular("e", [-1, 0, 1])
    ax = plot_memberships(var, unit="rad")
    assert len(ax.lines) == 3 and ax.get_xlabel() == "e [rad]"
    fis = SugenoSystem(GridRuleBase([var, uniform_triangular("de", [-1, 0, 1])]), np.arange(9.0))
    ax3 = plot_control_surface(fis, (-1, 1), (-1, 1), n_grid=11, kind="contour")
    assert ax3.get_xlabel() == "x1"
    with pytest.raises(ValueError, match="kind"):
        plot_control_surface(fis, (-1, 1), (-1, 1), kind="bar")


# ----------------------------------------------------------------------------- polylines and segments
def test_polyline_is_linear_between_its_points_and_tabulates_exactly() -> None:
    mf = Polyline(((0.0, 0.0), (1.0, 0.7), (2.0, 1.0), (4.0, 0.0)))
    np.testing.assert_allclose(mf([-1.0, 0.5, 1.5, 3.0, 9.0]), [0.0, 0.35, 0.85, 0.5, 0.0], atol=1e-15)
    assert mf.peak == 2.0 and mf.breakpoints[1] == (1.0, 0.7)
    var = FuzzyVariable("x", (0.0, 4.0), {"A": mf, "B": Triangular(1.0, 2.0, 3.0)})
    x = np.linspace(-1.0, 5.0, 121)
    np.testing.assert_allclose(var.memberships(x), np.stack([mf(x), Triangular(1.0, 2.0, 3.0)(x)], -1), atol=1e-15)
    for pts, match in [(((0.0, 0.0),), ">= 2"), (((0.0, 0.0), (0.0, 1.0)), "increasing"),
                       (((0.0, 0.0), (1.0, 1.5)), r"\[0, 1\]"), (((0.0, 0.0), (1.0, float("nan"))), "finite")]:
        with pytest.raises(ValueError, match=match):
            Polyline(pts)


def test_partition_segment_scalar_and_array_agree() -> None:
    b = [-2.0, -0.5, 0.0, 1.0, 4.0]
    x = np.concatenate([np.linspace(-5.0, 6.0, 221), b, np.nextafter(b, 9.0), np.nextafter(b, -9.0)])
    k, t = partition_segments(b, x)
    assert [partition_segment(b, v) for v in x.tolist()] == list(zip(k.tolist(), t.tolist(), strict=True))
    assert partition_segment(b, -9.0) == (0, 0.0) and partition_segment(b, 9.0) == (3, 1.0)
    assert partition_segment(b, 0.5) == (2, 0.5)
    var = uniform_triangular("x", b)
    assert var.segment(0.25) == partition_segment(b, 0.25)
    mu = var.memberships(x)  # a triangular partition: sets k, k+1 with grades 1 − t, t
    np.testing.assert_allclose(mu[np.arange(x.size), k], 1.0 - t, atol=1e-15)
    np.testing.assert_allclose(mu[np.arange(x.size), k + 1], t, atol=1e-15)
    with pytest.raises(ValueError, match="piecewise linear"):
        FuzzyVariable("g", (-1.0, 1.0), {"G": Gaussian(0.0, 1.0)}).segment(0.0)


def test_normalised_memberships_of_values_are_memberships_over_their_sum() -> None:
    var = FuzzyVariable("x", (0.0, 4.0), {"A": Polyline(((0.0, 1.0), (1.0, 0.3), (4.0, 0.0))),
                                         "B": Triangular(0.0, 2.0, 4.0), "C": RightShoulder(1.0, 3.0)})
    values = [-1.0, 0.0, 0.3, 1.0, 2.5, 3.99, 4.0, 7.0]
    mu = var.memberships(np.array(values))
    np.testing.assert_allclose(var.normalised_memberships_of(values), mu / mu.sum(-1, keepdims=True), atol=1e-15)


# ----------------------------------------------------------------------------- trapezoid banks, cluster rules
def test_trapezoid_bank_is_the_array_form_of_the_trapezoidal_sets() -> None:
    x = np.concatenate([np.linspace(-4.0, 6.0, 2001), [-1.0, 0.0, 0.5, 1.0, 1.7, 2.0, 3.0, 1e300, -1e300]])
    sets = [Trapezoidal(-1, 0.5, 1, 3), LeftShoulder(0.0, 2.0), RightShoulder(1.0, 1.7), Triangular(0, 1, 2),
            Trapezoidal(0, 0, 1, 2), Trapezoidal(0, 1, 2, 2)]
    corners = [(-1, 0.5, 1, 3), (-np.inf, -np.inf, 0.0, 2.0), (1.0, 1.7, np.inf, np.inf), (0, 1, 1, 2),
               (0, 0, 1, 2), (0, 1, 2, 2)]
    mu = TrapezoidBank(corners)(x)
    assert mu.shape == (x.size, len(sets))
    for i, mf in enumerate(sets):  # bit for bit, vertical edges and shoulders included
        np.testing.assert_array_equal(mu[:, i], mf(x), err_msg=repr(mf))
    for bad in ([(0.0, 2.0, 1.0, 3.0)], [(0.0, 1.0, 2.0)], [(np.nan, 0.0, 1.0, 2.0)], [(0.0, 1.0, np.inf, 2.0)]):
        with pytest.raises(ValueError, match="TrapezoidBank"):
            TrapezoidBank(bad)


def test_cluster_rule_base_products_floor_and_activations() -> None:
    corners = np.array([[[-np.inf, -np.inf, 0.0, 1.0], [0.0, 1.0, 2.0, 3.0]],
                        [[0.0, 1.0, 2.0, 3.0], [2.0, 3.0, np.inf, np.inf]]])
    rb = ClusterRuleBase(corners)
    x = np.array([[0.5, 1.5], [1.5, 2.5], [9.0, -9.0]])
    np.testing.assert_allclose(rb.firing_strengths(x), [[0.5, 0.0], [0.0, 0.5], [0.0, 0.0]])
    act = rb.activations(x)
    np.testing.assert_allclose(act[:2], [[1.0, 0.0], [0.0, 1.0]])
    assert np.all(np.isnan(act[2]))  # no rule fires
    floored = ClusterRuleBase(corners, floor=1e-12).activations(x)
    np.testing.assert_allclose(floored.sum(axis=-1), 1.0)
    assert rb.n_rules == 2 and rb.n_inputs == 2
    with pytest.raises(ValueError, match="n_rules, n_inputs"):
        ClusterRuleBase(corners[0])
    with pytest.raises(ValueError, match="floor"):
        ClusterRuleBase(corners, floor=1.0)
