"""BKA / IBKA specifics: options and presets, the reference-code quirks, the lens step."""

from __future__ import annotations

import numpy as np
import pytest

from auv_mj.optim import BKA, IBKA, minimize
from auv_mj.optim.bka import PAPER, REFERENCE
from auv_mj.optim.testfunctions import shifted_sphere, sphere


def test_presets_and_overrides() -> None:
    ref = BKA.resolve_options(None)
    assert {k: getattr(ref, k) for k in REFERENCE} == REFERENCE and ref.preset == "reference"
    paper = BKA.resolve_options({"preset": "paper"})
    assert {k: getattr(paper, k) for k in PAPER} == PAPER
    mixed = IBKA.resolve_options({"preset": "paper", "frozen_leader": True})
    assert mixed.frozen_leader and not mixed.r_per_run and mixed.lens_power == 10.0
    with pytest.raises(ValueError, match="lens_power"):
        BKA.resolve_options({"lens_power": 3.0})  # only IBKA has the lens
    with pytest.raises(ValueError, match="'p'"):
        BKA.resolve_options({"p": 1.5})


def test_evals_per_iteration() -> None:
    assert BKA.evals_per_iteration(10) == 20 and IBKA.evals_per_iteration(10) == 21
    assert BKA.initial_evals(10) == IBKA.initial_evals(10) == 10


def _seed_with_first_draw(above: bool) -> int:
    for seed in range(1000):
        if (np.random.default_rng(seed).random() > 0.9) == above:
            return seed
    raise AssertionError


@pytest.mark.parametrize("above", [True, False])
def test_reference_attack_branch_is_fixed_per_run(above: bool) -> None:
    """r drawn once per run: p < r picks the deterministic expansion for every kite and dim."""
    seed = _seed_with_first_draw(above)
    r = np.random.default_rng(seed).random()
    lo, hi = np.full(3, -100.0), np.full(3, 100.0)
    opt = BKA(lo, hi, max_iter=4, pop_size=5, rng=seed)
    X = opt.ask()
    opt.tell(X, np.arange(5.0))
    Y = opt.ask()  # attack batch of iteration 1
    n = 0.05 * np.exp(-2 * (1 / 4) ** 2)
    expansion = np.clip(X * (1 + n * (1 + np.sin(r))), lo, hi)
    assert np.allclose(Y, expansion) == above
    if not above:  # uniform multiplicative jitter within +-n
        ratio = Y / X
        assert np.all(np.abs(ratio - 1) <= n + 1e-12)


def test_partner_index_and_cauchy_scalar_reference() -> None:
    """Reference migration: one Cauchy scalar per kite -> each move is along one direction."""
    lo, hi = np.full(4, -1e6), np.full(4, 1e6)
    opt = BKA(lo, hi, max_iter=3, pop_size=60, rng=3)
    X = opt.ask()
    F = np.arange(60.0)
    opt.tell(X, F)
    A = opt.ask()
    opt.tell(A, np.full(60, np.inf))  # reject every attack move
    M = opt.ask()  # migration batch; leader = X[0]
    L = X[0]
    m = 2 * np.sin(np.random.default_rng(3).random() + np.pi / 2)
    inside = np.all(np.abs(M) < 1e6, axis=1)
    assert inside.sum() >= 3
    for i in np.flatnonzero(inside):
        d = M[i] - X[i]
        if not np.any(d):  # e.g. the leader itself: y + C (y - L) = y
            continue
        # d is a scalar multiple of one of the two branch directions
        cosines = [
            abs(d @ u) / (np.linalg.norm(d) * np.linalg.norm(u)) for u in (X[i] - L, L - m * X[i])
        ]
        assert max(cosines) > 1 - 1e-9


def test_paper_preset_cauchy_per_dimension() -> None:
    lo, hi = np.full(4, -1e6), np.full(4, 1e6)
    opt = BKA(lo, hi, max_iter=3, pop_size=7, rng=3, options={"preset": "paper"})
    X = opt.ask()
    opt.tell(X, np.arange(7.0))
    opt.tell(opt.ask(), np.full(7, np.inf))
    M = opt.ask()
    L = X[0]
    ratios = (M - X)[1:] / (X - L)[1:]  # not collinear with either direction in general
    assert not np.allclose(ratios, ratios[:, :1])


def _migration_branches(partner_range_30: bool, seed: int) -> list[bool]:
    """Pop 40: kites 0-29 bad (F 100-129), 30-39 good (F 0-9), leader kite 30. Per kite 31-39
    inside the box: did it move along y - L (ahead of its partner) rather than L - m y?"""
    lo, hi = np.full(4, -1e6), np.full(4, 1e6)
    opt = BKA(lo, hi, max_iter=3, pop_size=40, rng=seed,
              options={"partner_range_30": partner_range_30})
    X = opt.ask()
    opt.tell(X, np.concatenate([100.0 + np.arange(30), np.arange(10.0)]))
    opt.tell(opt.ask(), np.full(40, np.inf))  # reject every attack move
    M = opt.ask()
    L = X[30]
    ahead = []
    for i in range(31, 40):
        d, u = M[i] - X[i], X[i] - L
        if np.all(np.abs(M[i]) < 1e6) and np.any(d):
            ahead.append(abs(d @ u) / (np.linalg.norm(d) * np.linalg.norm(u)) > 1 - 1e-9)
    return ahead


def test_partner_range_30_draws_partners_from_the_first_30_kites() -> None:
    """With the reference's randi([1, 30]) a good kite beyond index 30 only meets the bad first
    30 as partners, so it always takes the 'ahead' branch; with uniform partners over 40 kites it
    sometimes meets a better one."""
    ref = [a for seed in range(3) for a in _migration_branches(True, seed)]
    uniform = [a for seed in range(3) for a in _migration_branches(False, seed)]
    assert len(ref) >= 10 and all(ref)
    assert len(uniform) >= 10 and not all(uniform)


def test_lens_opposition_step() -> None:
    lo, hi = np.array([-5.0, 0.0, 1.0]), np.array([10.0, 4.0, 3.0])
    T = 5
    opt = IBKA(lo, hi, max_iter=T, pop_size=4, rng=11)
    X = opt.ask()
    opt.tell(X, [3.0, 2.0, 1.0, 4.0])
    opt.tell(opt.ask(), np.full(4, np.inf))  # attack: nothing improves
    opt.tell(opt.ask(), np.full(4, np.inf))  # migration: nothing improves
    Z = opt.ask()
    assert Z.shape == (1, 3)
    k = (1 + (1 / T) ** 0.5) ** 10
    expect = np.clip((hi + lo) / 2 + (hi + lo) / (2 * k) - X[2] / k, lo, hi)
    assert np.allclose(Z[0], expect)
    opt.tell(Z, [0.5])  # better than the leader: replaces it
    assert opt.iteration_done and opt.nit == 1
    assert opt.population_fitness.tolist() == [3.0, 2.0, 0.5, 4.0]


def test_greedy_selection_never_worsens() -> None:
    f = shifted_sphere(4)
    res = minimize(f, f.bounds, method="bka", rng=2, max_iter=20, pop_size=8)
    prev = np.array(res.history[0]["population_fitness"])
    for h in res.history[1:]:
        cur = np.array(h["population_fitness"])
        assert np.all(cur <= prev)
        prev = cur


def test_pop_below_and_above_30() -> None:
    for pop in (3, 7, 31, 45):
        res = minimize(sphere(3), sphere(3).bounds, method="ibka", rng=0, max_iter=3, pop_size=pop)
        assert res.nfev == pop + 3 * (2 * pop + 1)


@pytest.mark.slow
def test_origin_bias_unshifted_much_better_than_shifted() -> None:
    """The protocol's headline quirk: reference BKA excels when the optimum is at the origin."""
    d = 5
    un = [
        minimize(sphere(d), sphere(d).bounds, method="bka", rng=s, max_evals=2000).fun
        for s in range(10)
    ]
    sh = [
        minimize(
            shifted_sphere(d), shifted_sphere(d).bounds, method="bka", rng=s, max_evals=2000
        ).fun
        for s in range(10)
    ]
    assert np.median(un) < 1e-6 * np.median(sh)
