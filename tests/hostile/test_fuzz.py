"""Property-based fuzz (hypothesis) of the three ways in: quantity strings, command-line arguments
and run folders. Whatever the text, the answer is a value, a located refusal or a clean error,
quickly: never another exception, never a hang."""

from __future__ import annotations

import contextlib
import io
import json
import math
import time

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hisnet.faces import cli
from hisnet.input.units import QuantityError, to_si
from hisnet.results import Result

FAST = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
#: each example loads a circuit or writes a folder: fewer of them
SLOW = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

#: hand conversions to SI (1 mm = 1e-3 m, 1 bar = 1e5 Pa, 1 ml = 1e-6 m^3, 1 kN/m = 1e3 N/m)
FACTORS = {
    ("mm", "length"): 1e-3,
    ("cm", "length"): 1e-2,
    ("m", "length"): 1.0,
    ("bar", "pressure"): 1e5,
    ("MPa", "pressure"): 1e6,
    ("ml", "volume"): 1e-6,
    ("l", "volume"): 1e-3,
    ("kN/m", "stiffness"): 1e3,
    ("kN*m", "moment"): 1e3,
    ("ms", "time"): 1e-3,
}

ALPHABET = "１٣0123456789.,eE+-*/^=() mMkKPaglN%°µ_!&*[]{}:#'\"\\\t\n"


@FAST
@given(st.text(alphabet=ALPHABET, max_size=40))
def test_any_text_is_a_finite_value_or_a_quantity_error_at_once(text):
    to_si("1 m", "length")  # the unit registry is built once, on first use
    t0 = time.perf_counter()
    try:
        value = to_si(text, "length")
    except QuantityError:
        pass
    else:
        assert math.isfinite(value)
    assert time.perf_counter() - t0 < 0.5, text


@FAST
@given(
    st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False),
    st.sampled_from(sorted(FACTORS)),
    st.sampled_from(["", " ", "  "]),
)
def test_a_number_and_a_unit_convert_by_the_hand_factor(number, unit_dim, gap):
    unit, dim = unit_dim
    text = f"{number!r}{gap or ' '}{unit}"
    assert to_si(text, dim) == pytest.approx(number * FACTORS[unit_dim], rel=1e-12, abs=1e-300)


@FAST
@given(
    st.sampled_from(sorted(FACTORS)),
    st.sampled_from(["2,5 {u}", "2 8 {u}", "1.5.2 {u}", "2 {u}=1", "2 {u} m", "9**9**9 {u}", "{u}", "2 {u} 2"]),
)
def test_anything_left_over_after_the_unit_or_number_is_refused(unit_dim, pattern):
    unit, dim = unit_dim
    with pytest.raises(QuantityError):
        to_si(pattern.format(u=unit), dim)


ARG_TEXT = st.one_of(
    st.sampled_from(["nan", "inf", "-inf", "-1", "0", "1e400", "1e-400", "", " ", "0x10", "1_0", "٣"]),
    st.text(alphabet="0123456789.eE+-nainf ", max_size=12),
)


def _main(argv) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main(argv)
    return rc, err.getvalue()


@SLOW
@given(st.sampled_from(["--end-time", "--rtol", "--atol-scale"]), ARG_TEXT)
def test_numeric_arguments_are_checked_before_anything_runs(option, text):
    """A value outside the file's own limits exits 2 with the argument named; a valid one is
    accepted. ``--scenario`` names no scenario, so nothing runs either way."""
    from hisnet.input.loader import SOLVER_PARAMS

    from .corpus import SMALL

    rc, err = _main(["run", str(SMALL), "-s", "no_such_scenario", option, text])
    assert rc == 2
    try:
        x = float(text)
    except ValueError:
        x = None
    if option == "--end-time":
        valid = x is not None and math.isfinite(x) and x > 0
    else:
        p = next(q for q in SOLVER_PARAMS if q.name == option[2:].replace("-", "_"))
        valid = x is not None and math.isfinite(x) and p.low <= x <= p.high
    if valid:
        assert "no scenario named" in err, err
    else:
        assert f"argument {option}" in err, err


@SLOW
@given(st.text(max_size=30))
def test_any_set_value_is_a_value_or_a_clean_refusal(value):
    from .corpus import SMALL

    rc, err = _main(["check", str(SMALL), "--set", f"nodes.acc.precharge_pressure={value}"])
    assert rc in (0, 2), err
    assert "Traceback" not in err


JSONISH = st.recursive(
    st.one_of(st.none(), st.booleans(), st.floats(allow_nan=False), st.text(max_size=5), st.integers()),
    lambda inner: st.one_of(st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=5), inner, max_size=3)),
    max_leaves=10,
)


@SLOW
@given(
    JSONISH,
    st.one_of(
        st.text(alphabet="0123456789.,e-naif\n []", max_size=60).map(lambda t: "time [s],body.roll [rad]\n" + t),
        st.text(max_size=60),
    ),
)
def test_any_run_folder_loads_or_says_what_is_wrong(tmp_path_factory, summary, table):
    d = tmp_path_factory.mktemp("run")
    (d / "summary.json").write_text(json.dumps(summary))
    (d / "timeseries.csv").write_text(table)
    try:
        r = Result.load(d)
    except ValueError as exc:
        assert str(d) in str(exc)
    else:
        assert len(r.time) >= 1 and all(math.isfinite(t) for t in r.time)
        assert isinstance(r.meta, dict) and isinstance(r.solver, dict)
