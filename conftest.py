# `python -m somersault` runs the command line on import; keep it out of doctest collection.
collect_ignore = ["src/somersault/__main__.py"]
