"""What a finished run folder shows a person: its figures over time (``timeline``), one
self-contained page (``page``: ``report.html``), an animation of the run (``replay``), and
the page of a batch (``batch_page``). Everything here reads the run's files; nothing
re-computes what the run computed."""
