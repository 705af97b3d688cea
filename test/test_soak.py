"""
Soak test (issue 8): the generator, then the generator with the IK node, under input load.

``com_state`` at 1 kHz and ``footsteps`` plans at 50 Hz from a second thread while the
generator ticks at 10 Hz (and the IK node at 100 Hz): bounds on deadline misses, on memory
growth (RSS after warm-up vs at the end) and on the subscription queues (keep-last, small
depth); no crash. Speed targets are not asserted (shared machines); the figures are in
``docs/robustness.md`` (``python3 -m walking_mpc.tools.soak --duration 20``).
"""
import pytest

from walking_mpc.tools.soak import format_report, run_phase

pytestmark = [pytest.mark.ros, pytest.mark.slow]

DURATION = 8.0            # [s] under load per phase (~20 s in all with warm-up and set-up)
RSS_GROWTH_KIB = 8 * 1024
MAX_QUEUE_DEPTH = 5


def check_common(figures):
    print(format_report(figures))
    assert not figures['errors']
    assert figures['sent']['com_state'] > 0.5 * 1000 * DURATION
    assert figures['received']['com_state'] > 0 and figures['received']['footsteps'] > 0
    for topic, (history, depth) in figures['qos'].items():
        assert history == 'KEEP_LAST' and 1 <= depth <= MAX_QUEUE_DEPTH, topic
    assert figures['rss_growth_kib'] < RSS_GROWTH_KIB, figures['rss_kib']
    gen = figures['timers']['generator']
    assert gen['ticks'] >= 0.7 * gen['expected_ticks']
    assert gen['miss_fraction'] < 0.25, gen


def test_soak_generator():
    check_common(run_phase('generator', DURATION))


def test_soak_generator_and_ik():
    figures = run_phase('ik', DURATION)
    check_common(figures)
    ik = figures['timers']['ik']
    assert ik['ticks'] >= 0.3 * DURATION * 100
    assert ik['miss_fraction'] < 0.8, ik
