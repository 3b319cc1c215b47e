"""The API schema as a file, so the browser app's types are generated from it, never hand-typed."""

from __future__ import annotations

import json
from pathlib import Path

from backend.main import create_app
from backend.settings import Settings


def schema_text() -> str:
    """The OpenAPI document, with stable key order so a diff shows real changes only."""
    app = create_app(Settings(data_dir=Path("unused")), start_worker=False)
    return json.dumps(app.openapi(), indent=2, sort_keys=True) + "\n"


def write_schema(path: Path) -> bool:
    """Write the schema to ``path``; True when the file changed."""
    text = schema_text()
    if path.is_file() and path.read_text() == text:
        return False
    path.write_text(text)
    return True
