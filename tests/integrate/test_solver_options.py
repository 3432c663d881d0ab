"""Solver options out of range are refused when the solver is made, naming the option
and the value (not by scikit-sundae or SUNDIALS at run time, and not by a run that
stops at once)."""

import math

import pytest

import mol_paper as mp


@pytest.mark.parametrize("bad, match", [
    # scikit-sundae: "'max_num_steps' must be > 0."; 0: SUNDIALS' C message on stderr
    (dict(max_steps=-5), r"IDA.max_steps = -5 must be an integer in \[1, 2147483646\]"),
    (dict(max_steps=0), r"IDA.max_steps = 0 must be an integer in \[1, 2147483646\]"),
    (dict(max_steps=10.5), r"IDA.max_steps = 10.5 must be an integer in \[1, 2147483646\]"),
    # these ran, and stopped at the start ("stalled: 0 consecutive steps shorter ...")
    (dict(max_wall_time=0), r"IDA.max_wall_time = 0 must be a positive time \[s\]"),
    (dict(max_wall_time=-1.0), r"IDA.max_wall_time = -1.0 must be a positive time"),
    (dict(max_wall_time=math.nan), r"IDA.max_wall_time = nan must be a positive time"),
    (dict(stall_steps=0), r"IDA.stall_steps = 0 must be an integer in \[1, 2147483646\]"),
    (dict(jacobian="numeric"), r"IDA.jacobian = 'numeric' must be 'analytic' or 'difference'"),
    # beyond a C long of 32 bits: an OverflowError and its traceback inside scikit-sundae
    (dict(max_steps=2**70), r"IDA.max_steps = 1180591620717411303424 must be an integer in"),
    (dict(stall_window=2**70), r"IDA.stall_window = 1180591620717411303424 must be an"),
    (dict(stall_window=0), r"IDA.stall_window = 0 must be an integer in"),
    (dict(max_wall_time=True), r"IDA.max_wall_time = True must be a positive time"),
])
def test_ida_refuses_options_out_of_range(bad, match):
    with pytest.raises(ValueError, match=match):
        mp.IDA(**bad)


@pytest.mark.parametrize("bad, match", [
    (dict(max_steps=0), r"BackwardEuler.max_steps = 0 must be a positive integer"),
    (dict(max_steps=-5), r"BackwardEuler.max_steps = -5 must be a positive integer"),
    (dict(max_wall_time=0.0), r"BackwardEuler.max_wall_time = 0.0 must be a positive time"),
    (dict(max_wall_time=-1), r"BackwardEuler.max_wall_time = -1 must be a positive time"),
    (dict(max_wall_time=True), r"BackwardEuler.max_wall_time = True must be a positive"),
])
def test_backward_euler_refuses_options_out_of_range(bad, match):
    with pytest.raises(ValueError, match=match):
        mp.BackwardEuler(**bad)


def test_no_limit_is_still_accepted():
    assert mp.IDA(max_wall_time=math.inf).max_wall_time == math.inf
    assert mp.IDA(max_steps=2**31 - 2, stall_window=2**31 - 2).max_steps == 2**31 - 2
    assert mp.BackwardEuler(max_wall_time=math.inf, max_steps=1).max_steps == 1


@pytest.mark.parametrize("item, line", [
    ("solver.max_steps=-5", "IDA.max_steps = -5 must be an integer in [1, 2147483646]"),
    ("solver.max_wall_time=0", "IDA.max_wall_time = 0.0 must be a positive time [s]"),
    ("solver.max_steps=1e30", "IDA.max_steps = 1000000000000000019884624838656 must be an"),
])
def test_the_command_line_names_the_option_it_was_given_as(capsys, item, line):
    """Before, the run started and the message was scikit-sundae's, without the option."""
    from mol_paper.cli import main
    assert main(["run", "curl", "--paper", "MondiCF", "--liquid", "ML4", "--t-end", "0.01",
                 "--nodes", "20", "--set", item]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"mol-paper: error: --set {item}: {line}"), err
    assert len(err.splitlines()) == 1, err
