import { describe, expect, test } from "vitest";
import { formatBytes, formatClock, formatDuration, formatOffset, formatScore, frameLabel, framesIn, frameToMs, msToFrame, parsePosition } from "../../frontend/src/lib/format";

const ntsc = { num: 30000, den: 1001 };

describe("frame and time", () => {
  test("frame start times follow the server's round-half-up rule", () => {
    // Known answers of pipeline.timeline.frame_to_ms.
    expect(frameToMs(0, { num: 30, den: 1 })).toBe(0);
    expect(frameToMs(1, { num: 30, den: 1 })).toBe(33);
    expect(frameToMs(2, { num: 30, den: 1 })).toBe(67);
    expect(frameToMs(1, ntsc)).toBe(33);
    expect(frameToMs(1234, { num: 30, den: 1 })).toBe(41133);
    expect(frameToMs(3, { num: 25, den: 1 })).toBe(120);
  });

  test("frame -> ms -> frame returns the frame for common rates", () => {
    for (const rate of [ntsc, { num: 25, den: 1 }, { num: 60, den: 1 }, { num: 24000, den: 1001 }, { num: 50, den: 1 }]) {
      for (let frame = 0; frame < 200_000; frame += 997) expect(msToFrame(frameToMs(frame, rate), rate)).toBe(frame);
    }
  });

  test("one second is a whole number of frames", () => {
    expect(framesIn(1, { num: 30, den: 1 })).toBe(30);
    expect(framesIn(1, ntsc)).toBe(30);
    expect(framesIn(1, { num: 25, den: 1 })).toBe(25);
  });
});

describe("text", () => {
  test("clock shows minutes, seconds and hundredths, hours when needed", () => {
    expect(formatClock(41133)).toBe("00:41.13");
    expect(formatClock(0)).toBe("00:00.00");
    expect(formatClock(61_005)).toBe("01:01.00");
    expect(formatClock(3_723_456)).toBe("1:02:03.45");
    expect(formatClock(-233)).toBe("-00:00.23");
  });

  test("frame label joins frame and time", () => {
    expect(frameLabel(1234, { num: 30, den: 1 })).toBe("f 1234 · 00:41.13");
  });

  test("offsets are signed, in frames and ms", () => {
    expect(formatOffset(7, 233)).toBe("+7 frames / +233 ms");
    expect(formatOffset(-1, -33)).toBe("-1 frame / -33 ms");
    expect(formatOffset(0, 0)).toBe("0 frames / 0 ms");
  });

  test("scores, durations and sizes", () => {
    expect(formatScore(0.91234)).toBe("0.912");
    expect(formatScore(null)).toBe("–");
    expect(formatScore(Number.NaN)).toBe("–");
    expect(formatDuration(12.34)).toBe("12.3 s");
    expect(formatDuration(245)).toBe("4 min 05 s");
    expect(formatDuration(undefined)).toBe("–");
    expect(formatBytes(999)).toBe("999 B");
    expect(formatBytes(12_400_000)).toBe("12.4 MB");
  });
});

describe("the go-to box", () => {
  const ntsc = { num: 30000, den: 1001 };
  test("reads a frame, seconds or a clock time, and refuses what is not in the video", () => {
    expect(parsePosition("1234", ntsc, 5000)).toBe(1234);
    expect(parsePosition(" f 12 ", ntsc, 5000)).toBe(12);
    expect(parsePosition("41.1 s", ntsc, 5000)).toBe(msToFrame(41100, ntsc));
    expect(parsePosition("41.13", ntsc, 5000)).toBe(msToFrame(41130, ntsc));
    expect(parsePosition("1:02.5", ntsc, 5000)).toBe(msToFrame(62500, ntsc));
    expect(parsePosition("0:01:02.5", ntsc, 5000)).toBe(msToFrame(62500, ntsc));
    expect(parsePosition("5000", ntsc, 5000)).toBeNull(); // past the last frame
    expect(parsePosition("spin", ntsc, 5000)).toBeNull();
    expect(parsePosition("", ntsc, 5000)).toBeNull();
  });
});
