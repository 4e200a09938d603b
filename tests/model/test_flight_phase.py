"""The flight phases of Table I and the ballistic flight time (drake_tail.model.flight_phase)."""

import pytest

from drake_tail.model.flight_phase import (
    GRAVITY,
    PHASES,
    FlightError,
    flight_time,
)


def test_table_one_presets_and_flight_time():
    assert PHASES["extended"].duration == 0.08 and PHASES["extended"].body_rate == -3.05
    assert PHASES["gathered"].duration == 0.06 and PHASES["gathered"].body_rate == 1.83
    for phase in PHASES.values():
        vz = phase.liftoff_vertical_speed()
        assert vz == pytest.approx(GRAVITY * phase.duration / 2, rel=1e-15)
        assert flight_time(vz, z0=0.5) == pytest.approx(phase.duration, rel=1e-14)
    # Landing lower than lift-off: the closed form solves z0 + vz t - g t^2 / 2 = z_td.
    t = flight_time(1.0, z0=0.5, z_td=0.2)
    assert 0.5 + 1.0 * t - GRAVITY * t ** 2 / 2 == pytest.approx(0.2, abs=1e-12)
    assert t > 2 * 1.0 / GRAVITY
    with pytest.raises(FlightError, match="apex"):
        flight_time(1.0, z0=0.5, z_td=0.6)
    with pytest.raises(FlightError, match="vz > 0"):
        flight_time(-1.0, z0=0.5)
