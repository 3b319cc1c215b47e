"""The paper's method, step by step (pure: arrays and ``Params`` in, arrays and frozen
dataclasses out; no file, process, clock or sleep, checked by ``tests/test_architecture.py``)."""
