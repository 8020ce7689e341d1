"""Order analysis on synthetic run-ups with known orders."""

from __future__ import annotations

import numpy as np
import pytest

from harness.drivetrain.order_analysis import find_orders, order_spectrum, order_track, waterfall


def _run_up(orders_amplitudes, t_end=2.0, fs=20000.0):
    t = np.arange(0, t_end, 1 / fs)
    w = 100.0 + 200.0 * t  # rad/s, linear ramp
    theta = 100.0 * t + 100.0 * t**2
    x = sum(a * np.cos(k * theta) for k, a in orders_amplitudes) + 3.0  # plus a static offset
    return t, w, theta, x


def test_order_spectrum_finds_known_orders():
    known = [(2.0, 1.0), (23.684, 0.5), (47.368, 0.2)]
    t, w, theta, x = _run_up(known)
    orders, amp = order_spectrum(theta, x)
    found = find_orders(orders, amp, 3)
    assert found == pytest.approx([k for k, _ in known], abs=0.02)
    for k, a in known:  # Hann-windowed amplitude at the nearest bin, within scalloping loss
        assert amp[np.argmin(np.abs(orders - k))] == pytest.approx(a, rel=0.2)


def test_waterfall_order_track_follows_the_speed():
    t, w, theta, x = _run_up([(10.0, 2.0)])
    wf = waterfall(t, x, w, block=0.05, hop=0.05)
    track = order_track(wf, 10.0)
    assert np.median(track) == pytest.approx(2.0, rel=0.1)
    assert np.median(order_track(wf, 17.0)) < 0.05  # no energy at an absent order
    peak_bins = wf.frequencies[np.argmax(wf.amplitude, axis=1)]
    assert peak_bins == pytest.approx(10 * wf.speeds / (2 * np.pi), abs=2 * wf.frequencies[1])
