"""The book's tables (:mod:`dyncompare.reporting`): a number is never split across two lines."""

from __future__ import annotations

import pytest

from dyncompare.reporting import NUMBER_SPAN, markdown_table, table_cell


@pytest.mark.parametrize("value, expected", [
    (5.6526e-08, NUMBER_SPAN.format("5.6526e-08")),  # a number cell: wrapped whole
    ("+0.10 %", NUMBER_SPAN.format("+0.10 %")),
    ("rkf45 tol=1e-05", "rkf45 tol=" + NUMBER_SPAN.format("1e-05")),  # the number in a label
    ("2.89e-14 (near floor)", NUMBER_SPAN.format("2.89e-14") + " (near floor)"),
    ("rk4 dt=0.1 s", "rk4 dt=0.1 s"),  # no exponent, no hyphen to break at
    ("rk4e-5x", "rk4e-5x"),  # part of a word, not a number
    ("`tol = 1e-05`", "`tol = 1e-05`"),  # inside a code span: left as it is
    ('<span class="x">1e-05</span>', '<span class="x">1e-05</span>'),  # markup already
    ("yes", "yes"),
    (None, "None"),
])
def test_table_cell_keeps_each_number_on_one_line(value, expected):
    assert table_cell(value) == expected


def test_markdown_table_wraps_every_cell():
    table = markdown_table(["configuration", "error [rad]"], [["rkf78 tol=1e-12", 1.09e-14]])
    assert table.splitlines()[2] == ("| rkf78 tol=" + NUMBER_SPAN.format("1e-12") + " | "
                                     + NUMBER_SPAN.format("1.0900e-14") + " |")
