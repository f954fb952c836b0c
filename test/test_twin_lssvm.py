"""LS-SVM twin: dual solver, closed-form leave-one-out, LS-SVMlab preprocessing, tuning, sklearn API."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import linalg

from rail_core.errors import InputError
from rail_twin.kernels import kernel_factor, rbf, sq_distances
from rail_twin.lssvm import LSSVMRegressor, loo_mse, solve_dual
from rail_twin.standardise import Standardiser, fit_inputs, fit_outputs
from rail_twin.tuning import tune

FAST_TUNING = {"n_global": 16, "nm_maxfev": 40}


def _data(n=60, d=3, m=2, seed=0, noise=0.05):
    rng = np.random.default_rng(seed)
    X = rng.uniform(-2, 2, size=(n, d))
    Y = np.stack([np.sin(X[:, 0]) + 0.5 * X[:, 1] ** 2, np.cos(X.sum(1))][:m], axis=1)
    return X, Y + noise * rng.standard_normal(Y.shape)


def test_dual_solution_equals_direct_solve_of_bordered_system():
    X, Y = _data()
    K = rbf(X, X, 0.7)
    gamma = 13.0
    sol = solve_dual(K, Y, gamma)
    n = len(X)
    C = np.zeros((n + 1, n + 1))
    C[0, 1:] = C[1:, 0] = 1.0
    C[1:, 1:] = K + np.eye(n) / gamma
    for j in range(Y.shape[1]):
        direct = np.linalg.solve(C, np.concatenate([[0.0], Y[:, j]]))
        np.testing.assert_allclose(sol.b[j], direct[0], rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(sol.alpha[:, j], direct[1:], rtol=1e-9, atol=1e-11)
    # the dual constraint sum(alpha) = 0 holds for every output
    np.testing.assert_allclose(sol.alpha.sum(axis=0), 0.0, atol=1e-9)


def test_closed_form_loo_equals_brute_force_refits():
    X, Y = _data(n=40)
    K = rbf(X, X, 1.3)
    gamma = 50.0
    r = solve_dual(K, Y, gamma, loo=True).loo_residuals()
    for i in range(len(X)):
        keep = np.arange(len(X)) != i
        s = solve_dual(K[np.ix_(keep, keep)], Y[keep], gamma)
        pred = K[i, keep] @ s.alpha + s.b
        np.testing.assert_allclose(r[i], Y[i] - pred, rtol=1e-7, atol=1e-10)


def test_loo_diagonal_is_that_of_the_bordered_inverse():
    X, _ = _data(n=30)
    K = rbf(X, X, 0.5)
    gamma = 7.0
    n = len(X)
    C = np.zeros((n + 1, n + 1))
    C[0, 1:] = C[1:, 0] = 1.0
    C[1:, 1:] = K + np.eye(n) / gamma
    d = solve_dual(K, np.zeros(n), gamma, loo=True).c_inv_diag
    np.testing.assert_allclose(d, np.diag(linalg.inv(C))[1:], rtol=1e-9)


def test_kernel_conventions():
    A = np.array([[0.0, 0.0]])
    B = np.array([[1.0, 1.0]])    # |a - b|^2 = 2
    assert rbf(A, B, 4.0, "lssvmlab-1.8")[0, 0] == pytest.approx(np.exp(-2.0 / 8.0))
    assert rbf(A, B, 4.0, "sig2")[0, 0] == pytest.approx(np.exp(-2.0 / 4.0))
    with pytest.raises(InputError, match="kernel_convention"):
        kernel_factor(1.0, "matlab")
    X, Y = _data()
    # the older convention with sig2 is the 1.8 convention with sig2 / 2
    a = LSSVMRegressor(gamma=10.0, sig2=2.0, kernel_convention="sig2").fit(X, Y).predict(X[:5])
    b = LSSVMRegressor(gamma=10.0, sig2=1.0).fit(X, Y).predict(X[:5])
    np.testing.assert_allclose(a, b, rtol=1e-10)


def test_lssvmlab_standardisation_rule():
    rng = np.random.default_rng(1)
    n = 100    # sqrt(N) = 10 distinct values separate categorical from continuous
    X = np.stack([rng.normal(3.0, 2.0, n), rng.integers(0, 9, n).astype(float),
                  rng.integers(0, 11, n).astype(float), np.full(n, 5.0)], axis=1)
    sx = fit_inputs(X)
    assert sx.categorical.tolist() == [False, True, False, True]
    assert sx.scale[0] == pytest.approx(X[:, 0].std(ddof=1))
    assert sx.scale[2] == pytest.approx(X[:, 2].std(ddof=1))
    assert sx.scale[1] == sx.scale[3] == 1.0 and sx.mean[1] == sx.mean[3] == 0.0
    Z = sx.transform(X)
    np.testing.assert_array_equal(Z[:, 1], X[:, 1])
    assert Z[:, 0].std(ddof=1) == pytest.approx(1.0)
    sy = fit_outputs(X[:, :1])
    assert sy.scale[0] == pytest.approx(X[:, 0].std(ddof=0))
    np.testing.assert_allclose(sy.inverse(sy.transform(X[:, :1])), X[:, :1])


def test_lssvmlab_binary_columns_map_to_minus_one_and_plus_one():
    """prelssvm (LS-SVMlab 1.8) labels a column of exactly two distinct values binary before the
    sqrt(N) categorical rule: the smaller value -> -1, the larger -> +1; continuous columns unchanged."""
    rng = np.random.default_rng(4)
    n = 60                                   # 2 < sqrt(60): the categorical rule alone would leave it unscaled
    cont = rng.normal(3.0, 2.0, n)
    X = np.stack([np.where(rng.random(n) < 0.3, 8.0, 3.0), cont, rng.integers(0, 5, n).astype(float)], axis=1)
    sx = fit_inputs(X)
    assert sx.categorical.tolist() == [False, False, True]
    Z = sx.transform(X)
    np.testing.assert_array_equal(Z[:, 0], np.where(X[:, 0] == 8.0, 1.0, -1.0))
    np.testing.assert_array_equal(sx.inverse(Z)[:, 0], X[:, 0])
    np.testing.assert_array_equal(Z[:, 2], X[:, 2])            # 5 values < sqrt(60): categorical, as before
    # the continuous column: bit for bit the plain z-score (sample std), whatever its neighbours are
    plain = Standardiser.fit(X, ddof=1, categorical_rule=False)
    assert sx.mean[1] == plain.mean[1] and sx.scale[1] == plain.scale[1]
    assert sx.mean[1] == pytest.approx(cont.mean(), rel=1e-14) and sx.scale[1] == pytest.approx(cont.std(ddof=1))
    np.testing.assert_array_equal(Z[:, 1], (X[:, 1] - plain.mean[1]) / plain.scale[1])
    # outputs follow the same labels (continuous ones with the population std), and so do few samples
    sy = fit_outputs(X)
    np.testing.assert_array_equal(sy.transform(X)[:, 0], Z[:, 0])
    assert sy.scale[1] == Standardiser.fit(X, ddof=0, categorical_rule=False).scale[1]
    few = fit_inputs(np.array([[3.0], [8.0], [8.0]]))         # N = 3: 2 >= sqrt(3), binary all the same
    assert few.transform(np.array([[3.0], [8.0]])).ravel().tolist() == [-1.0, 1.0]


def test_multi_output_equals_separate_fits_and_groups_share_factorisation():
    X, Y = _data(m=2)
    both = LSSVMRegressor(gamma=[5.0, 5.0], sig2=[0.8, 0.8]).fit(X, Y)
    for j in range(2):
        one = LSSVMRegressor(gamma=5.0, sig2=0.8).fit(X, Y[:, j])
        np.testing.assert_allclose(both.predict(X)[:, j], one.predict(X), rtol=1e-10)
        assert one.predict(X).ndim == 1
    mixed = LSSVMRegressor(gamma=[5.0, 50.0], sig2=[0.8, 2.0]).fit(X, Y)
    two = LSSVMRegressor(gamma=50.0, sig2=2.0).fit(X, Y[:, 1])
    np.testing.assert_allclose(mixed.predict(X)[:, 1], two.predict(X), rtol=1e-10)


def test_tuning_reaches_the_loo_minimum_of_a_fine_grid():
    X, Y = _data(n=50, m=1, noise=0.1)
    est = LSSVMRegressor(random_state=3, tuning=FAST_TUNING).fit(X, Y)
    D = sq_distances(est.X_fit_, est.X_fit_)
    Z = est.y_std_.transform(Y)
    grid = [loo_mse(D, Z, g, s, "lssvmlab-1.8")[0] for g in np.logspace(-1, 5, 19) for s in np.logspace(-1.5, 2, 15)]
    assert est.loo_mse_[0] <= min(grid) * 1.02
    # the fitted LOO residuals belong to the tuned hyperparameters
    assert est.loo_mse_[0] == pytest.approx(loo_mse(D, Z, est.gamma_[0], est.sig2_[0], "lssvmlab-1.8")[0], rel=1e-8)
    # seeded: the same seed gives the same hyperparameters
    again = LSSVMRegressor(random_state=3, tuning=FAST_TUNING).fit(X, Y)
    np.testing.assert_array_equal(again.gamma_, est.gamma_)


def test_tuning_one_fixed_hyperparameter_and_bad_settings():
    X, Y = _data(n=40, m=1)
    est = LSSVMRegressor(gamma=100.0, tuning=FAST_TUNING).fit(X, Y)
    assert est.gamma_[0] == 100.0 and est.sig2_[0] != 100.0
    D = sq_distances(est.X_fit_, est.X_fit_)
    with pytest.raises(InputError, match="n_global"):
        tune(D, est.y_std_.transform(Y), overrides={"n_global": 2})
    with pytest.raises(InputError, match="gamma"):
        LSSVMRegressor(gamma=-1.0, sig2=1.0).fit(X, Y)
    with pytest.raises(InputError, match="gamma"):
        LSSVMRegressor(gamma=[1.0, 2.0, 3.0], sig2=1.0).fit(X, Y)


def test_recovers_a_smooth_function_on_held_out_points():
    X, Y = _data(n=120, m=2, noise=0.02)
    Xt, Yt = _data(n=300, m=2, seed=9, noise=0.0)
    est = LSSVMRegressor(tuning=FAST_TUNING).fit(X, Y)
    assert est.score(Xt, Yt) > 0.97


def test_sklearn_model_selection_tools():
    from sklearn.model_selection import GridSearchCV, cross_val_score

    X, Y = _data(n=60, m=1)
    y = Y[:, 0]
    scores = cross_val_score(LSSVMRegressor(gamma=10.0, sig2=1.0), X, y, cv=3)
    assert scores.shape == (3,) and np.all(scores > 0.5)
    gs = GridSearchCV(LSSVMRegressor(), {"gamma": [0.1, 100.0], "sig2": [0.01, 1.0]}, cv=3).fit(X, y)
    assert gs.best_params_ == {"gamma": 100.0, "sig2": 1.0}
    est = LSSVMRegressor(gamma=3.0).set_params(sig2=2.0)
    assert est.get_params()["sig2"] == 2.0


def test_sklearn_estimator_checks():
    from sklearn.utils.estimator_checks import check_estimator

    failures = check_estimator(LSSVMRegressor(gamma=10.0, sig2=1.0), on_fail=None)
    bad = [f for f in failures if f["status"] == "failed"]
    assert not bad, [(f["check_name"], str(f["exception"])[:200]) for f in bad]


def test_nan_inputs_rejected():
    X, Y = _data(n=20)
    X[3, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        LSSVMRegressor(gamma=1.0, sig2=1.0).fit(X, Y)
