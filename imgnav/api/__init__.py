"""One function per tool: what the CLI, a notebook and ``drive`` call.

Each function composes adapters (files, logs) with pure stages and returns a typed report;
none prints or draws progress bars (pass ``on_progress`` for that).
"""
