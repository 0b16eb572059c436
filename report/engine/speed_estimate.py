"""The driving speed of a constant-speed record refined from the record itself (no tacho): the
maximiser of the harmonic-summed periodogram of the mesh harmonics over a band about the stated
speed (Quinn & Thomson 1991, "Estimating the frequency of a periodic function", Biometrika 78(1)).

For a candidate driving speed f (mesh frequency z f, z the driving member's teeth) the record x_n
(its mean removed, Hann window w_n, the first MAX_SAMPLES samples) gives
S(f) = sum_{h=1..H} |sum_n w_n x_n exp(-2 pi i h z f n / f_s)|^2, the mesh harmonics h z f below
0.45 f_s, at most MESH_HARMONICS. S is evaluated on a grid over
[f_stated (1 - tolerance), f_stated (1 + tolerance)], widened by two main lobes each side, of
GRID_OVERSAMPLING points per main lobe of the H-th harmonic (f_s / (T z H) wide in f): for each
harmonic a chirp z-transform on the unit circle (Rabiner, Schafer & Rader 1969, "The chirp
z-transform algorithm", IEEE Trans. Audio Electroacoust. 17(2); scipy.signal.ZoomFFT, whose
chirp is an exponential of a real phase: scipy's general czt raises w to k^2/2, 90 % of the
refinement's time). The estimate is the vertex of the parabola through
log S at the grid's maximum and its two neighbours; a stated speed within KEEP grid steps of it
is kept (it agrees within the search's resolution: a record of whole revolutions at the stated
speed keeps them all). No mesh line stands out (refused: StudyError) when the peak's
prominence, S over H times the noise floor (the median of the record's windowed periodogram
|X_k|^2 over all its bins over ln 2: the mean of the exponential whose median it is), is below
the level white noise alone exceeds with probability FALSE_ALARM somewhere in the band: for M
independent candidates (one per main lobe) each a Gamma(H, 1) / H, the level q with
M Q(H, H q) = FALSE_ALARM (Q the regularised upper incomplete gamma function; after Fisher's
test of a periodogram's largest ordinate); or when the peak is at the band's edge.
"""
import math

import numpy as np

from gearfault.engine.keys import StudyError

#: default and allowed range of the stated speed's tolerance (percent; 0: the stated speed is exact)
TOLERANCE_PERCENT, TOLERANCE_RANGE = 2.0, (0.0, 10.0)
MESH_HARMONICS = 20
MAX_SAMPLES = 2 ** 18
GRID_OVERSAMPLING = 8
FALSE_ALARM = 1e-3
KEEP = 0.25


def check_tolerance(percent):
    """percent as a float; StudyError outside TOLERANCE_RANGE."""
    lo, hi = TOLERANCE_RANGE
    if isinstance(percent, bool) or not isinstance(percent, (int, float)) or not lo <= percent <= hi:
        raise StudyError(f"--speed-tolerance-percent = {percent!r}: must be a number in [{lo:g}, {hi:g}] %",
                         value=percent)
    return float(percent)


def harmonic_sum(x, rate_Hz, teeth, low_Hz, high_Hz, points):
    """(speeds, S): the harmonic-summed periodogram (module doc) at ``points`` driving speeds
    spaced evenly over [low_Hz, high_Hz]."""
    from scipy import signal as sp
    y = _windowed(x)
    harmonics = mesh_harmonics(rate_Hz, teeth, high_Hz)
    total = np.zeros(points)
    for h in range(1, harmonics + 1):
        band = [h * teeth * low_Hz, h * teeth * high_Hz]
        total += np.abs(sp.ZoomFFT(y.size, band, points, fs=rate_Hz, endpoint=True)(y)) ** 2
    return low_Hz + (high_Hz - low_Hz) / (points - 1) * np.arange(points), total


def mesh_harmonics(rate_Hz, teeth, speed_Hz):
    """H: the mesh harmonics of the driving speed speed_Hz below 0.45 f_s, 1 to MESH_HARMONICS."""
    return max(1, min(MESH_HARMONICS, int(0.45 * rate_Hz / (teeth * speed_Hz))))


def _windowed(x):
    """The first MAX_SAMPLES samples of x, their mean removed, times the Hann window."""
    from scipy import signal as sp
    x = np.asarray(x, dtype=float)[:MAX_SAMPLES]
    return (x - x.mean()) * sp.windows.hann(x.size, sym=False)


def refine(x, rate_Hz, speed_Hz, teeth, tolerance_percent=TOLERANCE_PERCENT):
    """{"stated_Hz", "refined_Hz", "tolerance_percent", "prominence", "kept"}: the driving speed of the
    record x (module doc) within tolerance_percent of the stated speed_Hz, the driving member of
    ``teeth`` teeth; tolerance 0: the stated speed, not refined. StudyError when no mesh line
    stands out in the band."""
    tolerance = check_tolerance(tolerance_percent) / 100
    out = {"stated_Hz": float(speed_Hz), "refined_Hz": float(speed_Hz), "tolerance_percent": 100 * tolerance,
           "prominence": None, "kept": True}
    if tolerance == 0:
        return out
    n = min(np.size(x), MAX_SAMPLES)
    harmonics = mesh_harmonics(rate_Hz, teeth, speed_Hz * (1 + tolerance))
    lobe = 2 * rate_Hz / (n * teeth * harmonics)          # the Hann main lobe's half-width, in driving speed
    low, high = speed_Hz * (1 - tolerance) - 2 * lobe, speed_Hz * (1 + tolerance) + 2 * lobe
    harmonics = mesh_harmonics(rate_Hz, teeth, high)      # those harmonic_sum sums
    points = int(math.ceil(GRID_OVERSAMPLING * (high - low) / lobe)) + 1
    speeds, S = harmonic_sum(x, rate_Hz, teeth, low, high, points)
    i = int(np.argmax(S))
    from scipy.special import gammainccinv
    floor = np.median(np.abs(np.fft.rfft(_windowed(x))) ** 2) / math.log(2)
    prominence = float(S[i] / max(harmonics * floor, 1e-300))
    level = float(gammainccinv(harmonics, FALSE_ALARM * GRID_OVERSAMPLING / points)) / harmonics
    if prominence < level or not 0 < i < points - 1:
        edge = "" if 0 < i < points - 1 else ", at the band's edge"
        raise StudyError(f"--speed-tolerance-percent = {100 * tolerance:g}: no mesh line stands out within it of "
                         f"--speed-Hz = {speed_Hz:g} (mesh {teeth * speed_Hz:.6g} Hz; peak {prominence:.3g} times its "
                         f"value for the record's noise floor, at least {level:.3g}{edge}): widen the tolerance, "
                         f"check the speed and teeth, or give a tacho", value=speed_Hz)
    la, lb, lc = np.log(S[i - 1:i + 2])
    shift = 0.5 * (la - lc) / (la - 2 * lb + lc)
    step = speeds[1] - speeds[0]
    refined = float(speeds[i] + shift * step)
    kept = bool(abs(refined - speed_Hz) <= KEEP * step)
    out.update(refined_Hz=float(speed_Hz) if kept else refined, prominence=prominence, kept=kept)
    return out
