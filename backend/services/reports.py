"""A debrief as a report to keep: one document model, rendered as HTML and as PDF.

The model (:func:`report_of`) holds plain values: the flight's details, per spin the brief
against the flight, the key stills as JPEG bytes, the phase timeline as segments, the rate
curve decimated to min/max pairs, the comments and marks, and the sign-off. The HTML is a
Jinja2 template with the pictures drawn as inline SVG; the PDF is laid out with fpdf2,
which draws the same pictures as vectors, so neither needs a browser or a font download.
"""

from __future__ import annotations

import base64
import functools
import io
import itertools
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from backend.files.results import read_json

if TYPE_CHECKING:  # imported when a report is made: fpdf2 (with fontTools and Pillow) and
    # Jinja2 would add a third to the server's objects, and every full GC pause with them
    from fpdf import FPDF
    from jinja2 import Environment

PHASE_COLOURS = {"rotation": "#e4572e", "diving": "#4c8bf5", "recovery": "#35b779"}
CURVE_POINTS = 400  # min/max pairs across the whole flight: a page is narrower than that
STILL_WIDTH_PX = 320


@dataclass(frozen=True, slots=True)
class Report:
    """What a report shows, ready to render."""

    debrief: dict[str, Any]
    duration_s: float
    segments: list[dict[str, Any]]  # start_s, end_s, phase
    curve: list[tuple[float, float, float]]  # (time s, lowest, highest) camera rate, deg/s
    stills: dict[int, bytes]  # frame -> JPEG


def decimated(values: np.ndarray, fps: float, points: int = CURVE_POINTS) -> list[tuple[float, float, float]]:
    """A curve as (time s, min, max) per bucket of frames, unmeasured frames (NaN) left out."""
    n = len(values)
    if n == 0:
        return []
    edges = np.linspace(0, n, min(points, n) + 1).astype(int)
    out = []
    for a, b in itertools.pairwise(edges):
        chunk = values[a:b]
        chunk = chunk[~np.isnan(chunk)]
        if len(chunk):
            out.append((float(a / fps), float(chunk.min()), float(chunk.max())))
    return out


def report_of(debrief: dict[str, Any], results: Path | None, stills: dict[int, bytes]) -> Report:
    """The report of a debrief (:func:`backend.services.debriefs.build`), its analysis' results folder
    (None: not analysed) and the stills of its key moments."""
    fps = float(debrief["fps"])
    segments: list[dict[str, Any]] = []
    curve: list[tuple[float, float, float]] = []
    if results is not None:
        segments = [
            {"start_s": s["start_frame"] / fps, "end_s": s["end_frame"] / fps, "phase": s["phase"]}
            for s in read_json(results, "segments.json")
        ]
        rates = np.load(results / "columns" / "camera_rate_deg_s.npy", mmap_mode="r")
        curve = decimated(np.abs(np.asarray(rates, np.float64)), fps)
    return Report(debrief, debrief["frame_count"] / fps, segments, curve, stills)


def _clock(seconds: float) -> str:
    m, s = divmod(max(0.0, seconds), 60)
    return f"{int(m)}:{s:04.1f}"


def _value(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.1f}"
    return str(v)


def _verdict(ok: bool | None) -> str:
    return "" if ok is None else ("within" if ok else "OUTSIDE")


@functools.cache
def _templates() -> Environment:
    from jinja2 import Environment, FileSystemLoader, select_autoescape

    return Environment(
        loader=FileSystemLoader(Path(__file__).parent / "templates"),
        autoescape=select_autoescape(default=True),
    )


def _svg_parts(report: Report) -> dict[str, Any]:
    span = max(report.duration_s, 1e-9)
    top = max((hi for _t, _lo, hi in report.curve), default=0.0)
    top = max(top, 1.0)
    segments = [
        {
            "x": f"{1000 * s['start_s'] / span:.1f}",
            "w": f"{max(0.5, 1000 * (s['end_s'] - s['start_s']) / span):.1f}",
            "colour": PHASE_COLOURS.get(s["phase"], "#999"),
            "phase": s["phase"],
        }
        for s in report.segments
    ]
    points = " ".join(f"{1000 * t / span:.1f},{135 - 100 * hi / top:.1f}" for t, _lo, hi in report.curve)
    return {"segments": segments, "curve": points, "top": f"{top:.0f}", "end": _clock(report.duration_s)}


def to_html(report: Report) -> str:
    """The report as one self-contained HTML page (stills inline)."""
    return (
        _templates()
        .get_template("debrief.html.j2")
        .render(
            d=report.debrief,
            f=report.debrief.get("flight"),
            r=_svg_parts(report),
            stills={k: base64.b64encode(v).decode() for k, v in report.stills.items()},
            still_w=STILL_WIDTH_PX // 2,
            colours=PHASE_COLOURS,
            clock=_clock,
            value=_value,
            verdict=_verdict,
        )
    )


def _latin(text: str) -> str:
    """fpdf2's core fonts speak Latin-1: anything else is shown as '?', never an error."""
    return text.replace("\u2026", "...").encode("latin-1", "replace").decode("latin-1")


def _new_pdf() -> FPDF:
    from fpdf import FPDF

    class Paged(FPDF):
        def footer(self) -> None:
            self.set_y(-12)
            self.set_font("helvetica", size=8)
            self.cell(0, 8, f"SpinPhase debrief - page {self.page_no()}/{{nb}}", align="C")

    return Paged(format="A4")


def _hex(colour: str) -> tuple[int, int, int]:
    return int(colour[1:3], 16), int(colour[3:5], 16), int(colour[5:7], 16)


def to_pdf(report: Report) -> bytes:
    """The report as an A4 PDF."""
    d, f = report.debrief, report.debrief.get("flight")
    pdf = _new_pdf()
    pdf.set_auto_page_break(True, margin=15)
    pdf.add_page()
    pdf.set_font("helvetica", "B", 16)
    pdf.multi_cell(0, 9, _latin(f"Spin debrief: {d['title']}"), new_x="LMARGIN", new_y="NEXT")
    pdf.set_font("helvetica", size=10)
    if f:
        for line in (
            f"Student: {f['student']}    Date: {f['flown_on']}",
            f"Aircraft: {f['aircraft'] or '-'}    Instructor: {f['instructor'] or '-'}",
            f"Exercise: {f['exercise'] or '-'}",
        ):
            pdf.cell(0, 6, _latin(line), new_x="LMARGIN", new_y="NEXT")
    else:
        pdf.cell(
            0,
            6,
            "This video is not a student's flight: no brief to compare with.",
            new_x="LMARGIN",
            new_y="NEXT",
        )
    _pdf_timeline(pdf, report)
    _heading(pdf, "Spins")
    if not d["spins"]:
        pdf.cell(0, 6, "No spin found in this flight.", new_x="LMARGIN", new_y="NEXT")
    for spin in d["spins"]:
        _pdf_spin(pdf, spin, report.stills)
    _heading(pdf, "Comments and marks")
    if not d["comments"]:
        pdf.cell(0, 6, "None.", new_x="LMARGIN", new_y="NEXT")
    for c in d["comments"]:
        mark = f"[{c['mark']}] " if c["mark"] else ""
        pdf.multi_cell(
            0,
            5,
            _latin(f"{_clock(c['time_s'])}  {mark}{c['text']} ({c['author']})"),
            new_x="LMARGIN",
            new_y="NEXT",
        )
    _heading(pdf, "Sign-off")
    signed = d.get("signoff")
    if signed:
        pdf.cell(
            0,
            6,
            _latin(f"Signed by {signed['signed_by']} at {signed['signed_at']}"),
            new_x="LMARGIN",
            new_y="NEXT",
        )
        if signed["changed_since_signed"]:
            pdf.set_text_color(176, 0, 32)
            pdf.multi_cell(
                0,
                6,
                _latin("Changed since signed: " + ", ".join(signed["changes"])),
                new_x="LMARGIN",
                new_y="NEXT",
            )
            pdf.set_text_color(0, 0, 0)
    else:
        pdf.cell(0, 6, "Not signed.", new_x="LMARGIN", new_y="NEXT")
    return bytes(pdf.output())


def _heading(pdf: FPDF, text: str) -> None:
    pdf.ln(3)
    pdf.set_font("helvetica", "B", 12)
    pdf.cell(0, 8, text, new_x="LMARGIN", new_y="NEXT")
    pdf.set_font("helvetica", size=10)


def _pdf_timeline(pdf: FPDF, report: Report) -> None:
    _heading(pdf, "Timeline")
    x0, y0, width = pdf.l_margin, pdf.get_y(), pdf.epw
    span = max(report.duration_s, 1e-9)
    pdf.set_fill_color(235, 235, 235)
    pdf.rect(x0, y0, width, 6, style="F")
    for s in report.segments:
        pdf.set_fill_color(*_hex(PHASE_COLOURS.get(s["phase"], "#999999")))
        pdf.rect(
            x0 + width * s["start_s"] / span, y0, max(0.2, width * (s["end_s"] - s["start_s"]) / span), 6, "F"
        )
    top = max(max((hi for _t, _lo, hi in report.curve), default=0.0), 1.0)
    pdf.set_draw_color(228, 87, 46)
    pdf.set_line_width(0.2)
    base = y0 + 32
    points = [(x0 + width * t / span, base - 24 * hi / top) for t, _lo, hi in report.curve]
    for a, b in itertools.pairwise(points):
        pdf.line(a[0], a[1], b[0], b[1])
    pdf.set_draw_color(0, 0, 0)
    pdf.set_xy(x0, base + 1)
    pdf.set_font("helvetica", size=8)
    pdf.cell(
        width / 2, 4, _latin(f"0:00   rotation rate (line) 0-{top:.0f} deg/s;  rotation, diving, recovery")
    )
    pdf.cell(width / 2, 4, _clock(report.duration_s), align="R", new_x="LMARGIN", new_y="NEXT")
    pdf.set_font("helvetica", size=10)


def _pdf_spin(pdf: FPDF, spin: dict[str, Any], stills: dict[int, bytes]) -> None:
    episode = spin["episode"]
    where = f" at {_clock(episode['start_s'])}" if episode else ""
    pdf.set_font("helvetica", "B", 11)
    pdf.cell(0, 7, _latin(f"Spin {spin['number']}{where}"), new_x="LMARGIN", new_y="NEXT")
    pdf.set_font("helvetica", size=10)
    for flag in spin["flags"]:
        pdf.set_text_color(176, 0, 32)
        pdf.cell(0, 5, _latin(f"! {flag}"), new_x="LMARGIN", new_y="NEXT")
        pdf.set_text_color(0, 0, 0)
    if spin["checks"]:
        with pdf.table(col_widths=(60, 30, 30, 60), text_align="LEFT", line_height=5) as table:
            table.row(["Measure", "Briefed", "Flown", ""])
            for c in spin["checks"]:
                table.row([_latin(c["measure"]), _value(c["briefed"]), _value(c["flown"]),
                           _latin(f"{_verdict(c['ok'])} {c['note']}".strip())])  # fmt: skip
    moments = [m for m in spin["moments"] if m["frame"] in stills]
    if moments:
        width = (pdf.epw - 3 * 2) / 4
        if pdf.get_y() + width * 0.75 + 10 > pdf.h - pdf.b_margin:
            pdf.add_page()
        y, tallest = pdf.get_y() + 2, 0.0
        for k, m in enumerate(moments):
            x = pdf.l_margin + k * (width + 2)
            info = pdf.image(io.BytesIO(stills[m["frame"]]), x=x, y=y, w=width)
            tallest = max(tallest, float(info.rendered_height))
            pdf.set_xy(x, y + float(info.rendered_height) + 0.5)
            pdf.set_font("helvetica", size=7)
            pdf.cell(width, 4, _latin(f"{m['name']}, {_clock(m['time_s'])}"))
        pdf.set_font("helvetica", size=10)
        pdf.set_xy(pdf.l_margin, y + tallest + 6)
