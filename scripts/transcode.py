"""Re-encode a video at another size, codec and bit depth, as an action camera would have
written it (e.g. 4K HEVC 10-bit from a synthetic 1080p spin), for ``spinphase bench``; its keyframes
are exactly ``--keyframe-s`` apart, whatever the source's were.

    python scripts/transcode.py IN OUT [--width 3840 --height 2160 --codec libx265
        --pix-fmt yuv420p10le --crf 24 --keyframe-s 1]
"""

from __future__ import annotations

import argparse
from fractions import Fraction
from pathlib import Path

import av
from av.video.frame import PictureType


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("source", type=Path)
    parser.add_argument("target", type=Path)
    parser.add_argument("--width", type=int, default=3840)
    parser.add_argument("--height", type=int, default=2160)
    parser.add_argument("--codec", default="libx265")
    parser.add_argument("--pix-fmt", default="yuv420p10le")
    parser.add_argument("--crf", type=int, default=24)
    parser.add_argument("--keyframe-s", type=float, default=1.0)
    args = parser.parse_args()
    if args.target.exists():
        raise SystemExit(f"{args.target} exists: not overwritten")
    partial = args.target.with_name(f".{args.target.name}.partial{args.target.suffix}")
    with av.open(str(args.source)) as src, av.open(str(partial), "w") as out:
        stream_in = src.streams.video[0]
        rate = Fraction(stream_in.average_rate or 30)
        stream = out.add_stream(args.codec, rate=rate)
        stream.width, stream.height, stream.pix_fmt = args.width, args.height, args.pix_fmt
        gop = max(1, round(float(rate) * args.keyframe_s))
        if args.codec == "libx265":
            stream.options = {
                "crf": str(args.crf),
                "preset": "ultrafast",
                "x265-params": f"keyint={gop}:log-level=error",
            }
        else:
            # x264's own keyint, with no scene-cut keyframes between.
            stream.options = {
                "crf": str(args.crf),
                "preset": "veryfast",
                "x264-params": f"keyint={gop}:min-keyint={gop}:scenecut=0",
            }
        frames = 0
        for frame in src.decode(stream_in):
            scaled = frame.reformat(width=args.width, height=args.height, format=args.pix_fmt)
            scaled.pts, scaled.time_base = frames, 1 / rate  # one tick a frame, from 0
            # A decoded frame keeps its picture type, and an encoder makes every I it is given
            # a keyframe: the source's keyframes would stay, whatever the interval asked for.
            scaled.pict_type = PictureType.NONE
            for packet in stream.encode(scaled):
                out.mux(packet)
            frames += 1
        for packet in stream.encode():
            out.mux(packet)
    partial.replace(args.target)
    print(f"{frames} frames at {args.width}x{args.height} {args.codec} {args.pix_fmt} -> {args.target}")


if __name__ == "__main__":
    main()
