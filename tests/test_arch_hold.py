"""Stand-alone DEM arch-hold cases (solver.verification.arch_hold) on short loadings."""
import math

import pytest

from solver.verification.arch_hold import (ArchCase, expected_outcome, hold_test, max_pair_offset_d,
                                           tier_geometries)


def test_capture_cross_section_of_the_two_particle_arch():
    # √(1 − (W_r/d − 1)²): paper 1.9 d → 0.436 d; 2 d → 0 (side by side only); wider → none
    assert max_pair_offset_d(1.9) == pytest.approx(math.sqrt(1 - 0.81), abs=1e-12)
    assert max_pair_offset_d(2.0) == 0.0
    assert math.isnan(max_pair_offset_d(2.2))
    g = tier_geometries()
    assert g["paper"] == pytest.approx((1.9, 0.1))
    assert g["screening"] == pytest.approx((2.0, 1 / 6))      # 11 + 1 nodes of d/6
    assert g["standard"] == pytest.approx((1.875, 0.125))      # 14 + 1 nodes of d/8


def test_in_plane_arch_holds_and_offset_arch_rolls_off_at_the_paper_geometry():
    held = hold_test(ArchCase(1.9, 0.1, mu=0.2, config="line", load=10.0, time_d=3.0))
    assert held["exists"] and held["held"] and held["displacement_d"] < 0.2
    assert held["final_speed"] < 1e-3                   # at rest: a static arch
    off = hold_test(ArchCase(1.9, 0.1, mu=1.0, config="single", offset_d=0.2, load=10.0, time_d=3.0))
    assert off["exists"] and not off["held"] and off["displacement_d"] > 1.0
    # it rolls off: the A–B contact point barely slips (a sliding contact of non-rotating spheres
    # gives 1), at μ 1 as at μ 0.2, so no friction coefficient would hold it
    assert off["slip_ratio"] < 0.1
    assert math.isnan(held["slip_ratio"])                # a held arch has no failing phase
    assert expected_outcome(ArchCase(1.9, 0.1, config="single", offset_d=0.2)) == "fails"


def test_an_offset_pair_cannot_touch_when_the_recess_is_two_diameters_wide():
    r = hold_test(ArchCase(2.0, 1 / 6, config="single", offset_d=0.1))
    assert not r["exists"] and r["steps"] == 0
    assert expected_outcome(ArchCase(2.0, 1 / 6, config="single", offset_d=0.1)) == "no arch"
