"""What a download says about itself: its file name (RFC 6266) and spreadsheet-safe CSV cells."""

from __future__ import annotations

from urllib.parse import quote

#: A cell starting with one of these is a formula to a spreadsheet (OWASP's CSV injection list).
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")


def attachment(filename: str) -> str:
    """A ``Content-Disposition`` for downloading ``filename``, in any script.

    Path separators become ``_``. The plain ``filename`` parameter gets an ASCII stand-in
    (quotes, semicolons and control characters replaced, so nothing can end the parameter
    early); ``filename*`` carries the real name as UTF-8 (RFC 5987), which browsers prefer.
    """
    filename = filename.replace("/", "_").replace("\\", "_")  # a name, never a path
    fallback = "".join(c if 32 <= ord(c) < 127 and c not in '"\\;' else "_" for c in filename)
    return f"attachment; filename=\"{fallback or 'download'}\"; filename*=UTF-8''{quote(filename, safe='')}"


def csv_cell(value: object) -> object:
    """``value``, with a text that a spreadsheet would run as a formula prefixed by ``'``."""
    if isinstance(value, str) and value.startswith(FORMULA_STARTS):
        return "'" + value
    return value
