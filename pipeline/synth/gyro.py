"""What a camera's gyroscope records on a drawn sortie: the exact attitude's angular velocity
in axes turned by a random mount, sampled at the gyroscope's rate, with an engine's
vibration, white noise and a bias. The truth is the sortie's own."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from pipeline.method.timeline import Segment
from pipeline.synth import sortie
from pipeline.synth.flights import ResolvedFlight


@dataclass(frozen=True, slots=True)
class SyntheticGyro:
    """A gyroscope track of a sortie, on the video's clock.

    Attributes
    ----------
    times_s : ndarray, shape (N,)
        Sample times, seconds.
    gyro_deg_s : ndarray, shape (N, 3)
        Angular velocity in the camera's (mounted) axes, deg/s.
    frame_times_s : ndarray, shape (F,)
        The frames' times, seconds.
    truth : list of Segment
        The sortie's phases, frames.
    spins : int
        Spins flown.
    """

    times_s: npt.NDArray[np.float64]
    gyro_deg_s: npt.NDArray[np.float64]
    frame_times_s: npt.NDArray[np.float64]
    truth: list[Segment]
    spins: int


def camera_gyro(
    flight: ResolvedFlight,
    rate_hz: float = 200.0,
    vibration_deg: float = 0.3,
    noise_deg_s: float = 0.5,
    seed: int = 0,
) -> SyntheticGyro:
    """The gyroscope track of ``flight`` (see the module).

    Parameters
    ----------
    flight : ResolvedFlight
        A drawn sortie (:func:`pipeline.synth.flights.resolve_flight`).
    rate_hz : float
        Samples per second.
    vibration_deg : float
        Amplitude of the engine's vibration (one axis, 15-30 Hz drawn), degrees.
    noise_deg_s : float
        White noise per sample, deg/s; a bias of up to half a deg/s per axis is drawn too.
    seed : int
        Draws the mount, the vibration and the noise.
    """
    if rate_hz <= 0:
        raise ValueError(f"rate_hz must be > 0, got {rate_hz}")
    fps = flight.spec.fps
    kin = sortie.fly(flight.sortie)
    _, camera_to_world = sortie.poses(flight.sortie, kin)
    steps = np.einsum("nji,njk->nik", camera_to_world[:-1], camera_to_world[1:])  # frame i-1 -> i
    per_step = np.degrees([cv2.Rodrigues(r)[0].ravel() for r in steps]) * fps
    rng = np.random.default_rng(seed)
    mount = cv2.Rodrigues(rng.normal(size=3))[0]  # the camera's axes, any way round
    frame_times = np.arange(len(camera_to_world)) / fps
    times = np.arange(0.0, frame_times[-1], 1.0 / rate_hz)
    step_of = np.clip(np.searchsorted(frame_times, times, side="right") - 1, 0, len(per_step) - 1)
    hz, axis = rng.uniform(15, 30), rng.normal(size=3)
    shake = 2 * np.pi * hz * vibration_deg * np.cos(2 * np.pi * hz * times)
    gyro = per_step[step_of] @ mount.T + np.outer(shake, axis / np.linalg.norm(axis))
    gyro += rng.normal(0.0, noise_deg_s, gyro.shape) + rng.uniform(-0.5, 0.5, 3)
    return SyntheticGyro(times, gyro, frame_times, sortie.truth(kin, fps), len(kin.spins))
