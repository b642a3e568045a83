"""The vibration a sensor fixed on the ring or housing measures: planet-pass modulated ring–planet mesh forces.

Model (McFadden & Smith 1985, "An explanation for the asymmetry of the modulation sidebands about the tooth
meshing frequency in epicyclic gear vibration", Proc. IMechE 199(C1):65–70; Inalpolat & Kahraman 2009, "A
theoretical and experimental investigation of modulation sidebands of planetary gear sets", J. Sound Vib.
323:677–696). A sensor at the fixed angle θ_s sees the ring–planet mesh force F_n(t) of planet n through a
transmission path whose gain depends on where the planet is: a window w of the planet's angle relative to the
sensor, largest as the planet passes it and 2π-periodic. With the carrier turning at Ω_c (rad/s, signed about
+z, ring fixed) planet n is at θ_n(t) = ψ_n + Ω_c t and the sensor reads

    s(t) = Σ_n w(θ_n(t) − θ_s) F_n(t)        [N: the part of the mesh forces the path transmits].

F_n(t) are the ring–planet mesh forces of the periodic steady state (period T_m = 1/f_m), extended
periodically. In the stage model the contact points stay where the planets are at t = 0 and nothing in the
dynamics depends on the carrier's angle (axisymmetric ring and supports), so each planet's force is the same
function of time wherever the carrier has carried it; the planet-pass modulation comes from the window, the
phases between the planets from the mesh phasing (:mod:`components.gears.phasing`). With the ring fixed,
f_m = Z_r f_c (f_c = |Ω_c|/2π): one carrier revolution is Z_r mesh periods, s(t) is periodic in T_c = 1/f_c,
and over R whole revolutions its spectrum (:mod:`components.planetary.spectra`) has lines only at the integer
orders p of f_c — the frequencies p f_c — on bins f_c/R apart.

The sideband rules (derived here in the papers' way; tests/test_vibration_signal.py checks them). Write
w(φ) = Σ_k W_k e^{ikφ} and each planet's force F_n(t) = Σ_m A_m e^{2πim(f_m t + γ_n)} with its mesh phase γ_n.
Mesh harmonic m and window harmonic k give the line of frequency (m Z_r + σk) f_c (σ = sgn Ω_c), order
p = m Z_r + σk, with the amplitude of A_m W_k Σ_n e^{i(kψ_n + 2πmγ_n)}. With a fixed ring the natural phasing is
γ_n = frac(γ_1 + σ Z_r ψ_n/2π), so the planet sum is e^{2πimγ_1} Σ_n e^{iσpψ_n}, and

* equally spaced planets (ψ_n = 2π(n − 1)/N): Σ_n e^{ipψ_n} = N if N divides p, else 0: only orders p that are
  multiples of N exist (McFadden & Smith 1985). In-phase meshing (N | Z_r): the mesh harmonics m Z_r with
  sidebands m Z_r ± jN, symmetric; sequentially phased meshing (N ∤ Z_r): the mesh harmonic vanishes unless
  N | m Z_r, and the sidebands sit where m Z_r + k ≡ 0 (mod N), asymmetric about it;
* unequally spaced planets: Σ_n e^{ipψ_n} is in general non-zero at every p: sidebands at every order
  (Inalpolat & Kahraman 2009), unless the spacing has a symmetry of its own (diametrically opposite pairs:
  the odd orders vanish);
* a planet whose force differs from the others' (a pin position error changes its load share) breaks the
  symmetry: its extra force alone has every order p — carrier harmonics p f_c at low frequency and sidebands
  m Z_r + k at every k (Inalpolat & Kahraman 2010, "A dynamic model to predict modulation sidebands of a
  planetary gear set having manufacturing errors", J. Sound Vib. 329:371–393).

The window's harmonics W_k decide how far the sidebands spread; a window with W_k = 0 removes those lines
whatever the planets do (the Hann window of full width W has zeros wherever kW/2π is an integer ≥ 2). The
default :class:`VonMisesWindow` has W_k > 0 at every k.

Sampling. For a clean structure from a simulated steady state, the planets' mesh phases (multiples of T_m/N for
equally spaced planets) must fall on whole integration steps and on whole output samples: both the steps and the
outputs per mesh period multiples of N (:func:`sensor_sampling`; :func:`stage_sensor_signal` refuses a steady
state sampled otherwise). Otherwise each planet's force is integrated and sampled at other points
of its mesh cycle, the harmonics above the output Nyquist frequency fold back differently for each planet, and
lines at the orders the rules exclude appear (5-MW stage, rigid ring: about 1 % of the largest sideband with 128
outputs per period, 2e-12 with 160).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from components.planetary.response import StageResponse
from components.planetary.spectra import amplitude_spectrum, sampling_step
from components.planetary.stage import PlanetaryStage
from gearsym import AnalysisError, ModelError

#: A planet-pass window: w(φ) of the planet's angle relative to the sensor [rad] (arrays in, arrays out).
PlanetPassWindow = Callable[[np.ndarray], np.ndarray]

#: Relative tolerance for "a whole number of samples per mesh period".
WHOLE_TOLERANCE = 1e-6
#: Default floor of the listed lines of a sensor spectrum, as a fraction of its largest line other than the mean.
DEFAULT_FLOOR = 1e-4
#: Samples per mesh period searched above the requested number by :func:`sensor_sampling`.
MAX_SAMPLING_SEARCH = 10_000


def wrapped_angle(angle: np.ndarray) -> np.ndarray:
    """The angle in (−π, π] [rad]."""
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2 * np.pi)


@dataclass(frozen=True)
class VonMisesWindow:
    """w(φ) = exp(κ (cos φ − 1)): 1 as the planet passes the sensor, ½ at φ = ±``half_width`` [rad].

    κ = ln 2 / (1 − cos h). Its harmonics W_k = e^{−κ} I_k(κ) (modified Bessel functions) are all positive,
    so no sideband is removed by the window's shape. Valid for 0 < h ≤ π.
    """

    half_width: float = math.pi / 4

    def __post_init__(self) -> None:
        if not (isinstance(self.half_width, (int, float)) and 0 < self.half_width <= math.pi):
            raise ModelError(f"half_width = {self.half_width!r} rad: the rule is 0 < half_width ≤ π")

    @property
    def concentration(self) -> float:
        """κ [-]."""
        return math.log(2.0) / (1.0 - math.cos(self.half_width))

    def __call__(self, angle: np.ndarray) -> np.ndarray:
        return np.exp(self.concentration * (np.cos(np.asarray(angle, dtype=float)) - 1.0))


@dataclass(frozen=True)
class HannWindow:
    """w(φ) = cos²(πφ/W) for |φ| < W/2, else 0: the planet is seen over the arc ``width`` W [rad], 0 < W ≤ 2π.

    W = 2π gives ½(1 + cos φ), whose only harmonics are k = 0, ±1. Its harmonics vanish where kW/2π is an
    integer ≥ 2 (the zeros of the Hann window's transform).
    """

    width: float = math.pi

    def __post_init__(self) -> None:
        if not (isinstance(self.width, (int, float)) and 0 < self.width <= 2 * math.pi):
            raise ModelError(f"width = {self.width!r} rad: the rule is 0 < width ≤ 2π")

    def __call__(self, angle: np.ndarray) -> np.ndarray:
        phi = wrapped_angle(angle)
        return np.where(np.abs(phi) < self.width / 2, np.cos(np.pi * phi / self.width) ** 2, 0.0)


@dataclass(frozen=True)
class SpectralLine:
    """One line of a sensor spectrum: frequency [Hz], order of the carrier frequency [-], amplitude [N]."""

    frequency_hz: float
    order: float
    amplitude: float

    def record(self) -> dict[str, float]:
        """As plain data."""
        return {"frequency_hz": self.frequency_hz, "order": self.order, "amplitude_N": self.amplitude}


@dataclass(frozen=True)
class SidebandPattern:
    """The sideband structure of a sensor spectrum above a floor (module docstring, the sideband rules).

    ``sidebands``: per mesh harmonic m, the k of the lines at orders m Z_r + k above the floor; ``off_rule_orders``:
    the orders p of lines above the floor that N does not divide (none for N equally spaced, identical planets);
    ``strongest_order`` and ``strongest_amplitude`` [N]: the largest line other than the mean.
    """

    planets: int
    ring_teeth: int
    relative_floor: float
    sidebands: dict[int, list[int]]
    off_rule_orders: list[int]
    strongest_order: int
    strongest_amplitude: float

    @property
    def in_phase(self) -> bool:
        """True if N divides Z_r: the planets' meshes are in phase (else sequentially phased)."""
        return self.ring_teeth % self.planets == 0

    def mesh_harmonic_present(self, harmonic: int) -> bool:
        """True if the line at the order m Z_r of mesh harmonic m = ``harmonic`` stands above the floor."""
        return 0 in self.sidebands.get(harmonic, [])

    def record(self) -> dict:
        """As plain data (the sidebands keyed by the mesh harmonic's order m Z_r)."""
        return {"planets": self.planets, "ring_teeth": self.ring_teeth, "in_phase": self.in_phase,
                "relative_floor": self.relative_floor,
                "sidebands": {str(m * self.ring_teeth): k for m, k in self.sidebands.items()},
                "off_rule_orders": self.off_rule_orders, "strongest_order": self.strongest_order,
                "strongest_amplitude_N": self.strongest_amplitude}


@dataclass(frozen=True)
class SensorSpectrum:
    """The amplitude spectrum of a sensor signal: ``amplitudes`` [N] at ``frequencies`` [Hz] = ``orders`` × f_c."""

    frequencies: np.ndarray
    orders: np.ndarray
    amplitudes: np.ndarray
    carrier_frequency: float
    mesh_frequency: float
    ring_teeth: int
    planets: int

    def amplitude_at_order(self, order: int) -> float:
        """The amplitude [N] of the line at the integer order p of the carrier frequency."""
        index = int(np.argmin(np.abs(self.orders - order)))
        if abs(self.orders[index] - order) > WHOLE_TOLERANCE:
            raise AnalysisError(f"order {order} is outside the spectrum (orders 0 … {self.orders[-1]:g})")
        return float(self.amplitudes[index])

    def lines(self, relative_floor: float = DEFAULT_FLOOR, include_mean: bool = False) -> list[SpectralLine]:
        """The lines above ``relative_floor`` × the largest line other than the mean, in order of frequency."""
        if not 0 <= relative_floor < 1:
            raise AnalysisError(f"relative_floor = {relative_floor!r}: the rule is 0 ≤ relative_floor < 1")
        largest = float(self.amplitudes[1:].max())
        first = 0 if include_mean else 1
        return [SpectralLine(float(self.frequencies[i]), float(self.orders[i]), float(self.amplitudes[i]))
                for i in range(first, len(self.amplitudes)) if self.amplitudes[i] > relative_floor * largest]

    def sidebands(self, harmonic: int, span: int) -> list[SpectralLine]:
        """The lines at the orders m Z_r + k, k = −span … span, about mesh harmonic m = ``harmonic``."""
        centre = harmonic * self.ring_teeth
        return [SpectralLine(float((centre + k) * self.carrier_frequency), float(centre + k),
                             self.amplitude_at_order(centre + k)) for k in range(-span, span + 1) if centre + k >= 0]

    def sideband_pattern(self, relative_floor: float = DEFAULT_FLOOR, harmonics: int = 2, span: int | None = None) -> SidebandPattern:
        """Which lines stand above ``relative_floor`` × the largest near the mesh harmonics m = 1 … ``harmonics``
        (orders m Z_r + k, |k| ≤ ``span``, default 2N) and which of all the lines break the equal-spacing rule N | p."""
        span = 2 * self.planets if span is None else span
        largest = float(self.amplitudes[1:].max())
        top = int(round(self.orders[-1]))
        present = {m: [k for k in range(-span, span + 1)
                       if 0 < m * self.ring_teeth + k <= top
                       and self.amplitude_at_order(m * self.ring_teeth + k) > relative_floor * largest]
                   for m in range(1, harmonics + 1)}
        lines = self.lines(relative_floor)
        off_rule = sorted({int(round(line.order)) for line in lines if round(line.order) % self.planets})
        strongest = max(lines, key=lambda line: line.amplitude)
        return SidebandPattern(self.planets, self.ring_teeth, relative_floor, present, off_rule,
                               int(round(strongest.order)), strongest.amplitude)

    def summary(self, relative_floor: float = DEFAULT_FLOOR) -> dict:
        """JSON-ready: the frequencies of the stage, the floor, and the lines above it."""
        return {
            "carrier_frequency_hz": self.carrier_frequency,
            "mesh_frequency_hz": self.mesh_frequency,
            "ring_teeth": self.ring_teeth,
            "planets": self.planets,
            "relative_floor": relative_floor,
            "floor_N": relative_floor * float(self.amplitudes[1:].max()),
            "lines": [line.record() for line in self.lines(relative_floor)],
        }


@dataclass(frozen=True)
class SensorSignal:
    """The sensed signal s(t) [N] over whole carrier revolutions and each planet's windowed force (times × planets)."""

    times: np.ndarray
    signal: np.ndarray
    contributions: np.ndarray
    window: np.ndarray
    carrier_speed: float
    ring_teeth: int
    sensor_angle: float

    @property
    def carrier_frequency(self) -> float:
        """f_c = |Ω_c|/2π [Hz]."""
        return abs(self.carrier_speed) / (2 * math.pi)

    @property
    def mesh_frequency(self) -> float:
        """f_m = Z_r f_c [Hz]."""
        return self.ring_teeth * self.carrier_frequency

    def spectrum(self) -> SensorSpectrum:
        """Its amplitude spectrum, in Hz and in orders of the carrier frequency."""
        spectrum = amplitude_spectrum(self.times, self.signal, ["sensor"], "N", fundamental=self.mesh_frequency)
        return SensorSpectrum(spectrum.frequencies, spectrum.frequencies / self.carrier_frequency,
                              spectrum.amplitudes[:, 0], self.carrier_frequency, self.mesh_frequency, self.ring_teeth,
                              self.contributions.shape[1])


def sensor_signal(
    times: np.ndarray,
    forces: np.ndarray,
    planet_angles: Sequence[float],
    carrier_speed: float,
    ring_teeth: int,
    *,
    sensor_angle: float = 0.0,
    revolutions: int = 1,
    window: PlanetPassWindow | None = None,
) -> SensorSignal:
    """s(t) = Σ_n w(ψ_n + Ω_c t − θ_s) F_n(t) over ``revolutions`` carrier revolutions (module docstring).

    ``times`` [s] and ``forces`` [N] (times × planets): the ring–planet mesh forces over whole mesh periods
    T_m = 2π/(Z_r |Ω_c|), uniformly sampled a whole number of times per period (the steady state's outputs);
    ``planet_angles`` ψ_n [rad]; ``carrier_speed`` Ω_c [rad/s] signed about +z; ``ring_teeth`` Z_r;
    ``sensor_angle`` θ_s [rad]; ``window``: default :class:`VonMisesWindow`.
    """
    forces = np.asarray(forces, dtype=float)
    angles = np.asarray(planet_angles, dtype=float)
    if forces.ndim != 2 or forces.shape != (len(times), angles.size):
        raise AnalysisError(f"forces of shape {forces.shape} must be {len(times)} times × {angles.size} planets")
    if not (isinstance(carrier_speed, (int, float)) and math.isfinite(carrier_speed) and carrier_speed != 0):
        raise ModelError(f"carrier_speed = {carrier_speed!r} rad/s: the rule is a finite, non-zero speed")
    if isinstance(ring_teeth, bool) or not isinstance(ring_teeth, (int, np.integer)) or ring_teeth < 1:
        raise ModelError(f"ring_teeth = {ring_teeth!r}: the rule is an integer ≥ 1")
    if isinstance(revolutions, bool) or not isinstance(revolutions, (int, np.integer)) or revolutions < 1:
        raise ModelError(f"revolutions = {revolutions!r}: the rule is an integer ≥ 1")
    if not math.isfinite(sensor_angle):
        raise ModelError(f"sensor_angle = {sensor_angle!r} rad: the rule is a finite angle")
    step = sampling_step(times)
    period = 2 * math.pi / (ring_teeth * abs(carrier_speed))
    per_period = period / step
    if abs(per_period - round(per_period)) > WHOLE_TOLERANCE * per_period or len(times) % round(per_period):
        raise AnalysisError(
            f"the mesh forces must cover whole mesh periods T_m = {period:.6g} s sampled a whole number of times per"
            f" period: {len(times)} samples of {step:.6g} s are {len(times) * step / period:.6g} periods of"
            f" {per_period:.6g} samples"
        )
    count = revolutions * ring_teeth * round(per_period)
    t = times[0] + step * np.arange(count)
    extended = forces[np.arange(count) % len(times)]
    window = window or VonMisesWindow()
    gains = window(angles[None, :] + carrier_speed * t[:, None] - sensor_angle)
    contributions = gains * extended
    return SensorSignal(t, contributions.sum(axis=1), contributions, gains, float(carrier_speed), int(ring_teeth),
                        float(sensor_angle))


def stage_sensor_signal(
    stage: PlanetaryStage,
    response: StageResponse,
    *,
    values: Mapping[str, float] | None = None,
    sensor_angle: float = 0.0,
    revolutions: int = 1,
    window: PlanetPassWindow | None = None,
) -> SensorSignal:
    """The sensor signal of a stage's steady state (:func:`components.planetary.response.stage_response`).

    ``values``: the parameter values of the response (the carrier speed). The stage needs [gears] (Z_r) and
    [operating] (Ω_c).
    """
    spec = stage.spec
    if spec.gears is None or spec.operating is None:
        raise ModelError(f"{spec.name}: the sensor signal needs [gears] (the ring's teeth) and [operating] (the carrier speed)")
    speed = float((values or {}).get("operating.carrier_speed", spec.operating.carrier_speed))
    period = 1.0 / stage.mesh_frequency(values)
    samples = round(period / sampling_step(response.times))
    steps = response.response.info.get("steps_per_period")
    for name, count in (("outputs_per_period", samples), ("steps_per_period", steps)):
        if count is not None and not phases_on_samples(stage, int(count)):
            raise AnalysisError(
                f"{name} = {count}: the sensor signal needs every planet's mesh phase on a whole sample of the"
                f" steady state (module docstring, Sampling), else lines leak into the orders the sideband rules"
                f" exclude; use a multiple of {sensor_sampling(stage, 1)}, e.g. outputs_per_period ="
                f" {sensor_sampling(stage, samples)}")
    return sensor_signal(response.times, response.forces["ring_planet"], stage.planet_angles, speed,
                         spec.gears.ring.teeth, sensor_angle=sensor_angle, revolutions=revolutions, window=window)


def phases_on_samples(stage: PlanetaryStage, samples_per_period: int) -> bool:
    """True if ``samples_per_period`` S puts every planet's sun- and ring-mesh phase on a whole sample:
    S (γ_n − γ_1) is an integer for every planet n and both mesh types (:mod:`components.gears.phasing`)."""
    if stage.phases is None:
        return True
    for gamma in (stage.phases.sun, stage.phases.ring):
        shifts = samples_per_period * (np.asarray(gamma) - gamma[0])
        if np.abs(shifts - np.round(shifts)).max() > WHOLE_TOLERANCE * max(samples_per_period, 1):
            return False
    return True


def sensor_sampling(stage: PlanetaryStage, at_least: int = 128) -> int:
    """The smallest number of samples per mesh period ≥ ``at_least`` that puts every planet's mesh phases on whole
    samples (:func:`phases_on_samples`): a multiple of N for equally spaced planets."""
    if isinstance(at_least, bool) or not isinstance(at_least, (int, np.integer)) or at_least < 1:
        raise ModelError(f"at_least = {at_least!r}: the rule is an integer ≥ 1")
    for samples in range(int(at_least), int(at_least) + MAX_SAMPLING_SEARCH):
        if phases_on_samples(stage, samples):
            return samples
    raise AnalysisError(f"no number of samples per mesh period in {at_least} … {at_least + MAX_SAMPLING_SEARCH - 1}"
                        " puts the planets' mesh phases on whole samples")
