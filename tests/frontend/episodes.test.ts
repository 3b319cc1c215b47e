import { describe, expect, it } from "vitest";
import { describeSpin, describeSpins, episodeAt, episodeView, howTurnsWereRead, stepEpisode } from "../../frontend/src/lib/episodes";

const spins = [
  { start_frame: 100, end_frame: 400 },
  { start_frame: 900, end_frame: 1200 },
];

describe("episodes", () => {
  it("finds the episode holding a frame, and none in the gaps", () => {
    expect(episodeAt(spins, 99)).toBeNull();
    expect(episodeAt(spins, 100)).toBe(0);
    expect(episodeAt(spins, 399)).toBe(0);
    expect(episodeAt(spins, 400)).toBeNull();
    expect(episodeAt(spins, 1000)).toBe(1);
  });

  it("steps to the next start, and back to the current start before the previous one", () => {
    expect(stepEpisode(spins, 0, 1)).toBe(0);
    expect(stepEpisode(spins, 100, 1)).toBe(1);
    expect(stepEpisode(spins, 1000, 1)).toBeNull();
    expect(stepEpisode(spins, 1000, -1)).toBe(1);
    expect(stepEpisode(spins, 900, -1)).toBe(0);
    expect(stepEpisode(spins, 100, -1)).toBeNull();
    expect(stepEpisode([], 5, 1)).toBeNull();
  });

  it("frames an episode with a margin, inside the video", () => {
    expect(episodeView(spins[0] as (typeof spins)[number], 5000, 30)).toEqual({ start: 70, end: 430 });
    expect(episodeView({ start_frame: 0, end_frame: 3000 }, 3100, 30)).toEqual({ start: 0, end: 3100 });
  });

  it("says no spin found rather than a spin of nothing", () => {
    expect(describeSpins([])).toBe("no spin found");
    expect(describeSpins([{ direction: "left", turns: 2.34, rotation_rate_deg_s: 181.6 }])).toBe("1 spin: 2.3 turns left at 182 °/s");
    expect(describeSpins([{}, {}, {}])).toBe("3 spins");
    expect(describeSpin({ turns: null })).toBe("? turns");
  });
});

describe("honest spin numbers", () => {
  it("says the rate is unknown, and why, rather than a number from a few frames", () => {
    expect(describeSpin({ direction: "left", turns: null, rotation_rate_deg_s: null, rate_frames: 1, rotation_frames: 135 })).toBe(
      "left, rate unknown (measured in 1 of 135 frames)",
    );
    expect(describeSpin({ direction: "right", turns: 2.04, rotation_rate_deg_s: 181.4, rate_frames: 120, rotation_frames: 135 })).toBe(
      "2.0 turns right at 181 °/s",
    );
  });
});

describe("how the turns were read", () => {
  it("names the lens the view chose, or says where the turns came from", () => {
    expect(howTurnsWereRead({ turns_by: "camera rate through the lens the view chose", turns_lens: "fisheye 123 deg" })).toBe(
      "turns read through a fisheye 123 deg lens, chosen by the view coming back after each turn",
    );
    expect(howTurnsWereRead({ turns_by: "camera rate" })).toBe("turns from the camera rate through the lens in the parameters");
    expect(howTurnsWereRead({ turns_by: "view" })).toContain("no camera rate was measured");
    expect(howTurnsWereRead({ turns_by: "camera rate, lens fitted" })).toBe("turns by camera rate, lens fitted");
    expect(howTurnsWereRead({})).toBe("turns not read");
  });
});
