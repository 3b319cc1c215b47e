"""Video files: probe, threaded decoding, random access, writing, and each kind of bad file."""

from __future__ import annotations

import wave
from fractions import Fraction
from pathlib import Path

import av
import numpy as np
import pytest

from pipeline.io.video import VideoError, container_of, iter_grey, probe, read_frame, to_grey, write_video


def test_probe_reads_the_metadata(short_spin) -> None:
    info = probe(short_spin.video)
    assert (info.width, info.height, info.codec) == (320, 180, "h264")
    assert info.fps == Fraction(30)
    assert info.frame_count == short_spin.scenario.flight.frame_count
    assert info.duration_s == pytest.approx(info.frame_count / 30)
    assert info.to_dict()["fps_num"] == 30


def test_threaded_and_plain_decoding_give_the_same_frames(tiny_video: Path) -> None:
    threaded = list(iter_grey(tiny_video, 160, 90))
    plain = list(iter_grey(tiny_video, 160, 90, threaded=False))
    assert len(threaded) == probe(tiny_video).frame_count
    assert threaded[0].shape == (90, 160) and threaded[0].dtype == np.uint8
    assert all(np.array_equal(a, b) for a, b in zip(threaded, plain, strict=True))
    part = list(iter_grey(tiny_video, 160, 90, start_frame=10, end_frame=20))
    assert len(part) == 10 and np.array_equal(part[0], plain[10])


def test_closing_the_iterator_early_stops_the_decoder(tiny_video: Path) -> None:
    import threading

    frames = iter_grey(tiny_video, 160, 90)
    next(frames)
    frames.close()
    assert not any(t.name == "spinphase-decode" and t.is_alive() for t in threading.enumerate())


def test_random_access_returns_the_decoded_frame(tiny_video: Path) -> None:
    plain = list(iter_grey(tiny_video, 320, 180, threaded=False))
    for index in (0, 1, 37, len(plain) - 1):
        bgr = read_frame(tiny_video, index)
        assert bgr.shape == (180, 320, 3)
        # The grey of the BGR conversion differs from the Y plane only by rounding.
        diff = np.abs(to_grey(bgr, 320, 180).astype(int) - plain[index].astype(int))
        assert diff.mean() < 1.5, index
    with pytest.raises(VideoError, match="past the end"):
        read_frame(tiny_video, len(plain) + 5)


def test_write_video_round_trip(tmp_path: Path) -> None:
    frames = [np.full((64, 96, 3), 40 * i, np.uint8) for i in range(6)]
    assert write_video(tmp_path / "g.mp4", frames, Fraction(25)) == 6
    got = list(iter_grey(tmp_path / "g.mp4", 96, 64))
    assert len(got) == 6
    assert [round(float(g.mean()) / 40) for g in got] == [0, 1, 2, 3, 4, 5]  # full range restored
    assert not list(tmp_path.glob(".*partial*"))


def test_a_missing_file(tmp_path: Path) -> None:
    with pytest.raises(VideoError, match="no such file"):
        probe(tmp_path / "none.mp4")
    with pytest.raises(VideoError, match="not a file"):
        probe(tmp_path)


def test_a_text_file_is_not_a_video(tmp_path: Path) -> None:
    path = tmp_path / "notes.mp4"
    path.write_text("this is not a video\n" * 50)
    with pytest.raises(VideoError, match="not a video file"):
        probe(path)


def test_audio_only_has_no_video_stream(tmp_path: Path) -> None:
    path = tmp_path / "sound.wav"
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(8000)
        w.writeframes(b"\x00\x00" * 8000)
    with pytest.raises(VideoError, match="not a video file in a container SpinPhase reads"):
        probe(path)  # a WAV is refused by its signature, before a demuxer runs


def test_a_video_with_no_frames(tmp_path: Path) -> None:
    path = tmp_path / "empty.mkv"
    with av.open(str(path), "w") as container:
        stream = container.add_stream("libx264", rate=30)
        stream.width, stream.height, stream.pix_fmt = 64, 64, "yuv420p"
        container.start_encoding()  # header only
    assert path.stat().st_size > 0
    with pytest.raises(VideoError, match=r"no frames|ends before any video data"):
        probe(path)
    empty = tmp_path / "zero.mp4"
    empty.write_bytes(b"")
    with pytest.raises(VideoError, match=r"ends before any video data|not a video"):
        probe(empty)


def test_a_truncated_video(tiny_video: Path, tmp_path: Path) -> None:
    path = tmp_path / "cut.mp4"
    path.write_bytes(tiny_video.read_bytes()[:2000])
    with pytest.raises(VideoError):
        probe(path)


def test_the_frame_reader_is_exact_in_any_order(tiny_video: Path) -> None:
    from pipeline.io.video import FrameReader

    plain = [np.asarray(f) for f in iter_grey(tiny_video, 320, 180, threaded=False)]
    order = [0, 1, 2, 150, 151, 61, 60, 59, 200, 5, len(plain) - 1, 3]
    with FrameReader(tiny_video) as reader:
        assert reader.frame_count == len(plain)
        for index in order:
            grey = to_grey(reader.read(index), 320, 180).astype(int)
            errors = [np.abs(grey - p.astype(int)).mean() for p in plain[max(0, index - 2) : index + 3]]
            best = int(np.argmin(errors)) + max(0, index - 2)
            assert best == index, (index, best)  # exactly this frame, not a neighbour
        with pytest.raises(VideoError, match="outside"):
            reader.read(len(plain))


@pytest.mark.parametrize(
    "name,text",
    [
        (
            "playlist.mp4",
            "#EXTM3U\n#EXT-X-TARGETDURATION:10\n#EXTINF:10,\nfile:///etc/passwd\n#EXT-X-ENDLIST\n",
        ),
        ("concat.mp4", "ffconcat version 1.0\nfile '/etc/passwd'\n"),
        ("subtitles.mkv", "1\n00:00:00,000 --> 00:00:01,000\nhello\n"),
    ],
)
def test_playlists_and_text_demuxers_are_never_opened(tmp_path: Path, name: str, text: str) -> None:
    # FFmpeg's own probing picks HLS, concat or subtitle demuxers for these, which open the
    # files or URLs named inside: a container is chosen from the signature and forced.
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(VideoError, match="not a video file in a container SpinPhase reads"):
        probe(path)


def test_camera_containers_are_recognised_by_their_signature() -> None:
    assert container_of(b"\x00\x00\x00\x18ftypmp42" + bytes(400)) == "mov"
    assert container_of(b"\x00\x00\x00\x08wide" + bytes(400)) == "mov"
    assert container_of(b"\x1a\x45\xdf\xa3" + bytes(400)) == "matroska"
    assert container_of(b"RIFF\x00\x00\x00\x00AVI LIST" + bytes(400)) == "avi"
    ts = bytearray(600)
    ts[0] = ts[188] = ts[376] = 0x47
    assert container_of(bytes(ts)) == "mpegts"
    assert container_of(b"#EXTM3U\n" + bytes(400)) is None
    assert container_of(b"RIFF\x00\x00\x00\x00WAVEfmt " + bytes(400)) is None


def test_decoding_without_deblocking_changes_only_the_block_edges(tiny_video: Path) -> None:
    full = list(iter_grey(tiny_video, 320, 180, threaded=False))
    for skip in ("bidir", "all"):
        rough = list(iter_grey(tiny_video, 320, 180, threaded=False, skip_loop_filter=skip))
        assert len(rough) == len(full)
        diffs = [np.abs(a.astype(int) - b.astype(int)) for a, b in zip(full, rough, strict=True)]
        # The filter was left out (some frame differs) and what it smooths is a few grey levels.
        assert any(d.any() for d in diffs), skip
        assert max(float(d.mean()) for d in diffs) < 2.0, skip
    # Left out on B-frames only, the frames others are predicted from decode as in full.
    bidir = list(iter_grey(tiny_video, 320, 180, threaded=False, skip_loop_filter="bidir"))
    with av.open(str(tiny_video)) as container:
        kinds = [frame.pict_type for frame in container.decode(video=0)]
    b_frame = av.video.frame.PictureType.B
    for kind, a, b in zip(kinds, full, bidir, strict=True):
        if kind != b_frame:
            assert np.array_equal(a, b)


def test_an_unknown_deblocking_setting_is_refused(tiny_video: Path) -> None:
    with pytest.raises(VideoError, match="skip_loop_filter must be one of none, bidir, nokey, all"):
        next(iter_grey(tiny_video, 160, 90, threaded=False, skip_loop_filter="some"))
