"""A fake ``pybricks`` (EV3 MicroPython v2.0) for tests only.

It simulates one differential-drive robot on a warehouse floor with a grid
of lines, so that generated programs run unchanged under CPython.  Its
classes offer a subset of ``pybricks==2.0.0.post2`` with the same
signatures (tests/test_firmware_fake.py checks that).  The world is set up
from the environment variable ``FAKE_EV3`` (JSON, see ``_sim.World``).
"""
