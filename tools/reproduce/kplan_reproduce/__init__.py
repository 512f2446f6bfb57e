"""Reproduction of the paper's evaluation with the kplan CLI, in three parts.

collect  runs kplan-server and the `kplan` CLI (--format jsonl) and writes
         one JSON results file: every run's parsed stdout messages, its
         command line and its timing (collect.py).
claims   the paper's statements as data records, each with a predicate over
         the results (claims.py).
render   docs/reproduction.md and the SVG figures from the results file
         alone (render.py, svg.py).

messages.py reads the CLI's jsonl (protobuf's JSON mapping: int64 as
strings, non-finite doubles as "Infinity"/"-Infinity"/"NaN", enums by name)
into plain Python values; analysis.py derives what claims and render share.
Standard library only.
"""
