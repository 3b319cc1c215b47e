"""``python -m pipeline.cli``: the pipeline's commands without the server's."""

from pipeline.cli import main

main()
