"""The ensemble intervals of f̄, v̄: Student's t over the realizations, none where there is no spread."""

import math

import numpy as np
import pytest
from scipy import stats

from mosaic3d.stats import cluster_interval, ensemble_report


@pytest.mark.parametrize("clusters", [2, 3, 4, 10])
def test_equal_clusters_give_the_t_interval_of_their_means(clusters):
    # with equal cluster sizes the cluster-robust ratio interval is the one-sample t interval of the
    # cluster means (df = clusters - 1): scipy's, computed independently
    rng = np.random.default_rng(clusters)
    groups = [rng.integers(4, 12, size=7) for _ in range(clusters)]
    means = [g.mean() for g in groups]
    want = stats.t.interval(0.95, clusters - 1, loc=np.mean(means), scale=stats.sem(means))
    m, (lo, hi) = cluster_interval(groups)
    assert m == pytest.approx(np.mean(means))
    assert (lo, hi) == pytest.approx(want, rel=1e-12)


def test_the_quantile_is_students_not_the_normal_one():
    m, (lo, hi) = cluster_interval([[4, 6], [5, 7]])   # se 0.5, one degree of freedom
    assert (hi - m) / 0.5 == pytest.approx(stats.t.ppf(0.975, 1)) and (hi - m) / 0.5 > 12


def test_three_realizations_cover_the_mean_95_percent_of_the_time():
    # 3 clusters with a shared cluster effect: z = 1.96 covered about 81 % of draws, t covers 95 %
    rng = np.random.default_rng(0)
    hits, draws = 0, 3000
    for _ in range(draws):
        groups = [6.0 + rng.normal() + 0.3 * rng.normal(size=5) for _ in range(3)]
        lo, hi = cluster_interval(groups)[1]
        hits += lo <= 6.0 <= hi
    assert 0.935 < hits / draws < 0.965


def test_a_realization_without_fragments_adds_no_degree_of_freedom():
    a, b = [5, 6, 7], [6, 6, 8, 6]
    assert cluster_interval([a, b, [], []]) == cluster_interval([a, b])


@pytest.mark.parametrize("groups", [[[4]], [[4], []], [[4], [], []], [[], []]])
def test_one_fragment_or_none_has_no_interval(groups):
    lo, hi = cluster_interval(groups)[1]
    assert math.isnan(lo) and math.isnan(hi)


def test_one_realization_treats_its_cells_as_independent_with_t():
    g = [4, 5, 6, 7, 9]
    m, (lo, hi) = cluster_interval([g, []])
    assert (lo, hi) == pytest.approx(stats.t.interval(0.95, 4, loc=np.mean(g), scale=stats.sem(g)))


def test_a_report_on_one_fragment_has_no_interval_and_says_why():
    r = ensemble_report([[4], []], [[4], []], [[0.1], []])
    assert r.intervals == {} and "no interval" in r.extra["no_interval"]
    assert any("no interval (a spread needs two or more fragments)" in w for w in r.warnings)
    r.to_json()  # no nan reaches the report
    r = ensemble_report([[6, 5], [], [4, 7]], [[8, 6], [], [4, 10]], [[0.1, 0.1], [], [0.2, 0.1]])
    assert set(r.intervals) == {"f_mean", "v_mean"} and "no_interval" not in r.extra and not r.warnings
