"""Reruns of the paper's studies (§3–§5): one module per section, each with
``run(out_dir, *, quick, records, progress=None) -> dict`` (see :mod:`rockflex.paper.report`)."""
