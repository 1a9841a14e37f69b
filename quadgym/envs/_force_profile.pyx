# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""The per-step work of :class:`quadgym.envs.gait_generator.ForceProfileGenerator`, compiled.

:class:`StanceController` gives each env step's action from the generator's scheduled stances
and the legs' state at the step's start: it begins the stances scheduled by the step's end,
computes the force commands F'_i and touchdown offsets of the generator's equations (module
docstring of :mod:`quadgym.envs.gait_generator`) and writes the action that
:meth:`QuadrupedEnv.action_for <quadgym.envs.quadruped_v0.QuadrupedEnv.action_for>` asks for
them with (clipped to [-1, 1], rounded to float32). :meth:`LegRules.run
<quadgym.envs._leg_rules.LegRules.run>` calls it at each step, so a stride is one call that
builds no Python objects per step. It works on views of the generator's per-limb arrays, so a
stride leaves them as :meth:`ForceProfileGenerator.command` would.

The arithmetic is that of the NumPy code of :meth:`ForceProfileGenerator.command`, operation
for operation, with NumPy's maximum, minimum and clip (NaN propagates) and its float32 cast, so
the actions, and the strides, are the same to the bit. The stance shapes' sines and cosines
are NumPy's own (``np.sin``, ``np.cos`` on the four limbs' angles, once per step with a limb in
stance): on CPUs with AVX-512, NumPy's float64 sin and cos are not the C library's, and the
result would differ in the last bits there. Units are the paper's normalised ones (l_B, T,
m g).
"""

from libc.math cimport cos, sin, INFINITY, M_PI

import numpy as np

from quadgym.envs._leg_rules cimport Controller, LegRules


cdef inline double _maximum(double a, double b):
    """np.maximum of two floats: the larger, NaN if either is NaN."""
    return a if (a >= b or a != a) else b


cdef inline double _minimum(double a, double b):
    """np.minimum of two floats: the smaller, NaN if either is NaN."""
    return a if (a <= b or a != a) else b


cdef class StanceController(Controller):
    """The actions of ``generator`` (a ForceProfileGenerator that has planned a stride) at each
    env step, on views of its per-limb arrays (each its own float64 array of 4: ``_start``,
    ``_duty``, ``_hump``, ``_next``, ``_amplitude`` are written as stances begin) and with its
    trim and gains as they are when it is made."""

    cdef double[::1] _start, _duty, _hump, _next, _amplitude
    cdef const double[::1] _next_duty, _next_hump, _held, _touchdown_offset, _pair_mass
    cdef double _trim, _k_height, _k_damping, _k_speed, _k_placement
    cdef object _sin, _cos, _angle, _sine, _cosine
    cdef double[::1] _angle_view, _sine_view, _cosine_view

    def __init__(self, generator):
        gains = generator.gains
        self._start, self._duty, self._hump = generator._start, generator._duty, generator._hump
        self._next, self._amplitude = generator._next, generator._amplitude
        self._next_duty, self._next_hump = generator._next_duty, generator._next_hump
        self._held, self._touchdown_offset = generator._held, generator._touchdown_offset
        self._pair_mass = generator._pair_mass
        self._trim = generator.trim
        self._k_height, self._k_damping = gains.height, gains.damping
        self._k_speed, self._k_placement = gains.speed, gains.placement
        self._sin, self._cos = np.sin, np.cos
        self._angle, self._sine, self._cosine = np.empty(4), np.empty(4), np.empty(4)
        self._angle_view, self._sine_view = self._angle, self._sine
        self._cosine_view = self._cosine

    cdef int act(self, LegRules legs, double* a) except -1:
        """The action of the env step from ``legs.time`` to ``legs.time + legs.dt`` [T]: forces
        are the targets at the step's end (ForceProfileGenerator.command)."""
        cdef int i
        cdef bint any_stance = False
        cdef double end = legs.time + legs.dt, lb = legs.body_length, rate = legs._rate_scale
        cdef double x = legs._qpos[0] / lb, y = legs._qpos[1] / lb, theta = legs._qpos[2]
        cdef double speed = legs._qvel[0] * rate, climb_y = legs._qvel[1] * rate
        cdef double spin = legs._qvel[2] * legs.period, d = legs.stride_length
        cdef double c = cos(theta), s = sin(theta)
        cdef double speed_error = (d - speed) / d, placement = self._k_placement * (speed - d)
        cdef double single, cosine, shape, lmax, climb, support, lean, force, offset
        cdef double tau[4]
        for i in range(4):
            if self._next[i] <= end + 1e-9:  # the stance scheduled by the step's end begins
                self._start[i], self._duty[i] = self._next[i], self._next_duty[i]
                self._hump[i], self._next[i] = self._next_hump[i], INFINITY
                self._amplitude[i] = M_PI * self._pair_mass[i] / (4.0 * self._duty[i])  # A_i
            tau[i] = (end - self._start[i]) / self._duty[i]
            self._angle_view[i] = M_PI * _minimum(_maximum(tau[i], 0.0), 1.0)  # pi tau in [0, pi]
            any_stance = any_stance or tau[i] < 1.0
        if any_stance:
            self._sin(self._angle, self._sine)
            self._cos(self._angle, self._cosine)
        for i in range(4):
            shape = 0.0  # s_i(tau), 0 after the stance (stance_shape)
            if tau[i] < 1.0:
                single, cosine = self._sine_view[i], self._cosine_view[i]
                shape = single + self._hump[i] * (3.0 * single * (cosine * cosine) - single)
            lmax = legs._max_length[i]
            climb = climb_y + legs._offset[i] * c * spin  # the shoulder/hip's y'dot
            support = (
                1.0 + self._k_height * (self._held[i] - (y + legs._offset[i] * s)) / lmax
                - self._k_damping * climb / lmax
            )
            lean = (x + legs._offset[i] * c - legs._foot[i]) / lmax  # c_i, in stance only
            lean = _minimum(_maximum(lean, -1.0), 1.0) * (1.0 if legs._contact[i] else 0.0)
            force = (
                self._amplitude[i] * _maximum(support, 0.0) * shape
                + self._k_speed * shape * lean * speed_error
            )
            offset = speed * self._duty[i] / 2 + self._touchdown_offset[i] + self._trim + placement
            # QuadrupedEnv.action_for: the action entries, clipped, as float32
            a[i] = <float>_minimum(
                _maximum((_maximum(force, 0.0) - legs._standing[i]) / legs.max_force, -1.0), 1.0
            )
            a[4 + i] = <float>_minimum(_maximum(offset / legs.max_touchdown_offset, -1.0), 1.0)
        return 0
