"""The paper study application: the controller comparison (Figures 5-8), Figure 15 of the
roundabout run, and the ``cosim report`` and ``cosim plan`` commands.

An application on top of the engine and the block library, not part of either: it uses only
the public API of ``cosim`` (``cosim.load/check/run``, the error types, ``cosim.recording``)
and the domain models of ``blocks.roundabout``; neither imports it. Its commands are found
through the ``cosim.commands`` entry-point group, as a third-party plugin's are
(pyproject.toml). See docs/study.md.

    cases.py           controller x disturbance -> diagram of diagrams/paper/
    step_study.py      the AFC residual against h, from the sweep afc_step.yaml
    checks.py          the check sweeps behind docs/study.md (amplitude, AFC floor, measured AFC)
    table3.py          Table 3 (KF xi) from the kf_xi sweeps
    decomposition.py   the RAC-AFC-KF error by source, one run per source switched off
    numbers.py         the generated numbers section of docs/study.md
    runner.py          run the cases in worker processes, each writing its trace
    results.py         one case's result, read back from its trace
    metrics.py         tracking-error statistics
    paper.py           the numbers the paper quotes, and why ours differ
    report.py          the Markdown report
    figures.py         Figures 5-8 and the AFC residual against h
    figure15.py        Figure 15 from a roundabout trace
    plotting.py        map drawing helpers (lanes, directions, beams, paths)
    planner_compare.py LS against A* on several maps and missions
    report_cli.py      ``cosim report``
    plan_cli.py        ``cosim plan``
"""
