"""A periodic record replayed at a varying speed, with its tacho: a test record for computed
order tracking (engine.condition.OrderTracker) made from a simulated steady state.

The record y (one period P of a periodic signal, samples at f_s; e.g. a simulated record over
the pair's hunting period) is played at the speed ratio 1 + a sin(2 pi f_v t), i.e. at the time
tau(t) = t + a / (2 pi f_v) (1 - cos 2 pi f_v t) of the constant-speed record (``warp``), read
between samples from its band-limited (Fourier) interpolation on a grid OVERSAMPLE times finer,
linearly (relative error below (pi f / (OVERSAMPLE f_s))^2 / 2 at a frequency f); white Gaussian
noise at a stated SNR on the RMS of the record is added after. The tacho is one Gaussian pulse
(standard deviation ``width`` revolutions, fixed in angle) per revolution of a member turning at
f_t at the nominal speed: exp(-d^2 / (2 width^2)), d the distance of f_t tau to the nearest
whole number.
"""
import math

import numpy as np

#: Refinement of the Fourier-interpolated grid the record is read from.
OVERSAMPLE = 16


def warp(t, variation, variation_Hz):
    """tau(t): the constant-speed time reached at time t at the speed ratio 1 + a sin(2 pi f_v t)."""
    return t + variation / (2 * math.pi * variation_Hz) * (1 - np.cos(2 * math.pi * variation_Hz * t))


def pulses(turns, width=0.01):
    """A tacho: one Gaussian pulse per whole revolution of ``turns`` (module doc)."""
    d = (np.asarray(turns) + 0.5) % 1.0 - 0.5
    return np.exp(-0.5 * (d / width) ** 2)


def replay(period, rate_Hz, duration_s, tacho_Hz, variation=0.05, variation_Hz=0.5, snr_dB=None, seed=0,
           width=0.01):
    """(x, tacho): ``duration_s`` of the periodic record ``period`` at ``rate_Hz`` replayed at a
    varying speed, and the tacho of a member at ``tacho_Hz`` (module doc)."""
    y = np.asarray(period, dtype=float)
    fine = np.fft.irfft(np.fft.rfft(y), n=OVERSAMPLE * y.size) * OVERSAMPLE
    t = np.arange(int(round(duration_s * rate_Hz))) / rate_Hz
    tau = warp(t, variation, variation_Hz)
    at = (tau * rate_Hz * OVERSAMPLE) % fine.size
    x = np.interp(at, np.arange(fine.size + 1), np.append(fine, fine[0]))
    if snr_dB is not None:
        rms = math.sqrt(np.mean((y - y.mean()) ** 2))
        x = x + np.random.default_rng(seed).normal(0.0, rms * 10 ** (-snr_dB / 20), x.size)
    return x, pulses(tacho_Hz * tau, width)
