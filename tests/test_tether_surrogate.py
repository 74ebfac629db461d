"""Tether surrogate: shipped weights vs fresh solver samples, envelope guard, training code."""

import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import approx_fprime

from auv_tether import EnvelopeWarning, TetherInputError, load_surrogate, solve
from auv_tether import train as training
from auv_tether.catenary import end_force_closed_form
from auv_tether.surrogate import SurrogateError

# Issue 5 target (the paper's network reached about 3.6 N).
TARGET_MAE = 1.0


@pytest.fixture(scope="module")
def model():
    return load_surrogate()


def test_shipped_model_is_the_paper_architecture_and_cable(model):
    assert model.weights.hidden == 10
    assert model.weights.w1.shape == (10, 3)
    cable = training.default_cable()
    for key, value in cable.items():
        assert model.cable[key] == pytest.approx(value)
    assert model.metrics["test_mae"] <= TARGET_MAE


def test_surrogate_matches_fresh_solver_samples(model):
    """Samples drawn with a seed the training never used, checked against ``solve``."""
    x, _ = training.make_dataset(30, seed=987654)
    cable = training.default_cable()
    truth = np.array([solve(np.zeros(3), p, cable["length"], cable["wet_weight"], cable["EA"],
                            points=2).force_on_vehicle for p in x])
    pred = model.network(x)
    err = np.abs(pred - truth)
    r = np.corrcoef(pred.ravel(), truth.ravel())[0, 1]
    print(f"fresh samples: MAE {err.mean():.3f} N, max {err.max():.3f} N, R {r:.6f}")
    assert err.mean() <= TARGET_MAE
    assert r > 0.999


def test_paper_point_and_working_volume(model):
    cable = training.default_cable()
    for end in ([10.0, 10.0, 50.0], [25.0, -15.0, 10.0], [3.0, 2.0, 1.0]):
        assert model.in_envelope(np.array(end))
        truth = solve([1.0, 2.0, 0.0], np.add(end, [1.0, 2.0, 0.0]), cable["length"],
                      cable["wet_weight"], cable["EA"]).force_on_vehicle
        got = model.force_on_vehicle([1.0, 2.0, 0.0], np.add(end, [1.0, 2.0, 0.0]))
        print(end, got.round(2), truth.round(2))
        assert np.linalg.norm(got - truth) < 0.05 * np.linalg.norm(truth) + 1.0


def test_outside_envelope_falls_back_or_clamps(model):
    far = np.array([40.0, 0.0, 30.0])  # horizontal radius beyond the envelope
    assert not model.in_envelope(far)
    cable = training.default_cable()
    exact = end_force_closed_form(far[None, :], cable["length"], cable["wet_weight"],
                                  cable["EA"])[0]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert_allclose(model.force_on_vehicle(np.zeros(3), far), exact)
    clamping = model.with_policy("clamp")
    with pytest.warns(EnvelopeWarning, match="outside the surrogate envelope"):
        clamped = clamping.force_on_vehicle(np.zeros(3), far)
    inside = model.envelope.clamp(far)
    assert model.in_envelope(inside)
    assert_allclose(clamped, model.network(inside))
    with pytest.raises(SurrogateError, match="outside"):
        model.with_policy("extrapolate")
    with pytest.raises(TetherInputError, match="finite"):
        model.force_on_vehicle(np.zeros(3), [np.nan, 0.0, 1.0])


def test_missing_weights_file_is_named(tmp_path):
    with pytest.raises(SurrogateError, match="nothing.npz"):
        load_surrogate(tmp_path / "nothing.npz")


@pytest.mark.parametrize("features", ["cylindrical", "cartesian"])
def test_analytic_jacobian_matches_finite_differences(features):
    rng = np.random.default_rng(1)
    x = rng.normal(size=(4, 3))
    n_out = 2 if features == "cylindrical" else 3
    y = rng.normal(size=(4, n_out))
    theta = rng.normal(size=3 * 4 + 4 + n_out * 4 + n_out)
    jac = training._jacobian(theta, x, y, 4)
    numeric = np.array([approx_fprime(theta, lambda t, i=i: training._residuals(t, x, y, 4)[i],
                                      1e-7) for i in range(y.size)])
    assert_allclose(jac, numeric, atol=1e-5)


def test_tiny_training_run_learns_and_round_trips(tmp_path):
    """A 60-sample, 4-neuron run: LM lowers the error; save/load keeps the outputs."""
    result = training.train(samples=60, seed=3, hidden=4, restarts=1, max_evaluations=60)
    x, y = training.make_dataset(60, seed=3)
    spread = np.abs(y - y.mean(axis=0)).mean()
    assert result.metrics["train_mse"] ** 0.5 < 0.5 * spread
    path = tmp_path / "tiny.npz"
    result.surrogate.save(path)
    loaded = load_surrogate(path)
    assert_allclose(loaded.network(x), result.surrogate.network(x), rtol=1e-12)
    assert loaded.metrics["samples"] == 60.0
    assert training.main(["--samples", "60", "--hidden", "3", "--restarts", "1",
                          "--max-evaluations", "30", "--output", str(tmp_path / "cli.npz")]) == 0
    assert load_surrogate(tmp_path / "cli.npz").weights.hidden == 3


def test_training_is_reproducible():
    a, _ = training.make_dataset(20, seed=11)
    b, _ = training.make_dataset(20, seed=11)
    assert_allclose(a, b)
    assert training.DEFAULT_ENVELOPE.contains(a).all()
    runs = [training.train(samples=50, seed=5, hidden=3, restarts=1, max_evaluations=30)
            for _ in range(2)]
    assert_allclose(runs[0].surrogate.network(a), runs[1].surrogate.network(a), rtol=1e-12)
