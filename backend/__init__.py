"""SpinPhase server (FastAPI + SQLite); built on :mod:`pipeline`."""
