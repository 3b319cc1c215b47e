"""The aircraft in view found from the video: a drawn cowling and a turning propeller over
moving ground are masked, the ground is not, and the mask becomes detection rectangles."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from pipeline.app.aircraft import with_aircraft_masked
from pipeline.app.bench import bench_video
from pipeline.cues.aircraft import fixed_regions, mask_rectangles, propeller_disc
from pipeline.io.video import write_video
from pipeline.method.features import detect, static_mask_image
from pipeline.method.params import Params
from pipeline.synth.textures import procedural_texture

W, H = 480, 270


def ground_view(texture: np.ndarray, t: float) -> np.ndarray:
    """The ground as a camera sees it drifting and turning slowly, then faster."""
    angle = 40 * np.sin(t / 5) + (t * 12 if t > 12 else 0)
    m = cv2.getRotationMatrix2D((512.0, 512.0), angle, 1.0)
    m[:, 2] += (60 * np.sin(t / 3), 25 * t % 300 - 150)
    return cv2.warpAffine(texture, m, (1024, 1024))[377:647, 272:752]


def with_aircraft(view: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    out = view.copy()
    cowling = np.zeros((H, W), np.uint8)
    cv2.ellipse(cowling, (240, 300), (300, 80), 0, 180, 360, 255, -1)
    out[cowling > 0] = 35
    cv2.line(out, (40, 250), (440, 250), 120, 3)  # a panel line on the cowling, fixed too
    disc = np.zeros((H, W), np.uint8)
    cv2.circle(disc, (240, 225), 70, 255, -1)
    streaks = out.copy()
    start = rng.uniform(0, 360)
    for blade in (0, 180):  # a two-blade propeller, caught by the shutter at a new angle each frame
        a = start + blade
        cv2.ellipse(streaks, (240, 225), (70, 70), 0, a - 14, a + 14, int(rng.integers(0, 60)), -1)
    out[disc > 0] = (0.4 * out[disc > 0] + 0.6 * streaks[disc > 0]).astype(np.uint8)
    return out, (cowling > 0) | (disc > 0)


def sortie_pairs(with_parts: bool) -> tuple[list[tuple[np.ndarray, np.ndarray]], np.ndarray]:
    texture = cv2.cvtColor(procedural_texture("fields", 4, 1024), cv2.COLOR_BGR2GRAY)
    rng = np.random.default_rng(4)
    pairs, truth = [], np.zeros((H, W), bool)
    for k in range(24):
        t = k * 1.1
        frames = []
        for step in (0.0, 1 / 30):
            view = ground_view(texture, t + step)
            if with_parts:
                view, truth = with_aircraft(view, rng)
            gain = 1.0 + 0.12 * np.sin(k)  # auto-exposure hunting: a gain on the whole picture
            frames.append(np.clip(view * gain, 0, 255).astype(np.uint8))
        pairs.append((frames[0], frames[1]))
    return pairs, truth


def test_a_cowling_and_a_propeller_are_masked_and_the_ground_is_not() -> None:
    pairs, truth = sortie_pairs(with_parts=True)
    found = fixed_regions(pairs)
    assert found.refused is None
    assert found.mask[truth].mean() >= 0.9  # the aircraft
    assert found.mask[~truth].mean() <= 0.08  # the ground (a margin around the parts)
    disc = np.zeros((H, W), np.uint8)
    cv2.circle(disc, (240, 225), 55, 255, -1)
    assert found.propeller[(disc > 0) & ~found.fixed].mean() >= 0.7  # the disc read as new every frame
    # As detection rectangles: keypoints no longer land on the aircraft.
    rects = mask_rectangles(found.mask)
    assert 0 < len(rects) <= 64 and all(0 <= v <= 1 for r in rects for v in r)
    params = Params(static_mask=rects)
    points = detect(pairs[0][1], params).points
    on_aircraft = truth[points[:, 1].astype(int), points[:, 0].astype(int)]
    assert len(points) > 50 and on_aircraft.mean() < 0.02
    unmasked = detect(pairs[0][1], Params()).points
    assert truth[unmasked[:, 1].astype(int), unmasked[:, 0].astype(int)].mean() > 0.05  # they did before
    drawn = static_mask_image(W, H, rects)
    assert drawn is not None and (drawn[truth] == 0).mean() >= 0.9


def slow_blade_pairs() -> tuple[list[tuple[np.ndarray, np.ndarray]], np.ndarray]:
    """A cowling and one blade frozen by a fast shutter, its rate aliased by the frame rate to a
    slow 6 deg a frame: between consecutive frames only the blade's edges are new. The ground
    drifts as in level flight, slowly from one frame to the next."""
    texture = cv2.cvtColor(procedural_texture("fields", 4, 1024), cv2.COLOR_BGR2GRAY)
    rng = np.random.default_rng(11)
    hub, radius = (240, 225), 80
    pairs = []
    for k in range(24):
        start = rng.uniform(0, 360)
        frames = []
        for step in (0, 1):
            view = ground_view(texture, k * 1.1 + step / 150)
            cowling = np.zeros((H, W), np.uint8)
            cv2.ellipse(cowling, (240, 300), (300, 80), 0, 180, 360, 255, -1)
            view[cowling > 0] = 35
            cv2.circle(view, hub, 12, 170, -1)  # the spinner
            cv2.ellipse(view, hub, (radius, radius), 0, start + 6 * step - 9, start + 6 * step + 9, 25, -1)
            frames.append(view)
        pairs.append((frames[0], frames[1]))
    disc = np.zeros((H, W), np.uint8)
    cv2.circle(disc, hub, radius, 255, -1)
    return pairs, (disc > 0) & (cowling == 0)


def test_a_slowly_turning_blade_is_masked_as_its_whole_disc() -> None:
    pairs, disc = slow_blade_pairs()
    found = fixed_regions(pairs)
    assert found.refused is None
    assert found.mask[disc].mean() >= 0.95  # the whole disc about the spinner, not the sectors caught
    aircraft = cv2.dilate((disc | found.fixed).astype(np.uint8), np.ones((21, 21), np.uint8)) > 0
    # Beyond the detector's margin the ground keeps most of its view: a disc placed about the
    # spinner from a few sectors may overreach, but by less than half its own area.
    assert found.mask[~aircraft].sum() <= 0.5 * disc.sum()


def test_the_disc_is_centred_where_the_caught_sectors_point_and_reaches_their_tips() -> None:
    fixed = np.zeros((H, W), bool)
    fixed[225:, :] = True  # a cowling whose top edge the spinner sits on
    sectors = np.zeros((H, W), np.uint8)
    for a in (200, 250, 300):  # three sectors of a disc of radius 90 about (240, 225)
        cv2.ellipse(sectors, (240, 225), (90, 90), 0, a - 8, a + 8, 1, -1)
    disc = propeller_disc(sectors.astype(bool), fixed)
    truth = np.zeros((H, W), np.uint8)
    cv2.circle(truth, (240, 225), 90, 1, -1)
    upper = (truth > 0) & ~fixed
    assert disc[upper].mean() >= 0.97 and disc[~(truth > 0) & ~fixed].mean() <= 0.05
    assert not propeller_disc(sectors.astype(bool), np.zeros((H, W), bool)).any()  # no aircraft: no disc
    far = np.zeros((H, W), bool)
    far[:20, :20] = True
    far[:20, -20:] = True  # what changes at both top corners turns about nothing on the cowling
    assert not propeller_disc(far, fixed).any()


def test_ground_alone_gives_no_mask_and_a_uniform_view_masks_nothing() -> None:
    pairs, _ = sortie_pairs(with_parts=False)
    assert fixed_regions(pairs).share < 0.01
    # A view that keeps its look but has no edge to keep (fog, a calm sea, the sky of a long
    # level flight) gives no keypoints that stay put: nothing there to mask.
    flat = [(np.full((H, W), 90, np.uint8), np.full((H, W), 90, np.uint8))] * 6
    assert fixed_regions(flat).share == 0
    with pytest.raises(ValueError, match="at least 4"):
        fixed_regions(flat[:2])


def test_a_patch_changing_by_its_noise_alone_is_no_propeller() -> None:
    # Fog or a calm sea in a spin: the view changes a lot over the video (spread ~20 grey
    # levels) and by its noise between consecutive frames. A patch whose look varies less over
    # the video (spread ~5) has a higher ratio of the two than the rest, as a disc does, but it
    # changes by one grey level from frame to frame where blades change it by tens.
    rng = np.random.default_rng(8)
    disc = np.zeros((H, W), np.uint8)
    cv2.circle(disc, (300, 120), 45, 255, -1)
    patch = disc > 0
    pairs = []
    for _ in range(24):
        field = cv2.GaussianBlur(rng.normal(0, 1, (H, W)).astype(np.float32), (0, 0), 12)
        view = 120 + 25 * field / field.std()
        view[patch] = 120 + rng.normal(0, 5)
        pair = tuple(np.clip(view + rng.normal(0, 1.0, (H, W)), 0, 255).astype(np.uint8) for _ in range(2))
        pairs.append(pair)
    found = fixed_regions(pairs)  # type: ignore[arg-type]
    assert found.refused is None and found.propeller[patch].mean() < 0.05
    # The same patch with blades through it: new every frame by tens of grey levels.
    spun = [(a, b.copy()) for a, b in pairs]
    for _, b in spun:
        b[patch] = rng.integers(40, 200)
    assert fixed_regions(spun).propeller[patch].mean() > 0.7  # type: ignore[arg-type]


def test_rectangles_cover_runs_and_grow_downward() -> None:
    mask = np.zeros((180, 320), bool)
    mask[120:, :] = True  # a cowling across the bottom third
    mask[:40, :60] = True  # a strut in the top-left corner
    rects = mask_rectangles(mask, cols=16, rows=9)
    assert (0.0, 0.0, 0.1875, 0.2222) in rects and (0.0, 0.6667, 1.0, 1.0) in rects and len(rects) == 2


def flight_video(path: Path, with_parts: bool, frames: int = 150) -> None:
    """A video of the drifting, turning ground, with or without the aircraft in view."""
    texture = cv2.cvtColor(procedural_texture("fields", 4, 1024), cv2.COLOR_BGR2GRAY)
    rng = np.random.default_rng(6)
    out = []
    for k in range(frames):
        view = ground_view(texture, k * 0.2)
        if with_parts:
            view, _ = with_aircraft(view, rng)
        out.append(cv2.cvtColor(view, cv2.COLOR_GRAY2BGR))
    write_video(path, out, 30.0)


def test_an_analysis_finds_the_aircraft_itself_unless_told_otherwise(tmp_path: Path) -> None:
    parts, ground = tmp_path / "parts.mp4", tmp_path / "ground.mp4"
    flight_video(parts, with_parts=True)
    flight_video(ground, with_parts=False)
    params = Params(process_width=W, process_height=H)
    found = with_aircraft_masked(parts, params)
    assert found.static_mask and 0.15 < static_mask_share(found.static_mask) < 0.4  # cowling and disc
    assert with_aircraft_masked(ground, params) == params  # nothing in view: nothing masked
    given = params.with_(static_mask=((0.0, 0.9, 1.0, 1.0),))
    assert with_aircraft_masked(parts, given) is given  # a mask given is used as it is
    off = params.with_(aircraft_mask="off")
    assert with_aircraft_masked(parts, off) is off


def test_the_bench_masks_the_aircraft_as_an_analysis_does(tmp_path: Path) -> None:
    """Unmasked, a propeller reads as rotation: the bench would time and compare a reading no
    user gets (on a sortie with a propeller in view, 88 % of its frames at full rate, not 40 %)."""
    parts, ground = tmp_path / "parts.mp4", tmp_path / "ground.mp4"
    flight_video(parts, with_parts=True, frames=60)
    flight_video(ground, with_parts=False, frames=60)
    params = Params(process_width=W, process_height=H)
    benched = bench_video(parts, params, repeats=1)
    assert benched.aircraft_mask and benched.aircraft_mask == with_aircraft_masked(parts, params).static_mask
    assert bench_video(ground, params, repeats=1).aircraft_mask == ()


def static_mask_share(rects: tuple[tuple[float, float, float, float], ...]) -> float:
    image = static_mask_image(W, H, rects)
    return 0.0 if image is None else float((image == 0).mean())
