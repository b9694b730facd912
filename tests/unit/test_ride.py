"""ISO 2631-1 weightings and ride figures (hisnet/analysis/ride.py): the weightings' gains against the
standard's table, and RMS, VDV and crest factor against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hisnet.analysis import ride

# ISO 2631-1:1997 Table 3, the principal weightings Wk and Wd at the one-third-octave bands from
# 0.1 Hz to 80 Hz (band number -10 to 19, exact centres 10^(n/10) Hz), as reproduced in a public
# ISO 2631-1 implementation; the standard gives the factors to three significant figures.
TABLE3 = np.array([
    (0.10, 0.0312, 0.0624), (0.125, 0.0493, 0.0987), (0.16, 0.0776, 0.155), (0.20, 0.121, 0.242),
    (0.25, 0.183, 0.368), (0.315, 0.264, 0.533), (0.40, 0.350, 0.710), (0.50, 0.419, 0.854),
    (0.63, 0.459, 0.944), (0.80, 0.477, 0.991), (1.00, 0.482, 1.011), (1.25, 0.485, 1.007),
    (1.60, 0.493, 0.971), (2.00, 0.531, 0.891), (2.50, 0.633, 0.773), (3.15, 0.807, 0.640),
    (4.00, 0.965, 0.514), (5.00, 1.039, 0.408), (6.30, 1.054, 0.323), (8.00, 1.037, 0.255),
    (10.0, 0.988, 0.202), (12.5, 0.899, 0.160), (16.0, 0.774, 0.127), (20.0, 0.637, 0.100),
    (25.0, 0.510, 0.0796), (31.5, 0.403, 0.0630), (40.0, 0.316, 0.0496), (50.0, 0.245, 0.0387),
    (63.0, 0.186, 0.0295), (80.0, 0.134, 0.0213),
])  # fmt: skip
BANDS = 10.0 ** (np.arange(-10, 20) / 10.0)


@pytest.mark.parametrize(("name", "col"), [("Wk", 1), ("Wd", 2)])
def test_weighting_gains_equal_the_standards_table(name, col):
    gain = np.abs(ride.weighting_response(BANDS, name))
    err = gain / TABLE3[:, col] - 1.0
    assert np.max(np.abs(err)) < 0.005, (name, np.round(100 * err, 2))  # rounding of 3 figures


def test_weightings_are_band_limited_and_we_is_a_velocity_weighting_above_1_hz():
    for name in ("Wk", "Wd", "We"):
        g = np.abs(ride.weighting_response([0.01, 1000.0], name))
        assert g[0] < 1e-3 and g[1] < 2e-3
    # above f4 = 1 Hz and below the 100 Hz band limit We falls as 1/f (a velocity weighting): f*|We| level
    f = np.array([5.0, 10.0, 20.0])
    level = f * np.abs(ride.weighting_response(f, "We"))
    assert level == pytest.approx(np.full(3, level[1]), rel=0.03)


def test_rms_vdv_and_crest_factor_of_a_sine():
    """A 5 Hz sine of amplitude A through Wk: a_w = |Wk(5)| A/sqrt(2); over T = 10 s (whole
    cycles) VDV = |Wk(5)| A (3T/8)^(1/4); crest factor sqrt(2)."""
    fs, T, A, f = 500.0, 10.0, 2.0, 5.0
    t = np.arange(int(T * fs)) / fs
    x = A * np.sin(2 * np.pi * f * t)
    g = abs(ride.weighting_response(f, "Wk"))
    fig = ride.weighted_figures(x, fs, "Wk")
    assert fig["rms"] == pytest.approx(A / math.sqrt(2), rel=1e-9)
    assert fig["weighted_rms"] == pytest.approx(g * A / math.sqrt(2), rel=1e-9)
    assert fig["vdv"] == pytest.approx(g * A * (3 * T / 8) ** 0.25, rel=1e-6)
    assert fig["crest_factor"] == pytest.approx(math.sqrt(2), rel=1e-4)


def test_weighted_rms_equals_the_spectral_one_for_noise():
    rng = np.random.default_rng(4)
    fs = 400.0
    x = rng.standard_normal(int(200 * fs))
    f, s = ride.psd(x, fs, resolution=0.05)
    for name in ("Wk", "Wd", "We"):
        assert ride.weighted_rms(x, fs, name) == pytest.approx(ride.spectral_weighted_rms(f, s, name), rel=0.02)
