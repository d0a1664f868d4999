"""The runtime protocol's trials (:func:`dyncompare.timing.time_interleaved`): warm-up,
interleaving, and trials of a minimum length made of back-to-back repeats; and the
side-by-side trial (:func:`dyncompare.timing.timed_trial`) that repeats until its minimum."""

from __future__ import annotations

import math
import re
import time

import pytest

from dyncompare.timing import check_min_trial_s, paired_ratios, time_interleaved, timed_trial


class Counted:
    """A fake propagation: sleeps ``wall_s`` and reports ``reported_s`` (or nothing)."""

    def __init__(self, wall_s: float, reported_s: float | None, log: list[str], name: str):
        self.wall_s, self.reported_s, self.log, self.name = wall_s, reported_s, log, name

    def __call__(self):
        self.log.append(self.name)
        time.sleep(self.wall_s)
        return self.reported_s


def test_one_propagation_per_trial_by_default():
    log: list[str] = []
    runs = {"a": Counted(0.0, 1.5e-3, log, "a"), "b": Counted(0.0, 2.5e-3, log, "b")}
    report: dict = {}
    med = time_interleaved(runs, 3, report=report)
    assert med == {"a": 1.5e-3, "b": 2.5e-3}  # the reported times, not the wall time
    assert log == ["a", "b"] + ["a", "b"] * 3  # one warm-up each, then interleaved trials
    assert report["repeats"] == {"a": 1, "b": 1}
    assert report["samples"] == {"a": [1.5e-3] * 3, "b": [2.5e-3] * 3}  # each trial, in order


class Drifting:
    """Reports the next time of a list on each call (after one warm-up value)."""

    def __init__(self, times):
        self.times = list(times)

    def __call__(self):
        return self.times.pop(0)


def test_samples_pair_the_trials_of_one_pass():
    """The machine slows 3x in the second pass: each engine's samples follow it, the ratio
    within each pass stays 4, and the medians' ratio is 4 as well."""
    runs = {"theirs": Drifting([9.0, 4.0, 12.0, 4.0]), "ours": Drifting([9.0, 1.0, 3.0, 1.0])}
    report: dict = {}
    med = time_interleaved(runs, 3, report=report)
    assert report["samples"] == {"theirs": [4.0, 12.0, 4.0], "ours": [1.0, 3.0, 1.0]}
    assert paired_ratios(report["samples"]["theirs"], report["samples"]["ours"]) == [4.0, 4.0, 4.0]
    assert med["theirs"] / med["ours"] == 4.0


@pytest.mark.parametrize("num, den, what", [([1.0], [1.0, 2.0], "equal length"), ([], [], "non-empty"),
                                            ([1.0, 2.0], [1.0, 0.0], "> 0"), ([1.0], [math.nan], "> 0")])
def test_paired_ratios_refuses_lists_that_do_not_pair(num, den, what):
    with pytest.raises(ValueError, match=re.escape(what)):
        paired_ratios(num, den)


def test_short_propagations_repeat_to_fill_a_trial():
    """A 2 ms run in trials of at least 30 ms: repeated ceil(30 ms / its wall time) times per
    trial (about 15; fewer when the machine makes the sleep longer), timed as the mean; a run
    longer than the minimum stays one per trial."""
    log: list[str] = []
    runs = {"short": Counted(2e-3, 1e-3, log, "short"), "long": Counted(40e-3, None, log, "long")}
    report: dict = {}
    med = time_interleaved(runs, 2, min_trial_s=0.03, report=report)
    r = report["repeats"]["short"]
    assert 2 <= r <= 15 and report["repeats"]["long"] == 1
    assert log.count("short") == 2 + 2 * r and log.count("long") == 2 + 2
    # trials stay interleaved: every trial of "short" is one block of r calls before "long"
    trials = log[4:]
    assert trials == (["short"] * r + ["long"]) * 2
    assert med["short"] == pytest.approx(1e-3, rel=1e-12)  # the mean of equal reported times
    assert 0.04 <= med["long"] < 0.2  # no reported time: the wall time of one call


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf, "0.2", True, None])
def test_bad_value_of_min_trial_s_runs_nothing(bad):
    log: list[str] = []
    with pytest.raises(ValueError, match="min_trial_s"):
        time_interleaved({"a": Counted(0.0, 1.0, log, "a")}, 2, min_trial_s=bad)
    assert log == []
    with pytest.raises(ValueError, match="min_trial_s"):
        check_min_trial_s(bad)


def test_check_min_trial_s_accepts_zero_and_positive_numbers():
    assert check_min_trial_s(0) == 0.0 and check_min_trial_s(0.25) == 0.25


def test_timed_trial_repeats_until_its_minimum_and_reports_the_mean():
    """Runs of 2 ms wall time reporting 1 ms each, in a trial of at least 20 ms: at most 10
    of them (fewer when a sleep takes longer), more than one, timed as the mean of the
    reported times; with no minimum, one run; a run longer than the minimum, one run."""
    log: list[str] = []
    mean, outputs = timed_trial(Counted(2e-3, 1e-3, log, "a"), 20e-3)
    assert 2 <= len(outputs) <= 10 and len(log) == len(outputs)
    assert mean == pytest.approx(1e-3)
    _, one = timed_trial(Counted(0.0, 1e-3, log, "b"))
    assert len(one) == 1
    _, long = timed_trial(Counted(30e-3, None, log, "c"), 20e-3)
    assert len(long) == 1


def test_timed_trial_times_the_wall_when_nothing_is_reported():
    mean, outputs = timed_trial(Counted(5e-3, None, [], "a"))
    assert outputs == [None] and 5e-3 <= mean < 0.5
